// The scenario spec: every shipped scenario parses; malformed ones are rejected with one line
// that names the file and the key.
#include "legi/scenario/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "legi/common/error.h"
#include "legi/scenario/robot_config.h"
#include "test_util.h"

namespace legi::scenario {
namespace {

const char* kGood = R"(name: t
seed: 3
trials: 4
surface: marble
objects:
  - name: box
    shape: box
    size_mm: [300, 224, 115]
    mass_kg: 0.39
    position_mm: [360, -30]
expect: {outcome: cleared, min_success_rate: 0.5}
)";

class ScenarioFile : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    for (char& c : name) c = c == '/' ? '_' : c;
    path_ = ::testing::TempDir() + "/scenario_" + std::to_string(::getpid()) + "_" + name + ".yaml";
    std::ofstream(path_) << text;
    return path_;
  }
  // the error's message for a scenario text, "" when it parses
  std::string Error(const std::string& text) {
    try {
      LoadScenario(Write(text));
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path_);
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
      return e.what();
    }
    return "";
  }
  std::string path_;
};

TEST_F(ScenarioFile, GoodFileGivesSiUnits) {
  Scenario s = LoadScenario(Write(kGood));
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.trials, 4);
  EXPECT_EQ(s.surface, "marble");
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(s.objects[0].x_m, 0.36);
  EXPECT_DOUBLE_EQ(s.objects[0].y_m, -0.03);
  EXPECT_DOUBLE_EQ(s.objects[0].HalfY(), 0.15);  // L along the robot's y at yaw 0
  EXPECT_DOUBLE_EQ(s.objects[0].HalfX(), 0.112);
  EXPECT_DOUBLE_EQ(s.objects[0].Height(), 0.115);
  EXPECT_EQ(s.expect.outcome, Outcome::kCleared);
  EXPECT_DOUBLE_EQ(s.expect.min_success_rate, 0.5);
}

TEST_F(ScenarioFile, AWalkIsReadStrictly) {
  Scenario none = LoadScenario(Write(kGood));
  EXPECT_FALSE(none.walk.enabled);
  Scenario w = LoadScenario(Write(std::string(kGood) +
                                  "walk: {distance_m: 1.5, gait: wave, speed_m_s: 0.03}\n"));
  EXPECT_TRUE(w.walk.enabled);
  EXPECT_DOUBLE_EQ(w.walk.distance_m, 1.5);
  EXPECT_EQ(w.walk.gait, "wave");
  EXPECT_DOUBLE_EQ(w.walk.speed_m_s, 0.03);
  EXPECT_DOUBLE_EQ(w.walk.stride_m, 0.08);
  EXPECT_DOUBLE_EQ(w.walk.step_height_m, 0.04);
  const std::string base = kGood;
  EXPECT_NE(Error(base + "walk: {gait: tripod}\n").find("walk.distance_m: missing"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: 1, gait: run}\n").find("walk.gait: 'run' is not one of"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: -1}\n").find("walk.distance_m: must be positive"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: 1, speed: 0.1}\n").find("walk.speed: unknown key"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: 1, speed_m_s: 2}\n").find("walk.speed_m_s: must be at most"),
            std::string::npos);
}

// a box's size by named axes is the same box as the list [y, x, z]
TEST_F(ScenarioFile, ABoxSizeByNamedAxesIsTheListInItsOrder) {
  std::string text = kGood;
  const std::string list = "size_mm: [300, 224, 115]";
  text.replace(text.find(list), list.size(), "size_mm: {x: 224, y: 300, z: 115}");
  const Scenario named = LoadScenario(Write(text));
  const Scenario listed = LoadScenario(Write(kGood));
  ASSERT_EQ(named.objects.size(), 1u);
  EXPECT_EQ(named.objects[0].size_m, listed.objects[0].size_m);
  EXPECT_DOUBLE_EQ(named.objects[0].HalfX(), 0.112);  // depth along x
  EXPECT_DOUBLE_EQ(named.objects[0].HalfY(), 0.15);   // across the path
  text.replace(text.find("x: 224"), 6, "depth: 224");
  EXPECT_NE(Error(text).find("objects[0].size_mm.depth: unknown key"), std::string::npos)
      << Error(text);
  std::string cylinder = kGood;
  cylinder.replace(cylinder.find("shape: box"), 10, "shape: cylinder");
  cylinder.replace(cylinder.find(list), list.size(), "size_mm: {x: 224, y: 300, z: 115}");
  EXPECT_NE(Error(cylinder).find("objects[0].size_mm: named axes {x, y, z} are for a box"),
            std::string::npos)
      << Error(cylinder);
}

