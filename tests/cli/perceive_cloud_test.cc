// `legipulate perceive --cloud` on the real capture of bottles on carpet, as a user runs it: it
// still finds the bleach bottle it found before it was made fast, the obvious PCL program
// (bench/perception/pcl_pipeline, when the benchmarks are built) finds the same, --repeat adds
// warm times of the same detection, and the program does not load PCL's io libraries (VTK,
// Boost, OpenNI) for it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_util.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using legi::test::Legipulate;
using legi::test::Result;
using nlohmann::json;

// the capture's camera 0.467 m above its floor, pitched 34.9 deg down, and the objects near it
const std::string kPlacement =
    " --camera-pose \"0 0 0.467 -0.35 34.9 0\" --workspace \"0.4 0.9 -0.45 0.45 -0.1 0.4\"";

std::string Capture() {
  return legi::test::RealCapture("milk_cartoon_all_small_clorox.pcd");
}

std::string TempDir(const std::string& name) {
  std::string d = legi::test::TempDir("perceive_cloud", name);
  fs::create_directories(d);
  return d;
}

// the JSON a command printed (after perceive's lines on stderr)
json Printed(const Result& r) {
  size_t brace = r.output.find('{');
  EXPECT_NE(brace, std::string::npos) << r.output;
  return json::parse(r.output.substr(brace == std::string::npos ? 0 : brace));
}

double At(const json& v, int i) { return v[i].get<double>(); }

// two detections of the same cloud agree within a voxel (1 cm)
void ExpectSameObject(const json& a, const json& b) {
  ASSERT_TRUE(a["detected"].get<bool>()) << a["failure"];
  ASSERT_TRUE(b["detected"].get<bool>()) << b["failure"];
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(At(a["bbox"]["center_m"], i), At(b["bbox"]["center_m"], i), 0.01) << "axis " << i;
    EXPECT_NEAR(At(a["bbox"]["size_m"], i), At(b["bbox"]["size_m"], i), 0.01) << "axis " << i;
  }
  EXPECT_NEAR(a["bbox"]["yaw_deg"].get<double>(), b["bbox"]["yaw_deg"].get<double>(), 2.0);
}

TEST(PerceiveCloud, FindsTheBleachBottleItFoundBefore) {
  const std::string dir = TempDir("before");
  Result r = Legipulate("perceive --cloud " + Capture() + kPlacement + " --out " + dir + "/p.json");
  ASSERT_EQ(r.code, 0) << r.output;
  json j = json::parse(legi::test::ReadText(dir + "/p.json"));
  ASSERT_TRUE(j["detected"].get<bool>()) << j["failure"];
  EXPECT_EQ(j["pipeline"], "legi");
  // the bottle (0.05 x 0.11 m, 0.21 m tall, turned 18 deg) as the pipeline saw it before: the
  // same points in the workspace, the same voxels, the box within a millimetre
  const double centre[3] = {0.5515, 0.2199, 0.1063}, size[3] = {0.0504, 0.1116, 0.2102};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(At(j["bbox"]["center_m"], i), centre[i], 0.001) << "axis " << i;
    EXPECT_NEAR(At(j["bbox"]["size_m"], i), size[i], 0.001) << "axis " << i;
  }
  EXPECT_NEAR(j["bbox"]["yaw_deg"].get<double>(), 18.03, 0.5);
  EXPECT_EQ(j["points"]["input"], 241407);
  EXPECT_EQ(j["points"]["passthrough"], 128843);
  EXPECT_EQ(j["points"]["voxel_grid"], 6275);
  EXPECT_EQ(j["ground_plane"]["inliers"], 4748);
  EXPECT_NEAR(j["ground_plane"]["offset_m"].get<double>(), -0.0034, 0.001);
  EXPECT_EQ(j["clusters"]["kept"], 4);
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
  EXPECT_FALSE(j.contains("warm")) << "only with --repeat";
}

