// A trial's bag (run --bag), read back with rosbag's C++ API: a message for each bus cycle and
// each frame the robot looked at, the effort series of timeseries.csv, the cloud of `perceive
// --save-cloud` for the same frame, the same bag for the same seed, and its cost in cpu_ms.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bag_counts.h"
#include "cli_util.h"
#include "legi/experiment/trial.h"
#include "legi/perception/cloud.h"
#include "legi/rosbag/bag.h"
#include "test_util.h"

namespace legi::experiment {
namespace {

std::string Dir(const std::string& name) {
  const std::string d =
      ::testing::TempDir() + "/legi_trial_bag_" + std::to_string(::getpid()) + "_" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// a short trial that manipulates (Object 2 on carpet), standing less than a run does
TrialOptions Short() {
  TrialOptions o;
  o.settle_s = 0.5;
  o.perceive_s = 0.5;
  o.observe_s = 0.3;
  return o;
}

using test::BagCounts;

std::string Bytes(const std::string& path) { return test::ReadText(path); }

class TrialBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(Dir("object2"));
    scenario::Scenario s =
        scenario::LoadScenario(test::Source("scenarios/paper/object2_carpet.yaml"));
    TrialOptions o = Short();
    o.log_dir = *dir_;
    o.bag = *dir_ + "/trial.bag";
    record_ = new TrialRecord(RunTrial(s, o));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete record_;
  }
  static std::string* dir_;
  static TrialRecord* record_;
};
std::string* TrialBag::dir_ = nullptr;
TrialRecord* TrialBag::record_ = nullptr;

TEST_F(TrialBag, HasAMessageForEachBusCycleAndEachFrameLookedAt) {
  const TrialRecord& r = *record_;
  ASSERT_GE(r.attempts, 1);
  const auto n = BagCounts(*dir_ + "/trial.bag");
  EXPECT_GT(r.bus_cycles, 100);
  for (const char* topic : {"/joint_states", "/legipulate/plant_joint_states",
                            "/legipulate/plant_current", "/tf"}) {
    EXPECT_EQ(n.at(topic), r.bus_cycles) << topic;
  }
  EXPECT_GE(r.camera_frames, 1);
  for (const char* topic : {"/camera/depth/image_rect_raw", "/camera/depth/camera_info",
                            "/camera/depth/points"}) {
    EXPECT_EQ(n.at(topic), r.camera_frames) << topic;
  }
  EXPECT_EQ(n.at("/robot_description"), 1);
  EXPECT_EQ(n.at("/tf_static"), 1);
  EXPECT_EQ(n.at("/legipulate/markers"), 2 * r.attempts);  // the plan, then the actual path
  EXPECT_GT(r.cpu_ms.at("bag"), 0.0);
}

TEST_F(TrialBag, TheEventsEndWithTheOutcome) {
  ::rosbag::Bag bag(*dir_ + "/trial.bag", ::rosbag::bagmode::Read);
  ::rosbag::View view(bag, ::rosbag::TopicQuery("/legipulate/events"));
  std::vector<nlohmann::json> events;
  for (const ::rosbag::MessageInstance& m : view) {
    events.push_back(nlohmann::json::parse(m.instantiate<std_msgs::String>()->data));
  }
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front()["event"], "look");
  EXPECT_EQ(events.back()["event"], "outcome");
  EXPECT_EQ(events.back()["outcome"], scenario::OutcomeName(record_->outcome));
  int phases = 0;
  for (const auto& e : events) phases += e["event"] == "phase";
  EXPECT_GE(phases, 2);  // the shift, the motion, the return...
}

// the bag's effort series is timeseries.csv's: the register's reading in mA, cycle by cycle
TEST_F(TrialBag, TheEffortSeriesIsTheTimeSeries) {
  std::map<long long, std::vector<double>> bag_efforts;  // by microsecond of simulated time
  {
    ::rosbag::Bag bag(*dir_ + "/trial.bag", ::rosbag::bagmode::Read);
    ::rosbag::View view(bag, ::rosbag::TopicQuery("/joint_states"));
    for (const ::rosbag::MessageInstance& m : view) {
      auto js = m.instantiate<sensor_msgs::JointState>();
      ASSERT_EQ(js->name.size(), static_cast<size_t>(kJoints));
      EXPECT_EQ(js->name[0], "AR_coxa_joint");
      const double t = (js->header.stamp - ros::Time(rosbag::kEpochS, 0)).toSec();
      bag_efforts[std::llround(t * 1e6)] = js->effort;
    }
  }
  std::ifstream csv(*dir_ + "/timeseries.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(c);
  }
  const size_t first = std::find(header.begin(), header.end(), "effort_AR_coxa") - header.begin();
  ASSERT_LT(first + kJoints, header.size());
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    const long long us = std::llround(std::stod(cells[0]) * 1e6);
    ASSERT_TRUE(bag_efforts.count(us)) << "no /joint_states at t = " << cells[0];
    const std::vector<double>& e = bag_efforts[us];
    for (int k = 0; k < kJoints; ++k) {
      const double csv_value = std::stod(cells[first + k]);
      EXPECT_NEAR(e[k], csv_value, 1e-5 * std::max(1.0, std::abs(csv_value)))
          << header[first + k] << " at " << cells[0];
    }
    ++rows;
  }
  EXPECT_GT(rows, 100);
}