struct Bad {
  const char* what;
  std::string from, to;  // replace in kGood
  const char* key;       // expected in the message
};

void PrintTo(const Bad& b, std::ostream* os) { *os << b.what; }

class Malformed : public ScenarioFile, public ::testing::WithParamInterface<Bad> {};

TEST_P(Malformed, RejectedNamingTheKey) {
  const Bad& b = GetParam();
  std::string text = kGood;
  size_t at = text.find(b.from);
  ASSERT_NE(at, std::string::npos) << b.from;
  text.replace(at, b.from.size(), b.to);
  std::string err = Error(text);
  ASSERT_FALSE(err.empty()) << b.what << " was accepted";
  EXPECT_NE(err.find(b.key), std::string::npos) << err;
  EXPECT_NE(err.find(path_), std::string::npos) << err;
}

INSTANTIATE_TEST_SUITE_P(
    Scenario, Malformed,
    ::testing::Values(
        Bad{"unknown key", "seed: 3", "seed: 3\ncolour: red", "colour: unknown key"},
        Bad{"unknown nested key", "mass_kg: 0.39", "mass_kg: 0.39\n    colour: red",
            "objects[0].colour: unknown key"},
        // a misspelt required key is reported as itself, with the key it stands for, before
        // the "missing" error it causes
        Bad{"misspelt required key", "position_mm:", "positon_mm:",
            "objects[0].positon_mm: unknown key (did you mean position_mm?)"},
        Bad{"misspelt top-level key", "surface: marble", "surfce: marble",
            "surfce: unknown key (did you mean surface?)"},
        Bad{"misspelt camera key", "expect:", "camera:\n  rate_hx: 30\nexpect:",
            "camera.rate_hx: unknown key (did you mean rate_hz?)"},
        Bad{"far from every key", "seed: 3", "seed: 3\nzzzzzzzz: 1",
            "zzzzzzzz: unknown key (known: name, description, seed,"},
        Bad{"wrong type", "trials: 4", "trials: many", "trials: expected an integer"},
        Bad{"negative mass", "mass_kg: 0.39", "mass_kg: -1", "objects[0].mass_kg: must be positive"},
        Bad{"zero size", "[300, 224, 115]", "[300, 0, 115]", "objects[0].size_mm[1]"},
        Bad{"wrong size count", "[300, 224, 115]", "[300, 224]", "objects[0].size_mm"},
        Bad{"unknown shape", "shape: box", "shape: cone", "objects[0].shape"},
        Bad{"missing name", "name: t\n", "", "name: missing"},
        Bad{"missing mass", "    mass_kg: 0.39\n", "", "objects[0].mass_kg: missing"},
        Bad{"bad outcome", "outcome: cleared", "outcome: won", "expect.outcome"},
        Bad{"rate above 1", "min_success_rate: 0.5", "min_success_rate: 2",
            "expect.min_success_rate"},
        Bad{"negative seed", "seed: 3", "seed: -3", "seed"},
        Bad{"zero trials", "trials: 4", "trials: 0", "trials"},
        Bad{"bad leg", "surface: marble", "surface: marble\nleg: BR", "leg"},
        Bad{"position not a pair", "[360, -30]", "[360]", "objects[0].position_mm"},
        // every object lies on the 10 m floor: a box larger than it, or one placed beyond it
        Bad{"box off the floor", "[300, 224, 115]", "[250000, 224, 115]",
            "objects[0].size_mm: does not fit on the floor"},
        Bad{"box beyond the floor", "[360, -30]", "[6000, -30]",
            "objects[0].position_mm: does not fit on the floor"},
        Bad{"mass without its unit", "mass_kg: 0.39", "mass: 0.39",
            "objects[0].mass: unknown key (did you mean mass_kg?)"},
        Bad{"lying box", "mass_kg: 0.39", "mass_kg: 0.39\n    lying: true", "objects[0].lying"},
        Bad{"fixed not a flag", "mass_kg: 0.39", "mass_kg: 0.39\n    fixed: maybe",
            "objects[0].fixed"},
        Bad{"duplicate object", "expect:",
            "  - {name: box, shape: sphere, size_mm: [50], mass_kg: 1, position_mm: [0, 500]}\n"
            "expect:",
            "objects[1].name"},
        Bad{"yaml syntax", "seed: 3", "seed: [3", "line"},
        Bad{"key given twice", "seed: 3", "seed: 3\nseed: 4", "seed: given twice"},
        Bad{"nested key given twice", "mass_kg: 0.39", "mass_kg: 0.39\n    mass_kg: 9",
            "objects[0].mass_kg: given twice"},
        Bad{"not finite", "mass_kg: 0.39", "mass_kg: .nan", "objects[0].mass_kg"},
        Bad{"unknown fault", "expect:", "faults:\n  gremlins: 3\nexpect:",
            "faults.gremlins: unknown key"},
        Bad{"fault fraction of 1", "expect:", "faults:\n  camera:\n    drop_fraction: 1\nexpect:",
            "faults.camera.drop_fraction: must be below 1 (fraction)"},
        Bad{"negative fault noise", "expect:",
            "faults:\n  servos:\n    effort_noise_counts: -2\nexpect:",
            "faults.servos.effort_noise_counts: must not be negative"},
        Bad{"fault on no joint", "expect:",
            "faults:\n  servos:\n    shutdown: {joint: AL_knee, after_motion_s: 1}\nexpect:",
            "faults.servos.shutdown.joint"},
        Bad{"fault with no time", "expect:",
            "faults:\n  servos:\n    shutdown: {joint: AL_femur}\nexpect:",
            "faults.servos.shutdown.after_motion_s: missing"},
        Bad{"pose error not a triple", "expect:",
            "faults:\n  camera:\n    pose_error: {rpy_deg: [1, 2]}\nexpect:",
            "faults.camera.pose_error.rpy_deg"},
        Bad{"patch under no leg", "expect:", "faults:\n  slippery_patch: {leg: ZZ}\nexpect:",
            "faults.slippery_patch.leg"}),
    [](const ::testing::TestParamInfo<Bad>& i) {
      std::string n = i.param.what;
      for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return n;
    });

