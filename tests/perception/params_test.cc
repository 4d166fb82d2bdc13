// The `perception:` mapping: defaults, layering, strict keys and values.
#include <gtest/gtest.h>

#include <cmath>

#include "legi/common/error.h"
#include "legi/scenario/perception_params.h"

namespace legi::scenario {
namespace {

// the message of the InputError that parsing `text` throws ("" when none)
std::string ErrorOf(const std::string& text) {
  try {
    ParsePerceptionParams(text, "s.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PerceptionParams, DefaultsAreThePapers) {
  PerceptionParams p = ParsePerceptionParams("name: x\n", "s.yaml");
  EXPECT_DOUBLE_EQ(p.voxel_leaf_m, 0.01);
  EXPECT_DOUBLE_EQ(p.min_obstacle_height_m, 0.05);
  EXPECT_EQ(p.pixel_stride, 1);
  EXPECT_TRUE(p.edge_filter);
  EXPECT_GT(p.cluster_fringe_fraction, 0);
}

TEST(PerceptionParams, EdgeFilterAndFringeFromYaml) {
  PerceptionParams p = ParsePerceptionParams(
      "perception:\n"
      "  edge_filter: {enabled: false, jump_per_m: 0.05, reach_px: 1}\n"
      "  clusters: {fringe_fraction: 0}\n",
      "s.yaml");
  EXPECT_FALSE(p.edge_filter);
  EXPECT_DOUBLE_EQ(p.edge_jump_per_m, 0.05);
  EXPECT_EQ(p.edge_reach_px, 1);
  EXPECT_DOUBLE_EQ(p.cluster_fringe_fraction, 0);
  EXPECT_NE(ErrorOf("perception: {edge_filter: {jump_per_m: 0}}\n").find("edge_filter.jump_per_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {edge_filter: {reach: 2}}\n").find("edge_filter.reach"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {clusters: {fringe_fraction: 1}}\n").find("fringe_fraction"),
            std::string::npos);
}

TEST(PerceptionParams, LayersOverTheDefaults) {
  PerceptionParams p = ParsePerceptionParams(
      "perception:\n"
      "  passthrough: {x_m: [0.1, 0.5]}\n"
      "  ground: {max_tilt_deg: 10, seed: 7}\n"
      "  clusters: {min_height_m: 0.03}\n",
      "s.yaml");
  EXPECT_DOUBLE_EQ(p.workspace.x_min_m, 0.1);
  EXPECT_DOUBLE_EQ(p.workspace.x_max_m, 0.5);
  EXPECT_DOUBLE_EQ(p.workspace.y_min_m, Workspace().y_min_m);  // untouched
  EXPECT_NEAR(p.ground_max_tilt_rad, 10 * M_PI / 180, 1e-12);
  EXPECT_EQ(p.ground_seed, 7u);
  EXPECT_DOUBLE_EQ(p.min_obstacle_height_m, 0.03);
  EXPECT_DOUBLE_EQ(p.cluster_tolerance_m, PerceptionParams().cluster_tolerance_m);
}

TEST(PerceptionParams, RejectsUnknownKeysNamingThem) {
  EXPECT_NE(ErrorOf("perception: {ground: {distanse_m: 0.01}}").find("perception.ground.distanse_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {voxel: {leaf_m: 0.01}}").find("perception.voxel"),
            std::string::npos);
}

TEST(PerceptionParams, RejectsImpossibleValues) {
  EXPECT_NE(ErrorOf("perception: {voxel_grid: {leaf_m: -1}}").find("leaf_m"), std::string::npos);
  EXPECT_NE(ErrorOf("perception: {voxel_grid: {leaf_m: abc}}").find("leaf_m"), std::string::npos);
  EXPECT_NE(ErrorOf("perception: {passthrough: {z_m: [0.3, 0.1]}}").find("z_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {passthrough: {z_m: [0.1]}}").find("z_m"), std::string::npos);
  EXPECT_NE(ErrorOf("perception: {ground: {max_tilt_deg: 95}}").find("max_tilt_deg"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {clusters: {min_points: 50, max_points: 10}}").find("min_points"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {search: {radius_m: 0.01, step_m: 0.05}}").find("step_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception: {pixel_stride: 0}").find("pixel_stride"), std::string::npos);
  EXPECT_NE(ErrorOf("perception: [1, 2]").find("perception"), std::string::npos);
  EXPECT_NE(ErrorOf("perception: {ground: {seed: 1}}\n  bad: [").find("s.yaml"),
            std::string::npos);
}

}  // namespace
}  // namespace legi::scenario