// the same scenario and seed give the same bag, byte for byte
TEST_F(TrialBag, TheSameSeedGivesTheSameBag) {
  scenario::Scenario s =
      scenario::LoadScenario(test::Source("scenarios/paper/object2_carpet.yaml"));
  TrialOptions o = Short();
  o.bag = *dir_ + "/again.bag";
  const TrialRecord again = RunTrial(s, o);
  EXPECT_EQ(again.outcome, record_->outcome);
  const std::string a = Bytes(*dir_ + "/trial.bag"), b = Bytes(o.bag);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "the bags differ";
}

// without --bag the bag costs nothing: cpu_ms.bag is there, and 0
TEST(TrialBagCost, NoBagCostsNothing) {
  const TrialRecord r =
      RunTrial(scenario::LoadScenario(test::Source("scenarios/extra/nothing.yaml")), Short());
  ASSERT_TRUE(r.cpu_ms.count("bag"));
  EXPECT_EQ(r.cpu_ms.at("bag"), 0.0);
  EXPECT_GT(r.bus_cycles, 100);
}

// a look's cloud is the one `perceive --save-cloud` writes for the same frame: the first frame
// of trial 0 at stance (a trial that looks at once, for one step)
TEST(TrialBagCloud, ALooksCloudIsPerceivesCloud) {
  const std::string dir = Dir("cloud");
  const std::string scenario = test::Source("scenarios/paper/object2_carpet.yaml");
  const test::Result p =
      test::Legipulate("perceive --scenario " + scenario + " --save-cloud " + dir + " --out " +
                       dir + "/perceive.json");
  ASSERT_EQ(p.code, 0) << p.output;
  const perception::Cloud saved = perception::LoadPcd(dir + "/input.pcd");

  TrialOptions o;
  o.settle_s = 0;
  o.perceive_s = 0.001;  // one step: the frame at t = 0
  o.observe_s = 0;
  o.max_motion_s = 0.5;
  o.bag = dir + "/trial.bag";
  try {
    RunTrial(scenario::LoadScenario(scenario), o);
  } catch (const std::exception&) {
    // the manipulation is cut short; the bag holds the look all the same
  }
  ::rosbag::Bag bag(o.bag, ::rosbag::bagmode::Read);
  ::rosbag::View view(bag, ::rosbag::TopicQuery("/camera/depth/points"));
  ASSERT_GE(view.size(), 1u);
  auto pc = view.begin()->instantiate<sensor_msgs::PointCloud2>();
  EXPECT_NEAR((pc->header.stamp - ros::Time(rosbag::kEpochS, 0)).toSec(), 0.0, 1e-9);
  ASSERT_EQ(pc->width, static_cast<uint32_t>(saved.width));
  ASSERT_EQ(pc->height, static_cast<uint32_t>(saved.height));
  ASSERT_EQ(pc->point_step, 12u);
  size_t differ = 0, valid = 0;
  for (size_t i = 0; i < saved.size(); ++i) {
    Eigen::Vector3f q;
    std::memcpy(q.data(), &pc->data[12 * i], 12);
    const Eigen::Vector3f& s = saved.points[i];
    if (perception::Valid(s)) ++valid;
    const bool same = perception::Valid(s) ? q == s : !perception::Valid(q);
    differ += !same;
  }
  EXPECT_GT(valid, saved.size() / 2);
  EXPECT_EQ(differ, 0u) << "of " << saved.size() << " points";
  std::filesystem::remove_all(dir);
}

// bad input: a bag that cannot be written, a file that is not a bag (exit 2, naming the file)
TEST(TrialBagCli, ABagThatCannotBeWrittenOrReadIsBadInput) {
  const std::string dir = Dir("bad");
  const test::Result run = test::Legipulate(
      "run " + test::Source("scenarios/extra/nothing.yaml") + " --out " + dir +
      "/out --bag /proc/no/such.bag");
  EXPECT_EQ(run.code, 2) << run.output;
  EXPECT_NE(run.output.find("/proc/no/such.bag"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/result.json"));
  const test::Result missing = test::Legipulate("bag-info " + dir + "/none.bag");
  EXPECT_EQ(missing.code, 2) << missing.output;
  std::ofstream(dir + "/text.bag") << "not a bag\n";
  const test::Result text = test::Legipulate("bag-info " + dir + "/text.bag");
  EXPECT_EQ(text.code, 2) << text.output;
  EXPECT_NE(text.output.find("text.bag: not a readable ROS bag"), std::string::npos)
      << text.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace legi::experiment
