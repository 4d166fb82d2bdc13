// The robot's D435 in a scenario world: the box at the right depth, the optical frame's pose,
// frames only when due at the camera's rate.
#include "legi/sensor/depth_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "legi/common/error.h"
#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "sensor_test_util.h"
#include "test_util.h"

namespace legi::sensor {
namespace {

using test::RobotWorld;

scenario::CameraParams Ideal() {
  scenario::CameraParams c;
  c.noise.enabled = false;
  return c;
}

TEST(Camera, OpticalFramePoseInTheBodyFrame) {
  RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  const auto& sim = *rw.sim;
  Eigen::Isometry3d t = BodyFromOptical(sim.model(), sim.data(), sim.robot().camera,
                                        sim.robot().root_body);
  // weaver.xml: the camera at (0.19, 0, 0.2) on base_link, pitched 60 deg down
  EXPECT_NEAR((t.translation() - Eigen::Vector3d(0.19, 0, 0.2)).norm(), 0, 1e-6);
  const Eigen::Matrix3d r = t.linear();
  // optical z (forward) 60 deg below the body's x; optical x (right) is the body's -y;
  // optical y (down) points down and forward
  EXPECT_NEAR((r.col(2) - Eigen::Vector3d(0.5, 0, -std::sqrt(3) / 2)).norm(), 0, 1e-6);
  EXPECT_NEAR((r.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-6);
  EXPECT_NEAR((r.col(1) - Eigen::Vector3d(-std::sqrt(3) / 2, 0, -0.5)).norm(), 0, 1e-6);
  EXPECT_NEAR(r.determinant(), 1, 1e-9);
}

TEST(Camera, Object2CarpetShowsTheBoxAtTheRightDepth) {
  RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  auto& sim = *rw.sim;
  DepthCamera cam(sim, Ideal(), 1);
  DepthImage im = cam.Capture(sim.model(), sim.mutable_data());
  const Intrinsics& k = im.intrinsics;
  ASSERT_EQ(k.width, 848);
  ASSERT_EQ(k.height, 480);

  // the box's true pose (world), then points of its top face and of the floor beyond it,
  // projected through body_from_optical and the intrinsics; the rendered depth matches
  const mjData* d = sim.data();
  const int box = sim.object_bodies()[0];
  const int base = sim.robot().root_body;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_box = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      world_from_body.linear()(i, j) = d->xmat[9 * base + 3 * i + j];
      world_from_box.linear()(i, j) = d->xmat[9 * box + 3 * i + j];
    }
    world_from_body.translation()(i) = d->xpos[3 * base + i];
    world_from_box.translation()(i) = d->xpos[3 * box + i];
  }
  const Eigen::Isometry3d optical_from_world =
      (world_from_body * im.body_from_optical).inverse();
  const auto& o = rw.s.objects[0];
  auto expect_depth = [&](const Eigen::Vector3d& p_world, const char* what) {
    Eigen::Vector3d p = optical_from_world * p_world;
    ASSERT_GT(p.z(), 0) << what;
    int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
    int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
    ASSERT_TRUE(u >= 0 && u < k.width && v >= 0 && v < k.height) << what << " " << u << " " << v;
    EXPECT_NEAR(im.at(u, v), p.z(), 2e-3) << what << " at pixel " << u << " " << v;
  };
  // a grid over the top face, away from its edges
  for (double fx : {-0.35, 0.0, 0.35}) {
    for (double fy : {-0.35, 0.0, 0.35}) {
      expect_depth(world_from_box * Eigen::Vector3d(2 * fx * o.HalfX(), 2 * fy * o.HalfY(),
                                                    o.Height() / 2),
                   "box top");
    }
  }
  // the face towards the robot, half way up
  expect_depth(world_from_box * Eigen::Vector3d(-o.HalfX(), 0, 0), "box front face");
  // the floor (world z = 0; the body frame is the torso's centre) beside and beyond the box
  auto floor = [&](double x, double y) {
    Eigen::Vector3d p = world_from_body * Eigen::Vector3d(x, y, 0);
    p.z() = 0;
    return p;
  };
  expect_depth(floor(0.6, 0.25), "floor beside the box");
  expect_depth(floor(0.8, -0.03), "floor beyond the box");

