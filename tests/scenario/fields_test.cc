// The sections whose fields are declared once (scenario/fields.cc): the reader enforces their
// rules, and docs/scenario.md holds exactly the tables the declarations make.
#include "legi/scenario/fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "legi/common/error.h"
#include "generated_docs.h"
#include "test_util.h"

namespace legi::scenario {
namespace {

const char* kBase = "name: t\nobjects: []\n";

std::string Error(const std::string& yaml) {
  try {
    ParseScenario(yaml, "t.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A field's default is its struct's initialiser, what a scenario that leaves it out gets, and
// what the docs say
TEST(Fields, AnOmittedFieldTakesItsStructsDefault) {
  const Scenario s = ParseScenario(std::string(kBase) + "walk: {distance_m: 0.5}\n", "t.yaml");
  const WalkSpec defaults;
  EXPECT_TRUE(s.walk.enabled);
  EXPECT_DOUBLE_EQ(s.walk.distance_m, 0.5);
  EXPECT_DOUBLE_EQ(s.walk.step_height_m, defaults.step_height_m);
  EXPECT_EQ(s.walk.gait, defaults.gait);
  const std::string walk_table = FieldTable([](FieldVisitor& v) { WalkSpec w; VisitWalk(w, v); },
                                            "walk.");
  std::ostringstream row;
  row << "| `walk.step_height_m` | metre | " << defaults.step_height_m << " | ";
  EXPECT_NE(walk_table.find(row.str()), std::string::npos) << walk_table;
}

// Each rule, in the file's unit, with the section's dotted key; the unit scale applied
TEST(Fields, TheReaderEnforcesEachRule) {
  const std::string base = kBase;
  EXPECT_NE(Error(base + "walk: {gait: tripod}\n").find("walk.distance_m: missing (required)"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: 21}\n").find("walk.distance_m: must be at most 20"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: 1, gait: trot}\n").find("'trot' is not one of"),
            std::string::npos);
  EXPECT_NE(Error(base + "walk: {distance_m: 1, step_height: 0.05}\n")
                .find("walk.step_height: unknown key (did you mean step_height_m?)"),
            std::string::npos);
  EXPECT_NE(Error(base + "randomize: {friction_frac: 1}\n").find("must be below 1"),
            std::string::npos);
  EXPECT_NE(Error(base + "randomize: {plant: {kp_frac: -0.1}}\n")
                .find("randomize.plant.kp_frac: must not be negative"),
            std::string::npos);
  EXPECT_NE(Error(base + "expect: {min_success_rate: 0.5}\n").find("expect.outcome: missing"),
            std::string::npos);
  EXPECT_NE(Error(base + "robot: {x_mm: .nan}\n").find("robot.x_mm: must be a finite number"),
            std::string::npos);
  const Scenario s = ParseScenario(base + "robot: {x_mm: 250, yaw_deg: 90}\n"
                                          "randomize: {position_mm: 10}\n", "t.yaml");
  EXPECT_DOUBLE_EQ(s.robot_x_m, 0.25);
  EXPECT_NEAR(s.robot_yaw_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.randomize.position_m, 0.01);
}

// The effective scenario (the records' provenance.scenario) is the scenario as it ran: every
// shipped scenario's reads back to the same scenario, and a default left out is written in
TEST(Fields, TheEffectiveScenarioReadsBackToItself) {
  const std::vector<std::string> files = ScenarioFiles(test::Source("scenarios"));
  ASSERT_GT(files.size(), 10u);
  for (const std::string& file : files) {
    const Scenario s = LoadScenario(file);
    const nlohmann::json effective = EffectiveScenario(s);
    const Scenario again = ParseScenario(effective.dump(), file);  // JSON is YAML
    EXPECT_EQ(EffectiveScenario(again), effective) << file;
    ASSERT_EQ(again.objects.size(), s.objects.size()) << file;
    for (size_t i = 0; i < s.objects.size(); ++i) {
      EXPECT_DOUBLE_EQ(again.objects[i].x_m, s.objects[i].x_m) << file;
      EXPECT_DOUBLE_EQ(again.objects[i].size_m.back(), s.objects[i].size_m.back()) << file;
    }
    EXPECT_EQ(again.faults.servos.has_shutdown, s.faults.servos.has_shutdown) << file;
    EXPECT_EQ(again.faults.servos.shutdown_leg, s.faults.servos.shutdown_leg) << file;
    EXPECT_EQ(again.faults.servos.shutdown_joint, s.faults.servos.shutdown_joint) << file;
    EXPECT_EQ(again.faults.slippery_patch.enabled, s.faults.slippery_patch.enabled) << file;
    EXPECT_EQ(again.walk.enabled, s.walk.enabled) << file;
    EXPECT_DOUBLE_EQ(again.camera.noise.min_depth_m, s.camera.noise.min_depth_m) << file;
    EXPECT_EQ(again.model.values, s.model.values) << file;
  }
  const nlohmann::json e = EffectiveScenario(
      ParseScenario(std::string(kBase) + "faults: {servos: {shutdown: {joint: AR_femur, "
                                         "after_motion_s: 1.5}}}\n", "t.yaml"));
  EXPECT_EQ(e["camera"]["noise"]["subpixel"], DepthNoiseParams().subpixel);
  EXPECT_FALSE(e.contains("walk"));  // no walk: none written, none read back
  EXPECT_EQ(e["faults"]["servos"]["shutdown"]["joint"], "AR_femur");
  EXPECT_FALSE(e["faults"].contains("slippery_patch"));
  EXPECT_EQ(e["perception"]["voxel_grid"]["leaf_m"], 0.01);  // the paper's 1 cm
}

// docs/scenario.md's tables of these sections are the ones their declarations make.
// LEGI_REGENERATE_DOCS=1 rewrites them in place (then review the diff).
TEST(Fields, TheDocsHoldTheDeclaredTables) {
  test::ExpectGeneratedSections(test::Source("docs/scenario.md"), DocumentedFieldTables(),
                                "build/tests/scenario/scenario_fields_test");
}

}  // namespace
}  // namespace legi::scenario