TEST(ScenarioFiles, MissingFileNamesIt) {
  try {
    LoadScenario("/nonexistent/x.yaml");
    FAIL() << "accepted a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/x.yaml");
  }
}

TEST(ScenarioFiles, AFixedObjectNeedsNoMass) {
  Scenario s = LoadScenario(test::Source("scenarios/extra/fixed_obstacle.yaml"));
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_TRUE(s.objects[0].fixed);
  Scenario movable = LoadScenario(test::Source("scenarios/extra/heavy_box.yaml"));
  EXPECT_FALSE(movable.objects[0].fixed);
}

TEST(ScenarioFiles, EveryShippedScenarioParses) {
  std::vector<std::string> files = ScenarioFiles(test::Source("scenarios"));
  ASSERT_GE(files.size(), 5u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    Scenario s = LoadScenario(f);
    EXPECT_FALSE(s.name.empty());
    EXPECT_EQ(std::filesystem::path(f).stem().string(), s.name) << "file named after scenario";
  }
}

TEST(ScenarioText, ParsesAsItsFileAndNamesTheGivenFile) {
  for (const auto& f : ScenarioFiles(test::Source("scenarios"))) {
    SCOPED_TRACE(f);
    std::ifstream in(f);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    Scenario a = LoadScenario(f), b = ParseScenario(text, f);
    EXPECT_EQ(a.file, b.file);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.trials, b.trials);
    EXPECT_EQ(a.surface, b.surface);
    EXPECT_EQ(a.behaviour, b.behaviour);
    EXPECT_EQ(a.expect.outcome, b.expect.outcome);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (size_t i = 0; i < a.objects.size(); ++i) {
      EXPECT_EQ(a.objects[i].size_m, b.objects[i].size_m);
      EXPECT_EQ(a.objects[i].x_m, b.objects[i].x_m);
      EXPECT_EQ(a.objects[i].mass_kg, b.objects[i].mass_kg);
    }
  }
  try {
    ParseScenario("name: t\ncolour: red\n", "text.yaml");
    FAIL() << "accepted an unknown key";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "text.yaml");
    EXPECT_EQ(e.key(), "colour");
  }
}