  // the floor fills what the box does not: no invalid pixel in the ideal image
  int valid = 0;
  for (float z : im.depth_m) valid += z > 0;
  EXPECT_EQ(valid, k.width * k.height);
}

TEST(Camera, FramesOnlyWhenDueAtTheRate) {
  RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  auto& sim = *rw.sim;
  scenario::CameraParams c;
  c.rate_hz = 30;
  DepthCamera cam(sim, c, 1);
  std::vector<double> stamps;
  const int steps = static_cast<int>(std::lround(0.5 / sim.timestep()));  // 0.5 s
  for (int i = 0; i < steps; ++i) {
    if (auto im = cam.MaybeCapture(sim)) {
      stamps.push_back(im->stamp_s);
      EXPECT_FALSE(cam.Due(sim.time()));  // not twice at one time
    }
    sim.Step();
  }
  // frames at k / 30 s on the step grid: 0, 0.034, 0.067, ... : 15 frames in [0, 0.5)
  ASSERT_EQ(stamps.size(), 15u);
  EXPECT_EQ(cam.frames(), 15);
  EXPECT_NEAR(stamps[0], 0, 1e-12);
  for (size_t i = 0; i < stamps.size(); ++i) {
    EXPECT_GE(stamps[i] + 1e-9, i / 30.0);
    EXPECT_LT(stamps[i], i / 30.0 + sim.timestep() + 1e-9);
  }
  // reset restarts the clock
  cam.Reset(1);
  EXPECT_TRUE(cam.Due(0));
  EXPECT_EQ(cam.frames(), 0);
}

// a frame passed over moves the clock as a capture does, and the frame after it is the same, bit
// for bit, noise included, as when every frame before it was rendered
TEST(Camera, AFrameIsTheSameWhetherOrNotTheOnesBeforeItWereRendered) {
  RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  auto& sim = *rw.sim;
  scenario::CameraParams c;
  c.width_px = 212;
  c.height_px = 120;
  c.noise.enabled = true;
  DepthCamera every(sim, c, 7), last_only(sim, c, 7);
  std::optional<DepthImage> a, b;
  const double until = 0.2;  // frames at 0, 1/30, ..., 6/30
  for (int i = 0; i * sim.timestep() <= until + 1e-9; ++i) {
    sim.mutable_data()->time = i * sim.timestep();
    const double t = sim.time();
    if (every.Due(t)) a = every.MaybeCapture(sim);
    if (last_only.Due(t)) {
      if (last_only.NextDueBy(t, until)) {
        EXPECT_TRUE(last_only.SkipDue(t));
        EXPECT_FALSE(last_only.Due(t));
      } else {
        b = last_only.MaybeCapture(sim);
      }
    }
  }
  ASSERT_TRUE(a && b);
  EXPECT_EQ(every.frames(), 7);
  EXPECT_EQ(last_only.frames(), 1);
  EXPECT_EQ(last_only.frames_skipped(), 6);
  EXPECT_NEAR(b->stamp_s, 0.2, 1e-9);  // the window's last frame is the one rendered
  ASSERT_EQ(a->depth_m.size(), b->depth_m.size());
  EXPECT_TRUE(a->depth_m == b->depth_m);
  // and the noise is there: a different tick draws differently
  DepthCamera other(sim, c, 7);
  sim.mutable_data()->time = 5 / 30.0 + 1e-4;
  const DepthImage c5 = *other.MaybeCapture(sim);
  EXPECT_FALSE(c5.depth_m == b->depth_m);
}

TEST(Camera, SkippingIsRefusedWithFrameFaults) {
  RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  DepthCamera cam(*rw.sim, scenario::CameraParams{}, 1);
  scenario::CameraFaults f;
  f.drop_fraction = 0.1;
  cam.SetFaults(f);
  EXPECT_TRUE(cam.frame_faults());
  EXPECT_THROW(cam.SkipDue(0), RunError);
}

TEST(Camera, RgbWhenAsked) {
  RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  auto& sim = *rw.sim;
  scenario::CameraParams c;
  c.rgb = true;
  DepthCamera cam(sim, c, 1);
  cam.Capture(sim.model(), sim.mutable_data());
  EXPECT_EQ(cam.rgb().size(), 848u * 480u * 3u);
  EXPECT_FALSE(cam.gl_info().renderer.empty());
}

}  // namespace
}  // namespace legi::sensor
