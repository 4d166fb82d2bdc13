// The pipeline on ray-cast frames of Weaver's D435 (848 x 480, fovy 58 deg, the pose in
// models/weaver/weaver.xml) against the exact geometry that made them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "legi/perception/obstacle_detector.h"
#include "legi/perception/synthetic_scene.h"

namespace legi::perception {
namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kFloorZ = -0.215;  // body frame, metre

DepthImage Frame(const std::vector<SceneBox>& boxes) {
  SyntheticScene scene;
  scene.floor_z_m = kFloorZ;
  scene.boxes = boxes;
  return RayCast(scene, PinholeIntrinsics(848, 480, 58), WeaverBodyFromOptical());
}

// the paper's Object 2 and 3: 300 (along y) x 224 (along x) x 115 mm at (0.36, -0.03)
SceneBox PaperBox(double yaw_rad = 0, double x = 0.36, double y = -0.03) {
  return BoxOnFloor(x, y, 0.224, 0.300, 0.115, yaw_rad, kFloorZ);
}

Box Truth(const SceneBox& b) {
  Box t;
  t.center_m = b.center_m;
  t.size_m = b.size_m;
  t.yaw_rad = b.yaw_rad;
  return t;
}

std::vector<std::string> StageNames(const Detection& d) {
  std::vector<std::string> names;
  for (const Stage& s : d.stages) names.push_back(s.name);
  return names;
}

class PaperBoxTest : public ::testing::TestWithParam<double> {};

TEST_P(PaperBoxTest, BoxAndKeyPointFiveMatchTheTruth) {
  SceneBox object = PaperBox(GetParam() * kDeg);
  Detection d = DetectObstacle(Frame({object}));
  ASSERT_TRUE(d.detected) << d.failure;
  Box truth = Truth(object);

  // centre within 1 cm, size within 1.5 cm, yaw within 2 deg
  EXPECT_LT((d.box.center_m - truth.center_m).norm(), 0.01)
      << d.box.center_m.transpose() << " vs " << truth.center_m.transpose();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d.box.size_m[a], truth.size_m[a], 0.015) << a;
  EXPECT_NEAR(d.box.yaw_rad, truth.yaw_rad, 2 * kDeg);

  // key point 5 (left back centre) within 1.5 cm; the others within 1.5 cm too
  auto want = KeyPoints(truth);
  EXPECT_LT((d.key_points_m[kLeftBackCentre] - want[kLeftBackCentre]).norm(), 0.015);
  for (int k = 0; k < kNumKeyPoints; ++k) {
    EXPECT_LT((d.key_points_m[k] - want[k]).norm(), 0.015) << "key point " << k + 1;
  }

  // the floor was found and removed
  EXPECT_TRUE(d.ground_found);
  EXPECT_NEAR(d.ground.ZAt(0.36, -0.03), kFloorZ, 0.003);
  EXPECT_EQ(d.clusters_kept, 1);
}

INSTANTIATE_TEST_SUITE_P(Yaw, PaperBoxTest, ::testing::Values(0.0, 12.0, -25.0));

TEST(KeyPoints, FollowTheirDefinition) {
  Box b;
  b.center_m = {0.4, 0.0, -0.1};
  b.size_m = {0.2, 0.3, 0.1};
  auto k = KeyPoints(b);
  EXPECT_TRUE(k[kFrontTopCentre].isApprox(Eigen::Vector3d(0.3, 0.0, -0.05)));
  EXPECT_TRUE(k[kFrontCentre].isApprox(Eigen::Vector3d(0.3, 0.0, -0.1)));
  EXPECT_TRUE(k[kRightCentre].isApprox(Eigen::Vector3d(0.4, -0.15, -0.1)));
  EXPECT_TRUE(k[kLeftCentre].isApprox(Eigen::Vector3d(0.4, 0.15, -0.1)));
  EXPECT_TRUE(k[kLeftBackCentre].isApprox(Eigen::Vector3d(0.5, 0.15, -0.1)));
  b.yaw_rad = M_PI / 2 * 0.5;  // 45 deg: front face turns towards -y
  k = KeyPoints(b);
  EXPECT_LT(k[kFrontCentre].y(), 0);
}

TEST(Pipeline, NothingInFrontIsNotDetected) {
  Detection d = DetectObstacle(Frame({}));
  EXPECT_FALSE(d.detected);
  EXPECT_TRUE(d.ground_found);
  EXPECT_EQ(d.failed_stage, "ground_ransac");
  EXPECT_FALSE(d.failure.empty());
}

