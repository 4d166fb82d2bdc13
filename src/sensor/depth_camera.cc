#include "legi/sensor/depth_camera.h"

#include <algorithm>
#include <cmath>

#include "legi/common/error.h"
#include "legi/common/cpu_clock.h"
#include "legi/sensor/d435_noise.h"

namespace legi::sensor {
namespace {

constexpr uint64_t kNoiseSalt = 0xd435;  // the camera's own stream of the trial seed
constexpr double kTickEps = 1e-9;        // frame-clock slack against round-off (frames)
constexpr uint64_t kFaultSalt = 0xfa17;  // the camera faults' own stream

Eigen::Isometry3d Pose(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = mat[3 * i + j];
  }
  t.linear() = r;
  t.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  return t;
}

}  // namespace

Eigen::Isometry3d BodyFromOptical(const mjModel* m, const mjData* d, int camera_id, int body_id) {
  const Eigen::Isometry3d world_from_body = Pose(d->xpos + 3 * body_id, d->xmat + 9 * body_id);
  const Eigen::Isometry3d world_from_cam =
      Pose(d->cam_xpos + 3 * camera_id, d->cam_xmat + 9 * camera_id);
  // optical = mujoco camera turned half a turn about its x axis
  Eigen::Isometry3d cam_from_optical = Eigen::Isometry3d::Identity();
  cam_from_optical.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return world_from_body.inverse() * world_from_cam * cam_from_optical;
}

DepthCamera::DepthCamera(const mjModel* m, int camera_id, int body_id,
                         const scenario::CameraParams& params, uint64_t seed,
                         RenderOptions options)
    : params_(params),
      renderer_(m, camera_id, params.width_px, params.height_px, options),
      body_id_(body_id) {
  if (body_id < 0 || body_id >= m->nbody) {
    throw RunError("depth camera: model has no body " + std::to_string(body_id));
  }
  if (!(params.rate_hz > 0)) throw RunError("depth camera: rate_hz must be positive");
  Reset(seed);
}

DepthCamera::DepthCamera(const sim::Simulation& sim, const scenario::CameraParams& params,
                         uint64_t seed)
    : DepthCamera(sim.model(), sim.robot().camera, sim.robot().root_body, params, seed) {}

void DepthCamera::Reset(uint64_t seed) {
  seed_ = Rng::Mix(seed, kNoiseSalt);
  frames_ = 0;
  next_tick_ = 0;
  fault_rng_ = Rng(Rng::Mix(seed_, kFaultSalt));
  last_.reset();
  dropped_ = stale_ = skipped_ = 0;
}

void DepthCamera::SetFaults(const scenario::CameraFaults& faults) {
  faults_ = faults;
  // the true mount is the calibrated one moved by the error (body axes, roll-pitch-yaw)
  const auto& r = faults.pose_error_rad;
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = (Eigen::AngleAxisd(r[2], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(r[1], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r[0], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  e.translation() = Eigen::Vector3d(faults.pose_error_m[0], faults.pose_error_m[1],
                                    faults.pose_error_m[2]);
  calibration_error_ = e;
  has_pose_error_ = false;
  for (int i = 0; i < 3; ++i) {
    has_pose_error_ = has_pose_error_ || faults.pose_error_m[i] != 0 || r[i] != 0;
  }
}

bool DepthCamera::Due(double t_s) const {
  return t_s * params_.rate_hz + kTickEps >= static_cast<double>(next_tick_);
}

int64_t DepthCamera::TickAt(double t_s) const {
  return static_cast<int64_t>(std::floor(t_s * params_.rate_hz + kTickEps));
}

bool DepthCamera::TakeDue(double t_s) {
  if (!Due(t_s)) return false;
  next_tick_ = TickAt(t_s) + 1;
  return true;
}

bool DepthCamera::NextDueBy(double t_s, double until_s) const {
  return until_s * params_.rate_hz + kTickEps >= static_cast<double>(TickAt(t_s) + 1);
}

bool DepthCamera::SkipDue(double t_s) {
  if (frame_faults()) throw RunError("depth camera: a frame is skipped only without frame faults");
  if (!TakeDue(t_s)) return false;
  ++skipped_;
  return true;
}

std::optional<DepthImage> DepthCamera::MaybeCapture(sim::Simulation& sim) {
  if (!TakeDue(sim.time())) return std::nullopt;
  // the faults draw for every due frame, in order, whether or not they strike
  const double u_drop = fault_rng_.Uniform(0.0, 1.0), u_stale = fault_rng_.Uniform(0.0, 1.0);
  if (u_drop < faults_.drop_fraction) {
    ++dropped_;
    return std::nullopt;
  }
  if (last_ && u_stale < faults_.stale_fraction) {
    ++stale_;
    return last_;
  }
  DepthImage image = Capture(sim.model(), sim.mutable_data());
  if (faults_.stale_fraction > 0) last_ = image;
  return image;
}

DepthImage DepthCamera::Capture(const mjModel* m, mjData* d) {
  DepthImage image;
  image.intrinsics = renderer_.intrinsics();
  image.stamp_s = d->time;
  image.body_from_optical = BodyFromOptical(m, d, renderer_.camera_id(), body_id_);
  {
    CpuScope cpu(&render_cpu_ms_);
    renderer_.Render(m, d, &image.depth_m, params_.rgb ? &rgb_ : nullptr);
  }

  // every frame its own stream, that of its tick: frame k's noise depends neither on earlier
  // frames' content nor on which of them were captured
  CpuScope cpu(&noise_cpu_ms_);
  Rng rng(Rng::Mix(seed_, static_cast<uint64_t>(std::max<int64_t>(TickAt(d->time), 0))));
  ApplyD435Noise(params_.noise, rng, &image);
  if (faults_.extra_noise_m > 0) {
    for (float& z : image.depth_m) {
      if (z > 0) z = std::max(0.0f, z + static_cast<float>(rng.Normal(0.0, faults_.extra_noise_m)));
    }
  }
  // what the controller believes: the calibrated mount (the true one moved back by the error;
  // untouched without one, so that the pose stays bit for bit the renderer's)
  if (has_pose_error_) image.body_from_optical = calibration_error_.inverse() * image.body_from_optical;
  ++frames_;
  return image;
}

}  // namespace legi::sensor
