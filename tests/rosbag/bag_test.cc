// The bag writer alone, read back with rosbag's own C++ API: stamps from the epoch, latched
// topics, the messages of every flush in the file, a file that is a whole bag between flushes;
// the URDF's frames.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "bag_counts.h"
#include "legi/common/error.h"
#include "legi/common/robot_layout.h"
#include "legi/rosbag/bag.h"
#include "test_util.h"

namespace legi::rosbag {
namespace {

std::string TempBag(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/legi_bag_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

using test::BagCounts;

TEST(BagWriter, WritesStampedMessagesThatRosbagReadsBack) {
  const std::string path = TempBag("writer.bag");
  {
    BagWriter w(path, 1.0);
    w.RobotDescription(0, "<robot name=\"r\"/>");
    for (int i = 0; i <= 250; ++i) {  // 2.5 s at 100 Hz: two flushes on the way
      const double t = i * 0.01;
      w.Joints("/joint_states", t, {{"a", "b"}, {0.1 * i, 0.2}, {}, {double(i), -1}});
      if (i == 150) {
        // between flushes the file is a whole bag with what was flushed (1 s and more)
        const auto n = BagCounts(path);
        EXPECT_GE(n.at("/joint_states"), 100);
        EXPECT_LT(n.at("/joint_states"), 150);
      }
    }
    w.Event(2.5, "{\"event\":\"outcome\"}");
  }
  ::rosbag::Bag bag(path, ::rosbag::bagmode::Read);
  ::rosbag::View view(bag);
  int joints = 0;
  for (const ::rosbag::MessageInstance& m : view) {
    if (m.getTopic() == "/joint_states") {
      auto js = m.instantiate<sensor_msgs::JointState>();
      ASSERT_TRUE(js);
      // stamped in simulated time from the epoch, the bag's time the same
      const double t = joints * 0.01;
      EXPECT_NEAR(js->header.stamp.toSec() - kEpochS, t, 1e-6);
      EXPECT_EQ(js->header.stamp, m.getTime());
      EXPECT_EQ(js->name, (std::vector<std::string>{"a", "b"}));
      EXPECT_EQ(js->effort[0], joints);
      EXPECT_TRUE(js->velocity.empty());
      ++joints;
    }
    if (m.getTopic() == "/robot_description") {
      EXPECT_EQ(m.getConnectionHeader()->at("latching"), "1");
      EXPECT_EQ(m.instantiate<std_msgs::String>()->data, "<robot name=\"r\"/>");
    }
  }
  EXPECT_EQ(joints, 251);
  EXPECT_EQ(BagCounts(path).at("/legipulate/events"), 1);
}

TEST(BagWriter, DepthIsSixteenBitMillimetresBesideItsCloud) {
  const std::string path = TempBag("depth.bag");
  DepthImage image;
  image.intrinsics = {2, 2, 1.0, 1.0, 0.5, 0.5};
  image.depth_m = {0.5f, 0.0f, 1.2344f, 70.0f};
  image.stamp_s = 0.25;
  perception::Cloud cloud;
  cloud.width = cloud.height = 2;
  cloud.points = {{0, 0, 0.5f}, Eigen::Vector3f::Constant(NAN), {1, 2, 1.2344f}, {3, 4, 70}};
  {
    BagWriter w(path);
    w.Depth(image, cloud);
  }
  ::rosbag::Bag bag(path, ::rosbag::bagmode::Read);
  ::rosbag::View view(bag);
  int seen = 0;
  for (const ::rosbag::MessageInstance& m : view) {
    if (auto img = m.instantiate<sensor_msgs::Image>()) {
      ++seen;
      EXPECT_EQ(img->encoding, "16UC1");
      EXPECT_EQ(img->header.frame_id, kCameraOpticalFrame);
      auto mm = [&](int i) { return img->data[2 * i] | (img->data[2 * i + 1] << 8); };
      EXPECT_EQ(mm(0), 500);
      EXPECT_EQ(mm(1), 0);
      EXPECT_EQ(mm(2), 1234);
      EXPECT_EQ(mm(3), 65535);  // beyond 16 bits of millimetres: the largest
    }
    if (auto pc = m.instantiate<sensor_msgs::PointCloud2>()) {
      ++seen;
      EXPECT_EQ(pc->width, 2u);
      EXPECT_EQ(pc->height, 2u);
      EXPECT_FALSE(pc->is_dense);
      float p[3];
      std::memcpy(p, &pc->data[24], 12);
      EXPECT_EQ(p[2], 1.2344f);
      std::memcpy(p, &pc->data[12], 12);
      EXPECT_TRUE(std::isnan(p[0]));
    }
  }
  EXPECT_EQ(seen, 2);
}

TEST(BagWriter, AnUnwritablePathIsBadInputNamingIt) {
  try {
    BagWriter w("/proc/no/such.bag");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/no/such.bag"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Summarise("/nonexistent.bag"), InputError);
  const std::string not_a_bag = TempBag("text.bag");
  std::ofstream(not_a_bag) << "hello\n";
  EXPECT_THROW(Summarise(not_a_bag), InputError);
}

// every link of the robot's URDF, through its joints, reaches base_link
TEST(UrdfFrames, EveryLinkReachesTheBase) {
  UrdfFrames f(test::Source("models/weaver/weaver.urdf"));
  std::vector<std::string> names;
  for (int k = 0; k < kJoints; ++k) names.push_back(JointName(k));
  const auto moving = f.Moving(names, std::vector<double>(kJoints, 0.1));
  EXPECT_EQ(moving.size(), static_cast<size_t>(kJoints));
  std::map<std::string, std::string> parent;
  for (const auto& t : f.fixed()) parent[t.child] = t.parent;
  for (const auto& t : moving) parent[t.child] = t.parent;
  EXPECT_EQ(parent.size(), 42u);  // every link but base_link
  for (const auto& [link, up] : parent) {
    std::string at = link;
    for (int i = 0; i < 20 && parent.count(at); ++i) at = parent[at];
    EXPECT_EQ(at, "base_link") << link;
  }
}

}  // namespace
}  // namespace legi::rosbag