TEST(Pipeline, ObstacleLowEnoughToStepOverIsIgnored) {
  // 2 cm high: dropped by the size filter, and the drop is reported
  Detection low = DetectObstacle(Frame({BoxOnFloor(0.35, 0, 0.10, 0.10, 0.02, 0, kFloorZ)}));
  EXPECT_FALSE(low.detected);
  EXPECT_EQ(low.failed_stage, "euclidean_clusters");
  EXPECT_GE(low.clusters_dropped_low, 1);
  EXPECT_NE(low.failure.find("stepped over"), std::string::npos) << low.failure;

  // the same footprint 8 cm high is an obstacle
  Detection high = DetectObstacle(Frame({BoxOnFloor(0.35, 0, 0.10, 0.10, 0.08, 0, kFloorZ)}));
  ASSERT_TRUE(high.detected) << high.failure;
  EXPECT_NEAR(high.box.size_m.z(), 0.08, 0.01);
}

TEST(Pipeline, TheCloserOfTwoObstaclesIsChosen) {
  // a near one off the centre line and a far one on it, then swapped sides of the robot
  for (double side : {1.0, -1.0}) {
    SceneBox near = BoxOnFloor(0.30, side * 0.13, 0.10, 0.10, 0.10, 0, kFloorZ);
    SceneBox far = BoxOnFloor(0.52, -side * 0.02, 0.10, 0.12, 0.10, 0, kFloorZ);
    Detection d = DetectObstacle(Frame({near, far}));
    ASSERT_TRUE(d.detected) << d.failure;
    EXPECT_EQ(d.clusters_kept, 2);
    EXPECT_LT((d.box.center_m.head<2>() - near.center_m.head<2>()).norm(), 0.01) << side;

    // and with the near one moved back, the other is chosen
    near.center_m.x() = 0.60;
    Detection e = DetectObstacle(Frame({near, far}));
    ASSERT_TRUE(e.detected) << e.failure;
    EXPECT_LT((e.box.center_m.head<2>() - far.center_m.head<2>()).norm(), 0.01) << side;
  }
}

// A box the image's edge cuts is told so (the walk's plan then takes it as going on beyond the
// view), on the side the edge cuts it; a box wholly in view is not. The passthrough is opened
// wide across so that the image's edge, not the passthrough's, is the one met.
TEST(Pipeline, ABoxCutByTheImagesEdgeIsToldSo) {
  PerceptionParams wide;
  wide.workspace.y_min_m = -1.0;
  wide.workspace.y_max_m = 1.0;
  const Detection whole = DetectObstacle(Frame({BoxOnFloor(0.45, 0, 0.10, 0.10, 0.10, 0, kFloorZ)}), wide);
  ASSERT_TRUE(whole.detected) << whole.failure;
  EXPECT_FALSE(whole.cut_left || whole.cut_right || whole.cut_top);
  for (double side : {1.0, -1.0}) {
    SCOPED_TRACE(side);
    // 0.8 m wide across, its near edge 0.15 m off the centre line: beyond the 87 degree view's
    // edge on its side at 0.45 m ahead
    const Detection d =
        DetectObstacle(Frame({BoxOnFloor(0.45, side * 0.55, 0.10, 0.80, 0.10, 0, kFloorZ)}), wide);
    ASSERT_TRUE(d.detected) << d.failure;
    EXPECT_EQ(d.cut_left, side > 0);
    EXPECT_EQ(d.cut_right, side < 0);
    EXPECT_FALSE(d.cut_top);
    // what is in view of it ends short of its true outer side
    EXPECT_LT(std::abs(d.box.center_m.y()) + d.box.size_m.y() / 2, 0.95);
  }
  // a box whose outer part lies in invalid pixels up to the image's edge (the D435's band of no
  // depth along its left edge, wider when nearer): cut on that side only
  {
    const SceneBox box = BoxOnFloor(0.45, 0.25, 0.10, 0.10, 0.10, 0, kFloorZ);
    DepthImage frame = Frame({box});
    const Eigen::Vector3d c = frame.body_from_optical.inverse() * box.center_m;
    const int u_center = static_cast<int>(frame.intrinsics.fx * c.x() / c.z() + frame.intrinsics.cx);
    ASSERT_GT(u_center, 0);
    for (int v = 0; v < frame.intrinsics.height; ++v) {
      for (int u = 0; u < u_center; ++u) frame.depth_m[v * frame.intrinsics.width + u] = 0;
    }
    const Detection banded = DetectObstacle(frame, wide);
    ASSERT_TRUE(banded.detected) << banded.failure;
    EXPECT_TRUE(banded.cut_left);
    EXPECT_FALSE(banded.cut_right);
  }
  // and a box taller than the view at its distance is cut at the top
  const Detection tall = DetectObstacle(Frame({BoxOnFloor(0.45, 0, 0.10, 0.10, 0.60, 0, kFloorZ)}), wide);
  ASSERT_TRUE(tall.detected) << tall.failure;
  EXPECT_TRUE(tall.cut_top);
}

