// The simulated RealSense D435: renders the robot's `d435` camera when a frame is due (its rate
// in simulation time), adds the D435's artefacts, and hands out legi::DepthImage.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "legi/common/depth_image.h"
#include "legi/common/rng.h"
#include "legi/scenario/camera_params.h"
#include "legi/scenario/fault_params.h"
#include "legi/sensor/depth_renderer.h"
#include "legi/sim/world.h"

namespace legi::sensor {

class DepthCamera {
 public:
  // camera `camera_id` of m, poses reported in the frame of body `body_id` (the robot's
  // base_link); noise seeded from `seed` (the trial seed). Throws legi::RunError.
  DepthCamera(const mjModel* m, int camera_id, int body_id, const scenario::CameraParams& params,
              uint64_t seed, RenderOptions options = {});
  // the robot's d435 in base_link
  DepthCamera(const sim::Simulation& sim, const scenario::CameraParams& params, uint64_t seed);

  // reseeds the noise and restarts the frame clock (call it with Simulation::Reset)
  void Reset(uint64_t seed);

  // whether a frame is due at simulation time t_s (frames at k / rate_hz, the first at t = 0)
  bool Due(double t_s) const;

  // faults of the camera (scenario `faults.camera`): frames dropped, frames delivered twice,
  // extra depth noise, a mount that differs from the calibration the images carry. Drawn from
  // their own stream, so that a fault-free camera gives the same frames as before.
  void SetFaults(const scenario::CameraFaults& faults);

  // a frame when one is due at the simulation's time, else nothing (and no rendering). With
  // faults: nothing for a dropped frame, the previous frame again (its stamp) for a stale one.
  std::optional<DepthImage> MaybeCapture(sim::Simulation& sim);

  // the frame due now, if one is, passed over: the clock moves on as for a capture, nothing is
  // rendered. For a frame that a later one of the same look surely replaces; only without frame
  // faults (a drop or a repeat draws for every due frame, in order). Returns whether one was due.
  bool SkipDue(double t_s);
  // whether, after the frame due at t_s, another one falls due by until_s
  bool NextDueBy(double t_s, double until_s) const;
  // whether frames may be dropped or repeated (then every due frame is captured)
  bool frame_faults() const { return faults_.drop_fraction > 0 || faults_.stale_fraction > 0; }

  // a frame now, whatever the clock (d: as for DepthRenderer::Render); its noise is the stream of
  // its tick on the frame grid (k / rate_hz at or before d->time), so that a frame's noise does not
  // depend on which earlier frames were captured
  DepthImage Capture(const mjModel* m, mjData* d);

  // colour of the last capture when params.rgb: RGB8, top row first, width x height
  const std::vector<uint8_t>& rgb() const { return rgb_; }
  const Intrinsics& intrinsics() const { return renderer_.intrinsics(); }
  const GlInfo& gl_info() const { return renderer_.gl_info(); }
  const scenario::CameraParams& params() const { return params_; }
  // frames captured since construction or Reset (not those passed over)
  int64_t frames() const { return frames_; }
  int64_t frames_skipped() const { return skipped_; }
  int64_t frames_dropped() const { return dropped_; }
  // CPU time of the frames captured so far, millisecond: rendering with the depth buffer's read
  // back, and the sensor's noise model with the extra noise of a fault
  double render_cpu_ms() const { return render_cpu_ms_; }
  double noise_cpu_ms() const { return noise_cpu_ms_; }
  int64_t frames_stale() const { return stale_; }

 private:
  scenario::CameraParams params_;
  DepthRenderer renderer_;
  int body_id_ = 0;
  uint64_t seed_ = 0;
  int64_t frames_ = 0;
  int64_t next_tick_ = 0;  // index of the next due frame: due at next_tick_ / rate_hz
  // the tick of the frame grid at or before t_s (frames at k / rate_hz)
  int64_t TickAt(double t_s) const;
  // when a frame is due at t_s, the clock moves past it (skipped ticks are not caught up)
  bool TakeDue(double t_s);
  std::vector<uint8_t> rgb_;
  scenario::CameraFaults faults_;
  Eigen::Isometry3d calibration_error_ = Eigen::Isometry3d::Identity();  // true from calibrated
  bool has_pose_error_ = false;
  Rng fault_rng_;
  std::optional<DepthImage> last_;  // the last delivered frame (for a stale one)
  int64_t dropped_ = 0, stale_ = 0, skipped_ = 0;
  double render_cpu_ms_ = 0, noise_cpu_ms_ = 0;
};

// The pose of camera `camera_id`'s optical frame (x right, y down, z forward) in body
// `body_id`'s frame at d's kinematics (MuJoCo cameras look along -z with y up).
Eigen::Isometry3d BodyFromOptical(const mjModel* m, const mjData* d, int camera_id, int body_id);

}  // namespace legi::sensor
