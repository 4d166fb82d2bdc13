// An observer of a trial's loop (private to the experiment module): the camera at its rate while the robot looks, and the perception pipeline.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "legi/common/cpu_clock.h"
#include "legi/common/robot_layout.h"
#include "legi/control/manipulation.h"
#include "legi/experiment/control_loop.h"
#include "legi/experiment/trial.h"
#include "legi/sim/world.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/sensor/depth_camera.h"

namespace legi::experiment::internal {

// The camera at its rate while the robot looks, and the perception pipeline on the newest frame
// when the trial acts on it: a frame that a newer one replaces before then is never identified
// (the trial acts on the last frame of a look, so the result is the same).
class Perception : public LoopObserver {
 public:
  // walk: the walk looks' parameters (walk.around), when the trial has them
  Perception(sensor::DepthCamera& camera, const scenario::PerceptionParams& params,
             const std::optional<scenario::PerceptionParams>& walk = std::nullopt)
      : camera_(camera), detector_(params) {
    // the buffers for the camera's frames now, not in the first frame the robot looks at
    detector_.Reserve(camera_.intrinsics());
    if (walk) {
      walk_detector_.emplace(*walk);
      walk_detector_->Reserve(camera_.intrinsics());
    }
  }

  bool looking = false;
  bool walk_look = false;  // the frames to come are a walk's look (its own parameters)
  double look_last_step_s = 0;        // the time of the look's last step
  int captures = 0;                   // frames delivered by the camera while looking
  int detections = 0;                 // frames the pipeline ran on
  double camera_wall_s = 0, detect_wall_s = 0;
  double camera_cpu_ms = 0, perception_cpu_ms = 0;
  // each frame the robot looked at, as it arrives (the bag's depth topics); unset: none
  std::function<void(const DepthImage&)> on_frame;

  void BeforeStep(sim::Simulation& sim) override {
    if (!looking || !camera_.Due(sim.time())) return;
    // a frame that a later one of this look replaces is not rendered, when none can be dropped
    if (!camera_.frame_faults() && camera_.NextDueBy(sim.time(), look_last_step_s)) {
      camera_.SkipDue(sim.time());
      return;
    }
    auto t0 = std::chrono::steady_clock::now();
    std::optional<DepthImage> frame;
    {
      CpuScope cpu(&camera_cpu_ms);  // render, read back, the sensor's noise and faults
      frame = camera_.MaybeCapture(sim);
    }
    camera_wall_s += Since(t0);
    // a frame no newer than the last one used is stale (a repeat or a late delivery)
    if (frame && frame->stamp_s > last_stamp_) {
      last_stamp_ = frame->stamp_s;
      if (on_frame) on_frame(*frame);
      newest_ = std::move(frame);
      ++captures;
    }
  }

  // the detection of the newest frame so far (nothing before the first frame of a look)
  const std::optional<perception::Detection>& Latest() {
    if (newest_) {
      auto t0 = std::chrono::steady_clock::now();
      CpuScope cpu(&perception_cpu_ms);
      latest_ = (walk_look && walk_detector_ ? *walk_detector_ : detector_).Detect(*newest_);
      newest_.reset();
      ++detections;
      detect_wall_s += Since(t0);
    }
    return latest_;
  }

  // the robot's own links for the frames to come (the detector drops their points)
  void SetSelf(std::vector<perception::Capsule> links) {
    if (walk_detector_) walk_detector_->SetSelf(links);
    detector_.SetSelf(std::move(links));
  }

  // a fresh look: what was seen before does not count
  void Forget() {
    newest_.reset();
    latest_.reset();
  }

  // frame to identification per second of wall time, the camera's and the pipeline's shares
  // together
  double Hz() const {
    if (!captures || !detections) return 0;
    return 1 / (camera_wall_s / captures + detect_wall_s / detections);
  }

 private:
  static double Since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  sensor::DepthCamera& camera_;
  perception::ObstacleDetector detector_;
  std::optional<perception::ObstacleDetector> walk_detector_;
  std::optional<DepthImage> newest_;           // not yet identified
  std::optional<perception::Detection> latest_;
  double last_stamp_ = -1;
};

}  // namespace legi::experiment::internal