// found by fuzz/scenario_fuzz.cc: a list as a key threw yaml-cpp's own exception (exit code 1,
// not 2), and a control character in the text broke the error's one line
TEST(ScenarioText, KeysThatAreNotNamesAndControlCharactersAreCleanErrors) {
  try {
    ParseScenario("name: t\nrobot: {x_mm: 1, [a, b]: 2}\n", "s.yaml");
    FAIL() << "accepted a list as a key";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "robot");
    EXPECT_NE(std::string(e.what()).find("a key must be a name"), std::string::npos) << e.what();
  }
  try {
    ParseScenario("name: \"a\\nb\"\n", "s.yaml");
    FAIL() << "accepted a name with a newline (it names result folders and CSV rows)";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "name");
  }
  try {
    ParseScenario("name: t\nleg: \"x\\ny\"\n", "s.yaml");
    FAIL() << "accepted a bad leg";
  } catch (const InputError& e) {
    std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find("'x\\ny' is not one of"), std::string::npos) << what;
  }
  try {
    ParseScenario("name: t\nseed: " + std::string(200, '7') + "\n", "s.yaml");
    FAIL() << "accepted a 200-digit seed";
  } catch (const InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 120u) << "the value is cut short in the message";
  }
}

TEST(Surfaces, ShippedFileOrdersFrictionAsThePaper) {
  auto s = LoadSurfaces(test::Source("models/surfaces.yaml"));
  ASSERT_TRUE(s.count("carpet") && s.count("concrete") && s.count("marble"));
  EXPECT_LT(s["marble"].object_friction, s["concrete"].object_friction);
  EXPECT_LT(s["concrete"].object_friction, s["carpet"].object_friction);
  for (const auto& kv : s) EXPECT_FALSE(kv.second.source.empty()) << kv.first;
}

TEST(ServoConfig, ShippedFileAndEffortScale) {
  ServoConfig c = LoadServoConfig(test::Source("models/weaver/servos.yaml"));
  EXPECT_EQ(c.effort_mapping, "present_current");
  // the paper's threshold and shutdown as the MX-106's current in mA (docs/robot.md): 5.17 and
  // 5.65 N m at kt 1.615 N m/A, one register count 4.5 mA
  EXPECT_NEAR(c.TorqueFromEffort(3200), 5.17, 0.01);
  EXPECT_NEAR(c.TorqueFromEffort(3500), 5.65, 0.01);
  EXPECT_NEAR(c.EffortFromTorque(c.stall_torque_nm), 5201, 1);
  EXPECT_DOUBLE_EQ(c.effort_quantum, 4.5);
  EXPECT_GT(c.shutdown_persistence_s, 0.0);
  // every joint the one model unless the file says otherwise
  for (int j = 0; j < kJointsPerLeg; ++j) EXPECT_EQ(c.ForJoint(j).model, c.model);
  // the what-if: effort proportional to the torque, 4603 at stall
  c.effort_mapping = "torque_proportional";
  EXPECT_NEAR(c.TorqueFromEffort(3200), 5.84, 0.01);
  EXPECT_NEAR(c.EffortFromTorque(c.stall_torque_nm), 4603, 1e-9);
}

}  // namespace
}  // namespace legi::scenario

