// The pipeline against ground truth in the simulated world: frames of the robot's D435 rendered
// (legi::sensor::DepthCamera) in the paper's scenarios, object poses randomised per trial seed,
// the detected box and key point 5 against the object's true pose and size, with the camera's
// noise model off and on (flying pixels, dead band, minimum depth, axial Z^2 noise).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "legi/perception/cloud.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sensor/depth_camera.h"
#include "test_util.h"

namespace legi::perception {
namespace {

constexpr double kCentreTolM = 0.01;   // metre, fitted box centre to the true centre
constexpr double kSizeTolM = 0.015;    // metre, each extent
constexpr double kKeyPointTolM = 0.015;  // metre, key point 5

// a pose of MuJoCo body `b` in the world
Eigen::Isometry3d WorldFrom(const mjData* d, int b) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = d->xmat[9 * b + 3 * i + j];
    t.translation()(i) = d->xpos[3 * b + i];
  }
  return t;
}

// one trial's world, its first rendered frame and the true box of its object, body frame
struct SimFrame {
  DepthImage depth;
  Box truth;
  bool round = false;  // a cylinder: its true box is the bounding square, at any yaw
};

SimFrame Render(const std::string& file, int trial, bool noise) {
  scenario::Scenario s = scenario::LoadScenario(legi::test::Source(file));
  const uint64_t seed = s.seed + static_cast<uint64_t>(trial);
  Rng rng(seed);
  sim::WorldSpec world = sim::BuildWorld(s, sim::ModelFiles::Default(), rng);
  sim::Simulation sim(world, scenario::LoadServoConfig(sim::ModelFiles::Default().servos));
  mj_forward(sim.model(), sim.mutable_data());
  scenario::CameraParams camera;
  camera.noise.enabled = noise;
  sensor::DepthCamera cam(sim, camera, seed);
  SimFrame f;
  f.depth = cam.Capture(sim.model(), sim.mutable_data());

  // the object's true pose in the body frame: its centre, and its yaw as perception names it
  // (the box's x axis nearest body x, extents swapped when that is the object's y)
  const mjData* d = sim.data();
  const Eigen::Isometry3d body_from_world = WorldFrom(d, sim.robot().root_body).inverse();
  const Eigen::Isometry3d world_from_object = WorldFrom(d, sim.object_bodies()[0]);
  const Eigen::Vector3d centre = body_from_world * world_from_object.translation();
  const Eigen::Matrix3d r = body_from_world.linear() * world_from_object.linear();
  const double yaw_body = std::atan2(r(1, 0), r(0, 0));
  const scenario::Object& o = world.objects[0].spec;
  double yaw = std::remainder(yaw_body, M_PI / 2);
  double dx = 2 * o.HalfX(), dy = 2 * o.HalfY();
  if (std::abs(std::remainder(yaw_body - yaw, M_PI)) > 1e-6) std::swap(dx, dy);
  f.truth.center_m = centre;
  f.truth.size_m = Eigen::Vector3d(dx, dy, o.Height());
  f.truth.yaw_rad = yaw;
  f.round = o.shape == scenario::Shape::kCylinder;
  return f;
}

struct Case {
  std::string scenario;
  bool noise;
};

class SimTruthTest : public ::testing::TestWithParam<Case> {};

TEST_P(SimTruthTest, BoxAndKeyPointFiveWithinToleranceOverSeeds) {
  const Case& c = GetParam();
  ObstacleDetector detector;
  for (int trial = 0; trial < 4; ++trial) {
    SCOPED_TRACE(c.scenario + " trial " + std::to_string(trial) +
                 (c.noise ? " noise on" : " noise off"));
    SimFrame f = Render(c.scenario, trial, c.noise);
    Detection d = detector.Detect(f.depth);
    ASSERT_TRUE(d.detected) << d.failure;

    // a round object's true box is the square around it, turned as the fitted one
    Box truth = f.truth;
    if (f.round) truth.yaw_rad = d.box.yaw_rad;
    const Eigen::Vector3d centre_err = d.box.center_m - truth.center_m;
    const Eigen::Vector3d size_err = d.box.size_m - truth.size_m;
    const Eigen::Vector3d kp5_err =
        d.key_points_m[kLeftBackCentre] - KeyPoints(truth)[kLeftBackCentre];
    EXPECT_LT(centre_err.norm(), kCentreTolM) << "centre error " << centre_err.transpose();
    EXPECT_LT(size_err.cwiseAbs().maxCoeff(), kSizeTolM) << "size error " << size_err.transpose()
                                                        << " fitted " << d.box.size_m.transpose();
    EXPECT_LT(kp5_err.norm(), kKeyPointTolM) << "key point 5 error " << kp5_err.transpose();
    if (!f.round) {
      EXPECT_LT(std::abs(d.box.yaw_rad - truth.yaw_rad), 2 * M_PI / 180);
    }
    std::printf("  %s trial %d noise %d: centre %.1f mm, size %.1f mm, kp5 %.1f mm, edge px %d, "
                "fringe voxels %d\n",
                c.scenario.c_str(), trial, c.noise, centre_err.norm() * 1e3,
                size_err.cwiseAbs().maxCoeff() * 1e3, kp5_err.norm() * 1e3, d.edge_pixels_dropped,
                d.fringe_voxels_dropped);
  }
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  std::string name = info.param.scenario;
  name = name.substr(name.rfind('/') + 1);
  name = name.substr(0, name.find('.'));
  return name + (info.param.noise ? "_noise_on" : "_noise_off");
}