TEST(PerceiveCloud, RepeatAddsWarmTimesOfTheSameDetection) {
  json once = Printed(Legipulate("perceive --cloud " + Capture() + kPlacement));
  Result r = Legipulate("perceive --cloud " + Capture() + kPlacement + " --repeat 5");
  ASSERT_EQ(r.code, 0) << r.output;
  json j = Printed(r);
  EXPECT_EQ(j["bbox"], once["bbox"]) << "the first run's detection, as without --repeat";
  EXPECT_EQ(j["points"], once["points"]);
  ASSERT_TRUE(j.contains("warm"));
  EXPECT_EQ(j["warm"]["runs"], 4);
  for (const auto& [stage, ms] : j["stage_ms"].items()) {
    ASSERT_TRUE(j["warm"]["stage_ms"].contains(stage)) << stage;
    EXPECT_GE(j["warm"]["stage_ms"][stage].get<double>(), 0.0) << stage;
  }
  EXPECT_EQ(j["warm"]["stage_ms"].size(), j["stage_ms"].size());
  EXPECT_GT(j["warm"]["total_cpu_ms"].get<double>(), 0.0);
  EXPECT_GT(j["total_cpu_ms"].get<double>(), 0.0);
  // a repeat count that is not one
  EXPECT_EQ(Legipulate("perceive --cloud " + Capture() + kPlacement + " --repeat 0").code, 2);
}

// LD_DEBUG=files: the dynamic loader names every library it loads, at start or by dlopen
TEST(PerceiveCloud, DoesNotLoadPclIo) {
  Result cloud = Legipulate("perceive --cloud " + Capture() + kPlacement, "LD_DEBUG=files");
  ASSERT_EQ(cloud.code, 0) << cloud.output;
  ASSERT_NE(cloud.output.find("file=libmujoco"), std::string::npos) << "LD_DEBUG said nothing";
  EXPECT_EQ(cloud.output.find("libpcl_io"), std::string::npos);
  EXPECT_EQ(cloud.output.find("libvtk"), std::string::npos);
}

#ifdef LEGI_PCL_PIPELINE
// what a PCL user writes (loadPCDFile, PassThrough, VoxelGrid, SACSegmentation,
// EuclideanClusterExtraction, octree radius searches, getMinMax3D)
Result PclPipeline(const std::string& args) {
  return legi::test::Shell(std::string(LEGI_PCL_PIPELINE) + " " + args);
}

TEST(PerceiveCloud, TheObviousPclProgramFindsTheSame) {
  Result ours = Legipulate("perceive --cloud " + Capture() + kPlacement);
  ASSERT_EQ(ours.code, 0) << ours.output;
  Result pcl = PclPipeline(Capture() + kPlacement);
  ASSERT_EQ(pcl.code, 0) << pcl.output;
  json a = Printed(ours), b = Printed(pcl);
  EXPECT_EQ(b["pipeline"], "reference");
  ExpectSameObject(a, b);
  // PCL's axis-aligned box of the cluster holds the box's centre and is as tall
  ASSERT_TRUE(b["aabb_m"].is_object()) << b;
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(At(b["aabb_m"]["min"], i), At(a["bbox"]["center_m"], i));
    EXPECT_GT(At(b["aabb_m"]["max"], i), At(a["bbox"]["center_m"], i));
  }
  EXPECT_NEAR(At(b["aabb_m"]["max"], 2), At(a["bbox"]["size_m"], 2), 0.02);

  // a cloud perceive saved from a scenario's frame (written without PCL) reads in PCL too, and
  // both find the paper's box in it
  const std::string dir = TempDir("saved");
  Result saved = Legipulate("perceive --scenario " +
                            legi::test::Source("scenarios/paper/object2_carpet.yaml") +
                            " --out " + dir + "/scenario.json --save-cloud " + dir);
  ASSERT_EQ(saved.code, 0) << saved.output;
  const std::string again = dir + "/input.pcd --camera-pose \"0.19 0 0.2 0 60 0\"";
  json c = Printed(Legipulate("perceive --cloud " + again));
  json d = Printed(PclPipeline(again));
  ExpectSameObject(c, d);
  EXPECT_NEAR(At(c["bbox"]["center_m"], 0), 0.36, 0.02);
  EXPECT_NEAR(At(c["bbox"]["center_m"], 1), -0.03, 0.02);

}
#else
TEST(PerceiveCloud, TheObviousPclProgramFindsTheSame) {
  GTEST_SKIP() << "bench/perception/pcl_pipeline is built with the benchmarks "
                  "(-DLEGI_BUILD_BENCHMARKS=ON)";
}
#endif

}  // namespace