namespace legi::scenario {
namespace {

TEST(ServoConfig, AJointMayUseAnotherModel) {
  const std::string dir = ::testing::TempDir();
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + name) << text;
    return dir + name;
  };
  const std::string base =
      "servo:\n  model: MX-106\n  stall_torque_nm: 8.4\n  torque_constant_nm_per_a: 1.615\n"
      "  models:\n    MX-64: {stall_torque_nm: 6.0, no_load_speed_rad_s: 3.3,"
      " torque_constant_nm_per_a: 1.463}\n";
  ServoConfig c = LoadServoConfig(write("servos_mx64.yaml", base +
                                        "  joint_models: {coxa: MX-64, coxat: MX-64}\n"));
  EXPECT_EQ(c.ForJoint(0).model, "MX-64");
  EXPECT_EQ(c.ForJoint(1).model, "MX-64");
  EXPECT_EQ(c.ForJoint(2).model, "MX-106");
  // the MX-64's current for the same torque is higher (a smaller torque constant)
  EXPECT_NEAR(c.ForJoint(0).TorqueFromEffort(3200), 3.2 * 1.463, 1e-9);
  EXPECT_NEAR(c.ForJoint(2).TorqueFromEffort(3200), 3.2 * 1.615, 1e-9);
  EXPECT_DOUBLE_EQ(c.ForJoint(0).stall_torque_nm, 6.0);
  try {
    LoadServoConfig(write("servos_bad.yaml", base + "  joint_models: {coxa: MX-28}\n"));
    ADD_FAILURE() << "an unknown model was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("servo.joint_models.coxa"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("servos_bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(Faults, ShippedFaultScenariosSayWhatGoesWrong) {
  Scenario none = LoadScenario(test::Source("scenarios/paper/object2_carpet.yaml"));
  EXPECT_FALSE(none.faults.any());
  Scenario s = LoadScenario(test::Source("scenarios/faults/servo_shutdown.yaml"));
  ASSERT_TRUE(s.faults.servos.has_shutdown);
  EXPECT_EQ(s.faults.servos.shutdown_leg, "manipulating");
  EXPECT_EQ(s.faults.servos.shutdown_joint, 2);  // femur
  EXPECT_DOUBLE_EQ(s.faults.servos.shutdown_after_motion_s, 1.0);
  Scenario c = LoadScenario(test::Source("scenarios/faults/camera_pose_error.yaml"));
  EXPECT_NEAR(c.faults.camera.pose_error_m[1], -0.005, 1e-12);         // mm -> m
  EXPECT_NEAR(c.faults.camera.pose_error_rad[1], 2 * M_PI / 180, 1e-12);  // deg -> rad
  Scenario p = LoadScenario(test::Source("scenarios/faults/slippery_patch.yaml"));
  EXPECT_TRUE(p.faults.slippery_patch.enabled);
  EXPECT_EQ(p.faults.slippery_patch.leg, "CL");
  EXPECT_NEAR(p.faults.slippery_patch.size_m, 0.2, 1e-12);
}

// a scenario's `model:` line and the key its error must name
struct BadModel {
  std::string block, names;
};

// the controller's own calibration: the shipped file is read, a scenario's `model:` sets it, and
// a figure no walking robot's odometry has, or a key the file does not have, is refused with
// the file and the key named
TEST(ControllerConfig, ShippedFileOverridesAndBadFigures) {
  const std::string file = test::Source("models/weaver/controller.yaml");
  const ControllerConfig shipped = LoadControllerConfig(file);
  // the feet give on the floor: the body walks less than the encoders read, never more
  EXPECT_LT(shipped.odometry_scale, 1.0);
  EXPECT_GT(shipped.odometry_scale, 0.9);
  Scenario s = ParseScenario(std::string(kGood) + "model:\n  controller.odometry_scale: 1\n", "m.yaml");
  EXPECT_DOUBLE_EQ(LoadControllerConfig(file, s.model).odometry_scale, 1.0);
  for (const BadModel& b : std::vector<BadModel>{{"controller.odometry_scale: 2", "controller.odometry_scale"},
                                       {"controller.odometry_scale: -1", "controller.odometry_scale"},
                                       {"controller.odometry_gain: 1", "controller.odometry_gain"}}) {
    SCOPED_TRACE(b.block);
    Scenario bad = ParseScenario(std::string(kGood) + "model:\n  " + b.block + "\n", "m.yaml");
    try {
      LoadControllerConfig(file, bad.model);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "m.yaml");
      EXPECT_NE(std::string(e.what()).find(b.names), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace legi::scenario

namespace legi::scenario {
namespace {

// `model:` sets figures of the model's files for one scenario; the files' own readers check them
TEST(ModelBlock, NestedAndDottedKeysReachTheModelFilesAndAreCheckedThere) {
  Scenario s = ParseScenario(std::string(kGood) +
                                 "model:\n  surfaces.carpet.object_friction: 0.9\n"
                                 "  servo: {joint_models: {coxa: MX-64}}\n",
                             "m.yaml");
  ASSERT_EQ(s.model.values.size(), 2u);
  EXPECT_EQ(s.model.values[0].first, "surfaces.carpet.object_friction");
  EXPECT_EQ(s.model.values[1].first, "servo.joint_models.coxa");
  auto surfaces = LoadSurfaces(test::Source("models/surfaces.yaml"), s.model);
  EXPECT_DOUBLE_EQ(surfaces.at("carpet").object_friction, 0.9);
  auto shipped = LoadSurfaces(test::Source("models/surfaces.yaml"));
  EXPECT_DOUBLE_EQ(surfaces.at("marble").object_friction, shipped.at("marble").object_friction)
      << "a figure the block does not name stays the file's";
  ServoConfig c = LoadServoConfig(test::Source("models/weaver/servos.yaml"), s.model);
  EXPECT_EQ(c.ForJoint(0).model, "MX-64");
  EXPECT_EQ(c.ForJoint(2).model, c.model);

  // a figure the file does not have, a mapping it does not have, a value its reader refuses:
  // each names the scenario, and the model file's key
  for (const BadModel& b : std::vector<BadModel>{{"surfaces.carpet.nope: 1", "surfaces.carpet.nope"},
                                       {"surfaces.lava.object_friction: 1", "surfaces.lava"},
                                       {"servo.joint_models.coxa: MX-999", "servo.joint_models.coxa"},
                                       {"surfaces.carpet.object_friction: -1", "object_friction"}}) {
    SCOPED_TRACE(b.block);
    Scenario bad = ParseScenario(std::string(kGood) + "model:\n  " + b.block + "\n", "m.yaml");
    try {
      LoadSurfaces(test::Source("models/surfaces.yaml"), bad.model);
      LoadServoConfig(test::Source("models/weaver/servos.yaml"), bad.model);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "m.yaml");
      EXPECT_NE(std::string(e.what()).find(b.names), std::string::npos) << e.what();
    }
  }
  // what the scenario reader itself refuses: no model file, a whole file, a key twice
  for (const char* block : {"robot.mass_kg: 3", "surfaces: 1",
                                   "surfaces.carpet.tip_friction: 1\n  surfaces: {carpet: "
                                   "{tip_friction: 2}}"}) {
    SCOPED_TRACE(block);
    EXPECT_THROW(ParseScenario(std::string(kGood) + "model:\n  " + block + "\n", "m.yaml"), InputError);
  }
}

}  // namespace
}  // namespace legi::scenario