INSTANTIATE_TEST_SUITE_P(
    PaperObjects, SimTruthTest,
    ::testing::Values(Case{"scenarios/paper/object1_carpet.yaml", false},
                      Case{"scenarios/paper/object1_carpet.yaml", true},
                      Case{"scenarios/paper/object2_carpet.yaml", false},
                      Case{"scenarios/paper/object2_carpet.yaml", true},
                      Case{"scenarios/paper/object3_carpet.yaml", false},
                      Case{"scenarios/paper/object3_carpet.yaml", true}),
    CaseName);

// The integration failure this guards: flying pixels at the box top's far edge (depth blended
// between the top and the floor behind) dragged the box 4.6 cm back. Without the depth-edge
// filter and the fringe rejection the fit is off; with them it is within tolerance.
TEST(SimTruth, FlyingPixelsNeedTheEdgeFilter) {
  SimFrame f = Render("scenarios/paper/object2_carpet.yaml", 0, true);
  auto kp5_error = [&](bool edge_filter, double fringe) {
    PerceptionParams p;
    p.edge_filter = edge_filter;
    p.cluster_fringe_fraction = fringe;
    Detection d = DetectObstacle(f.depth, p);
    EXPECT_TRUE(d.detected) << d.failure;
    return (d.key_points_m[kLeftBackCentre] - KeyPoints(f.truth)[kLeftBackCentre]).norm();
  };
  const double neither = kp5_error(false, 0), edge_only = kp5_error(true, 0);
  const double fringe_only = kp5_error(false, 0.1), both = kp5_error(true, 0.1);
  std::printf("  key point 5 error: neither %.1f mm, edge filter %.1f mm, fringe %.1f mm, both "
              "%.1f mm\n", neither * 1e3, edge_only * 1e3, fringe_only * 1e3, both * 1e3);
  EXPECT_GT(neither, 0.02);
  EXPECT_LT(both, kKeyPointTolM);
}

// CloudFromDepth and the depth path back-project with the same intrinsics (pixel centres at
// integers, cx = W / 2 - 0.5 as the renderer reports): both give the same box.
TEST(SimTruth, DepthAndOrganizedCloudPathsAgree) {
  SimFrame f = Render("scenarios/paper/object2_carpet.yaml", 1, true);
  const Intrinsics& k = f.depth.intrinsics;
  EXPECT_DOUBLE_EQ(k.cx, k.width / 2.0 - 0.5);
  EXPECT_DOUBLE_EQ(k.cy, k.height / 2.0 - 0.5);
  Detection a = DetectObstacle(f.depth);
  Detection b = DetectObstacle(CloudFromDepth(f.depth), f.depth.body_from_optical);
  ASSERT_TRUE(a.detected && b.detected);
  EXPECT_EQ(a.edge_pixels_dropped, b.edge_pixels_dropped);
  EXPECT_LT((a.box.center_m - b.box.center_m).norm(), 1e-4);
  EXPECT_LT((a.box.size_m - b.box.size_m).norm(), 1e-4);

  // a pixel's back-projected point projects onto the same pixel
  Cloud c = CloudFromDepth(f.depth);
  const int u = 600, v = 400;
  const Eigen::Vector3f q = c.points[static_cast<size_t>(v) * k.width + u];
  ASSERT_TRUE(Valid(q));
  EXPECT_NEAR(k.fx * q.x() / q.z() + k.cx, u, 1e-3);
  EXPECT_NEAR(k.fy * q.y() / q.z() + k.cy, v, 1e-3);
}

// The reference pipeline applies the same filters: it agrees on a noisy rendered frame.
TEST(SimTruth, ReferenceAgreesOnANoisyRenderedFrame) {
  SimFrame f = Render("scenarios/paper/object2_carpet.yaml", 2, true);
  Detection a = DetectObstacle(f.depth);
  Detection b = ReferenceDetectObstacle(f.depth);
  ASSERT_TRUE(a.detected && b.detected) << b.failure;
  for (int i = 0; i < kNumKeyPoints; ++i) {
    EXPECT_LT((a.key_points_m[i] - b.key_points_m[i]).norm(), 0.005) << "key point " << i + 1;
  }
}

}  // namespace
}  // namespace legi::perception