// The robot's own links, given to the detector, are not the world: a "leg" (a thin upright box
// near the camera, as a front leg's knee in view) chosen as the closest obstacle without them is
// left out with them, and the box behind it is found; without links given nothing changes
TEST(Pipeline, TheRobotsOwnLinksAreLeftOut) {
  const SceneBox leg = BoxOnFloor(0.26, 0.20, 0.03, 0.03, 0.20, 0, kFloorZ);
  const SceneBox box = BoxOnFloor(0.45, -0.05, 0.10, 0.12, 0.10, 0, kFloorZ);
  const DepthImage frame = Frame({leg, box});
  ObstacleDetector detector;
  const Detection seen = detector.Detect(frame);
  ASSERT_TRUE(seen.detected) << seen.failure;
  EXPECT_LT((seen.box.center_m.head<2>() - leg.center_m.head<2>()).norm(), 0.02)
      << "the leg is the closest obstacle to a detector that does not know it";
  Capsule link;  // the leg's axis, with its half width and a margin
  link.a = Eigen::Vector3f(0.26f, 0.20f, static_cast<float>(kFloorZ));
  link.b = Eigen::Vector3f(0.26f, 0.20f, static_cast<float>(kFloorZ + 0.20));
  link.radius_m = 0.035f;
  detector.SetSelf({link});
  const Detection without = detector.Detect(frame);
  ASSERT_TRUE(without.detected) << without.failure;
  EXPECT_GT(without.self_points_dropped, 0);
  EXPECT_LT((without.box.center_m.head<2>() - box.center_m.head<2>()).norm(), 0.01);
  bool ran = false;
  for (const auto& st : without.stages) ran = ran || st.name == "self_filter";
  EXPECT_TRUE(ran);
  detector.SetSelf({});
  EXPECT_EQ(detector.Detect(frame).self_points_dropped, 0);
}

TEST(Pipeline, EmptyFrameFailsAtInput) {
  DepthImage empty = Frame({});
  std::fill(empty.depth_m.begin(), empty.depth_m.end(), 0.0f);
  Detection d = DetectObstacle(empty);
  EXPECT_FALSE(d.detected);
  EXPECT_EQ(d.failed_stage, "input");
  Detection r = ReferenceDetectObstacle(empty);
  EXPECT_EQ(r.failed_stage, "input");
}

TEST(Pipeline, NothingInTheWorkspaceFailsAtPassthrough) {
  DepthImage frame = Frame({PaperBox()});
  PerceptionParams p;
  p.workspace.x_min_m = 1.5;  // beyond everything the camera sees
  p.workspace.x_max_m = 2.0;
  Detection d = DetectObstacle(frame, p);
  EXPECT_FALSE(d.detected);
  EXPECT_EQ(d.failed_stage, "passthrough");
  EXPECT_EQ(ReferenceDetectObstacle(frame, p).failed_stage, "passthrough");
}

TEST(Pipeline, NoLevelPlaneFailsAtGround) {
  // a wall taller than the workspace and the floor cropped away: only a vertical plane is left
  PerceptionParams p;
  p.workspace.z_min_m = -0.15;
  DepthImage frame = Frame({BoxOnFloor(0.40, 0, 0.10, 1.5, 0.60, 0, kFloorZ)});
  Detection d = DetectObstacle(frame, p);
  EXPECT_FALSE(d.detected);
  EXPECT_FALSE(d.ground_found);
  EXPECT_EQ(d.failed_stage, "ground_ransac");
  EXPECT_NE(d.failure.find("no plane"), std::string::npos) << d.failure;
  Detection r = ReferenceDetectObstacle(frame, p);
  EXPECT_EQ(r.failed_stage, "ground_ransac");
}

