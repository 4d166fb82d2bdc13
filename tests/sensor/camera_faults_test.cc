// Injected camera faults (scenario `faults.camera`): dropped frames, stale frames, extra depth
// noise, a mount that differs from its calibration. Real OSMesa rendering of the robot's d435
// in a paper scenario's world.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "legi/sensor/depth_camera.h"
#include "sensor_test_util.h"

namespace legi::sensor {
namespace {

scenario::CameraParams Small(bool noise = false) {
  scenario::CameraParams c;
  c.width_px = 212;
  c.height_px = 120;
  c.noise.enabled = noise;
  return c;
}

// every due frame over `seconds` of simulation time (no physics: only the clock moves)
std::vector<std::optional<DepthImage>> Frames(sim::Simulation& sim, DepthCamera& cam,
                                             double seconds) {
  std::vector<std::optional<DepthImage>> out;
  for (int i = 0; i * sim.timestep() < seconds; ++i) {
    sim.mutable_data()->time = i * sim.timestep();
    if (cam.Due(sim.time())) out.push_back(cam.MaybeCapture(sim));
  }
  return out;
}

int Delivered(const std::vector<std::optional<DepthImage>>& frames) {
  int n = 0;
  for (const auto& f : frames) n += f.has_value();
  return n;
}

TEST(CameraFaults, DropsAboutTheFractionAskedDeterministically) {
  test::RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  scenario::CameraFaults f;
  f.drop_fraction = 0.4;
  DepthCamera a(*rw.sim, Small(), 3), b(*rw.sim, Small(), 3), clean(*rw.sim, Small(), 3);
  a.SetFaults(f);
  b.SetFaults(f);
  auto fa = Frames(*rw.sim, a, 10.0), fb = Frames(*rw.sim, b, 10.0);
  auto fc = Frames(*rw.sim, clean, 10.0);
  ASSERT_EQ(fa.size(), 300u);  // 30 Hz for 10 s
  EXPECT_EQ(Delivered(fc), 300);
  EXPECT_EQ(clean.frames_dropped(), 0);
  const int delivered = Delivered(fa);
  EXPECT_EQ(delivered + a.frames_dropped(), 300);
  // binomial(300, 0.6): 180 +- 8.5; 4 sigma
  EXPECT_NEAR(delivered, 180, 34);
  // the same seed drops the same frames
  for (size_t i = 0; i < fa.size(); ++i) EXPECT_EQ(fa[i].has_value(), fb[i].has_value()) << i;
}

TEST(CameraFaults, StaleFramesRepeatThePreviousFrameAndItsStamp) {
  test::RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  scenario::CameraFaults f;
  f.stale_fraction = 0.3;
  DepthCamera cam(*rw.sim, Small(true), 5);
  cam.SetFaults(f);
  auto frames = Frames(*rw.sim, cam, 5.0);
  int repeats = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    ASSERT_TRUE(frames[i] && frames[i - 1]);
    if (frames[i]->stamp_s == frames[i - 1]->stamp_s) {
      ++repeats;
      EXPECT_EQ(frames[i]->depth_m, frames[i - 1]->depth_m);  // the very same image
    } else {
      EXPECT_NE(frames[i]->depth_m, frames[i - 1]->depth_m);  // fresh noise on a new one
    }
  }
  EXPECT_EQ(repeats, cam.frames_stale());
  EXPECT_NEAR(repeats, 0.3 * 149, 4 * std::sqrt(149 * 0.3 * 0.7));
}

TEST(CameraFaults, ExtraNoiseSpreadsTheDepthByItsSigma) {
  test::RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  scenario::CameraFaults f;
  f.extra_noise_m = 0.005;
  DepthCamera noisy(*rw.sim, Small(), 9), clean(*rw.sim, Small(), 9);
  noisy.SetFaults(f);
  DepthImage a = noisy.Capture(rw.sim->model(), rw.sim->mutable_data());
  DepthImage b = clean.Capture(rw.sim->model(), rw.sim->mutable_data());
  double sum = 0, sq = 0;
  int n = 0;
  for (size_t i = 0; i < a.depth_m.size(); ++i) {
    if (a.depth_m[i] > 0 && b.depth_m[i] > 0) {
      double d = a.depth_m[i] - b.depth_m[i];
      sum += d;
      sq += d * d;
      ++n;
    }
  }
  ASSERT_GT(n, 10000);
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 3e-4);
  EXPECT_NEAR(sd, 0.005, 3e-4);
}

TEST(CameraFaults, PoseErrorIsWhatTheCalibrationMisses) {
  test::RobotWorld rw("scenarios/paper/object2_carpet.yaml");
  scenario::CameraFaults f;
  f.pose_error_m = {0.005, -0.003, 0.004};
  f.pose_error_rad = {0.0, 2 * M_PI / 180, 0.0};
  DepthCamera off(*rw.sim, Small(), 1), clean(*rw.sim, Small(), 1);
  off.SetFaults(f);
  DepthImage a = off.Capture(rw.sim->model(), rw.sim->mutable_data());
  DepthImage b = clean.Capture(rw.sim->model(), rw.sim->mutable_data());
  // the pixels are the true camera's; the pose the image carries is the calibrated one:
  // true = error * calibrated
  EXPECT_EQ(a.depth_m, b.depth_m);
  Eigen::Isometry3d error = b.body_from_optical * a.body_from_optical.inverse();
  EXPECT_NEAR((error.translation() - Eigen::Vector3d(0.005, -0.003, 0.004)).norm(), 0, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(error.linear()).angle(), 2 * M_PI / 180, 1e-9);
  EXPECT_NEAR(std::abs(Eigen::AngleAxisd(error.linear()).axis().y()), 1.0, 1e-9);
}

}  // namespace
}  // namespace legi::sensor
