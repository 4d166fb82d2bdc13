// An observer of a trial's loop (private to the experiment module): the trial video (run --video).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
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
#include "legi/media/trial_video.h"
#include "legi/mission/walk_path.h"
#include "legi/perception/obstacle_detector.h"

namespace legi::experiment::internal {

// The video: frames at its own rate, what the controller knows drawn in.
class Video : public LoopObserver {
 public:
  Video(const sim::Simulation& sim, const std::string& path) {
    std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    video_ = std::make_unique<media::TrialVideo>(sim, path);
  }

  int attempt = 1;  // from 1, as in the record
  double cpu_ms = 0;

  // what perception reported and the plan, drawn where perception saw it (torso frame then)
  void ShowPlan(const sim::Simulation& sim, const perception::Detection& det,
                const control::ManipulationController& ctl, int key_point) {
    overlay_.has_box = true;
    overlay_.box_center_m = det.box.center_m;
    overlay_.box_size_m = det.box.size_m;
    overlay_.box_yaw_rad = det.box.yaw_rad;
    overlay_.key_points_m.assign(det.key_points_m.begin(), det.key_points_m.end());
    overlay_.world_from_body = WorldFromBody(sim);
    overlay_.selected_key_point = key_point;
    overlay_.planned_path_m.clear();
    const Eigen::Vector3d shift(ctl.shift().x(), ctl.shift().y(), 0);
    for (const auto& plan : ctl.plans()) {
      for (double t = 0; t <= plan.trajectory.duration(); t += 0.05) {
        overlay_.planned_path_m.push_back(plan.trajectory.Sample(t).position + shift);
      }
    }
  }
  // a walk's look (walk.around): the box it saw, if any, and the torso's planned path on the
  // floor, drawn where the robot stood when it looked; the caption says what the plan is
  void ShowLook(const sim::Simulation& sim, const std::optional<perception::Detection>& det,
                const mission::WalkPath& path, int look) {
    overlay_.has_box = det && det->detected;
    if (overlay_.has_box) {
      overlay_.box_center_m = det->box.center_m;
      overlay_.box_size_m = det->box.size_m;
      overlay_.box_yaw_rad = det->box.yaw_rad;
    }
    overlay_.key_points_m.clear();
    overlay_.selected_key_point = -1;
    overlay_.world_from_body = WorldFromBody(sim);
    // the torso's path, 5 mm above the floor
    Eigen::Vector3d p(0, 0, 0.005 - sim.Torso().position.z());
    overlay_.planned_path_m = {p};
    for (const mission::WalkLeg& leg : path.legs) {
      p.head<2>() += leg.distance_m * leg.direction;
      overlay_.planned_path_m.push_back(p);
    }
    const std::string why = path.why.substr(0, path.why.find(':'));
    overlay_.caption = "walk, look " + std::to_string(look) + ": " + why;
  }
  void OnCycle(sim::Simulation&, const Cycle& c) override {
    overlay_.caption = std::string("attempt ") + std::to_string(attempt) + ": " +
                       control::PhaseName(c.out.phase) + (c.ctl.overload() ? " (overload)" : "");
  }
  void AfterStep(sim::Simulation& sim) override {
    CpuScope cpu(&cpu_ms);
    video_->MaybeFrame(sim, overlay_);
  }
  void Finish() { video_->Finish(); }
  const media::VideoStats& stats() const { return video_->stats(); }

 private:
  // the torso's pose now, level (its yaw only): the body frame the detections are in
  static Eigen::Isometry3d WorldFromBody(const sim::Simulation& sim) {
    const sim::TorsoPose now = sim.Torso();
    Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
    w.translation() = now.position;
    w.linear() = Eigen::AngleAxisd(now.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return w;
  }
  std::unique_ptr<media::TrialVideo> video_;
  media::Overlay overlay_;
};

}  // namespace legi::experiment::internal