TEST(Pipeline, AgreesWithTheReference) {
  for (double yaw_deg : {0.0, 15.0}) {
    DepthImage frame = Frame({PaperBox(yaw_deg * kDeg)});
    Detection ours = DetectObstacle(frame);
    Detection ref = ReferenceDetectObstacle(frame);
    ASSERT_TRUE(ours.detected) << ours.failure;
    ASSERT_TRUE(ref.detected) << ref.failure;
    for (int k = 0; k < kNumKeyPoints; ++k) {
      EXPECT_LT((ours.key_points_m[k] - ref.key_points_m[k]).norm(), 0.005) << "key point " << k + 1;
    }
    // the same stages; the reference voxelizes before it crops
    std::vector<std::string> a = StageNames(ours), b = StageNames(ref);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
  }
}

TEST(Pipeline, ReusedDetectorGivesTheSameAnswer) {
  DepthImage a = Frame({PaperBox()});
  DepthImage b = Frame({BoxOnFloor(0.30, 0.10, 0.10, 0.10, 0.10, 0, kFloorZ)});
  ObstacleDetector detector;
  Detection first = detector.Detect(a);
  detector.Detect(b);
  Detection again = detector.Detect(a);
  ASSERT_TRUE(first.detected);
  ASSERT_TRUE(again.detected);
  EXPECT_EQ(first.key_points_m, again.key_points_m);
  EXPECT_EQ(first.object_points_m.size(), again.object_points_m.size());
}

TEST(Pipeline, CloudInputMatchesDepthInput) {
  // the default workspace, and a small one that only a window of the image can see
  PerceptionParams small;
  small.workspace.x_max_m = 0.55;
  small.workspace.y_min_m = -0.25;
  small.workspace.y_max_m = 0.20;
  small.workspace.z_max_m = 0.0;
  for (const PerceptionParams& p : {PerceptionParams(), small}) {
    DepthImage frame = Frame({PaperBox()});
    Detection from_depth = DetectObstacle(frame, p);
    Detection from_cloud = DetectObstacle(CloudFromDepth(frame), frame.body_from_optical, p);
    ASSERT_TRUE(from_depth.detected) << from_depth.failure;
    ASSERT_TRUE(from_cloud.detected) << from_cloud.failure;
    EXPECT_EQ(from_depth.stages[1].points_out, from_cloud.stages[1].points_out);  // passthrough
    // the floor, not the top of the box that covers most of the small workspace
    EXPECT_NEAR(from_depth.ground.ZAt(0.30, 0.0), kFloorZ, 0.005);
    for (int k = 0; k < kNumKeyPoints; ++k) {
      EXPECT_LT((from_depth.key_points_m[k] - from_cloud.key_points_m[k]).norm(), 1e-4);
    }
  }
}

TEST(Pipeline, JsonHasTheDesignFields) {
  Detection d = DetectObstacle(Frame({PaperBox()}));
  nlohmann::json j = d.ToJson();
  EXPECT_TRUE(j["detected"].get<bool>());
  EXPECT_EQ(j["bbox"]["center_m"].size(), 3u);
  EXPECT_EQ(j["bbox"]["size_m"].size(), 3u);
  EXPECT_NEAR(j["bbox"]["yaw_deg"].get<double>(), 0.0, 2.0);
  ASSERT_EQ(j["key_points_m"].size(), 5u);
  EXPECT_NEAR(j["key_points_m"][4][0].get<double>(), d.key_points_m[4].x(), 1e-12);
  for (const char* stage : {"input", "passthrough", "voxel_grid", "ground_ransac",
                            "euclidean_clusters", "radius_search", "bounding_box", "key_points"}) {
    EXPECT_TRUE(j["stage_ms"].contains(stage)) << stage;
    EXPECT_TRUE(j["points"].contains(stage)) << stage;
  }
  EXPECT_GT(j["points"]["passthrough"].get<size_t>(), j["points"]["voxel_grid"].get<size_t>());
  nlohmann::json none = DetectObstacle(Frame({})).ToJson();
  EXPECT_FALSE(none["detected"].get<bool>());
  EXPECT_TRUE(none["bbox"].is_null());
}

TEST(Pipeline, PixelStrideKeepsTheBox) {
  PerceptionParams p;
  p.pixel_stride = 2;
  SceneBox object = PaperBox();
  Detection d = DetectObstacle(Frame({object}), p);
  ASSERT_TRUE(d.detected);
  EXPECT_LT((d.box.center_m - object.center_m).norm(), 0.01);
  EXPECT_LT(d.stages[1].points_out, DetectObstacle(Frame({object})).stages[1].points_out / 3);
}

// The depth-edge filter on a 9 x 5 image: a step edge between 0.40 m and 0.60 m along each row
// (columns 0-3 near, 4-8 far), with flying pixels blended in between.
TEST(DepthEdges, FlyingPixelsGoRealEdgesStay) {
  const int w = 9, h = 5;
  std::vector<float> z(w * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) z[v * w + u] = u < 4 ? 0.40f : 0.60f;
  }
  // row 1: one flying pixel; row 3: a hole beside the edge
  z[1 * w + 4] = 0.50f;
  z[3 * w + 2] = 0.0f;
  std::vector<uint8_t> mask = DepthEdgeMask(z, w, h, 0.03, 2);
  EXPECT_EQ(mask[1 * w + 4], 1);
  // the real edge keeps both its sides, with and without the hole beside it
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if ((v == 1 && u == 4) || (v == 3 && u == 2)) continue;
      EXPECT_EQ(mask[v * w + u], 0) << u << "," << v;
    }
  }
}

TEST(DepthEdges, TwoFlyingPixelsSideBySideNeedReachTwo) {
  // every row: 0.40 m, then 0.49 and 0.50 blended (close to each other), then 0.60 m
  const int w = 9, h = 5;
  std::vector<float> z(w * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      z[v * w + u] = u < 3 ? 0.40f : u == 3 ? 0.49f : u == 4 ? 0.50f : 0.60f;  // metre
    }
  }
  std::vector<uint8_t> one = DepthEdgeMask(z, w, h, 0.03, 1);
  std::vector<uint8_t> two = DepthEdgeMask(z, w, h, 0.03, 2);
  for (int v = 0; v < h; ++v) {
    // reach 1 sees each next to the other; reach 2 sees past them, and keeps the real sides
    EXPECT_EQ(one[v * w + 3] + one[v * w + 4], 0);
    EXPECT_EQ(two[v * w + 3] + two[v * w + 4], 2);
    EXPECT_EQ(two[v * w + 2] + two[v * w + 5], 0);
  }
}

TEST(DepthEdges, SlantedSurfaceAndNoiseStay) {
  // a floor seen obliquely: depth grows 5 mm per row at 0.5 m, with +-1 mm noise
  const int w = 16, h = 16;
  std::vector<float> z(w * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      z[v * w + u] = 0.5f + 0.005f * v + 0.001f * ((u * 7 + v * 3) % 3 - 1);  // metre
    }
  }
  std::vector<uint8_t> mask = DepthEdgeMask(z, w, h, 0.03, 2);
  for (uint8_t m : mask) EXPECT_EQ(m, 0);
}

// The filter against its definition (cloud.h), written out pixel by pixel, on random depth with
// holes and edges, for the reaches with a one-pass kernel (1, 2) and one without (3), whole rows
// and a window of columns: the fast paths and the border handling give the definition's flags.
TEST(DepthEdges, MatchesItsDefinitionOnRandomDepth) {
  const int w = 61, h = 23;
  const float jump = 0.03f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.3f, 0.9f), coin(0, 1);
  std::vector<float> z(w * h);
  for (float& d : z) d = coin(rng) < 0.1f ? 0.0f : coin(rng) < 0.5f ? 0.5f : depth(rng);
  auto at = [&](int u, int v) { return u < 0 || u >= w || v < 0 || v >= h ? 0.0f : z[v * w + u]; };
  auto differs = [&](float c, float n) { return n > 0 && std::abs(c - n) > jump * c; };
  for (int reach : {1, 2, 3}) {
    for (auto [u0, u1] : {std::pair{0, w}, std::pair{5, 40}}) {
      SCOPED_TRACE("reach " + std::to_string(reach) + ", columns " + std::to_string(u0) + "-" +
                   std::to_string(u1));
      for (int v = 0; v < h; ++v) {
        std::vector<uint8_t> row(w, 0);
        FlagDepthEdgesRow(z.data(), w, h, v, u0, u1, jump, reach, row.data());
        for (int u = 0; u < w; ++u) {
          bool expected = false;
          for (int r = 1; r <= reach && u >= u0 && u < u1; ++r) {
            const float c = at(u, v);
            expected |= differs(c, at(u - r, v)) && differs(c, at(u + r, v));
            expected |= differs(c, at(u, v - r)) && differs(c, at(u, v + r));
          }
          ASSERT_EQ(row[u], expected) << "pixel " << u << "," << v;
        }
      }
    }
  }
}

}  // namespace
}  // namespace legi::perception
