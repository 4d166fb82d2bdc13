// An observer of a trial's loop (private to the experiment module): what a walk does to the world (the scorer's).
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
#include <set>
#include <string>

#include "legi/common/cpu_clock.h"
#include "legi/common/robot_layout.h"
#include "legi/control/manipulation.h"
#include "legi/experiment/control_loop.h"
#include "legi/experiment/trial.h"
#include "legi/sim/world.h"
#include "../rules.h"

namespace legi::experiment::internal {

// What a walk does to the world: contacts between the robot and the objects, the servos' peak
// true effort and their positive mechanical work, the torso's tilt; after each physics step.
class WalkWatch : public LoopObserver {
 public:
  // `start`: the torso at the trial's start, whose heading line is the lane's middle
  WalkWatch(const sim::Simulation& sim, TrialRecord::Walk& w, const sim::TorsoPose& start)
      : w_(w), start_(start) {
    const mjModel* m = sim.model();
    robot_root_ = m->body_rootid[sim.robot().root_body];
    for (size_t i = 0; i < sim.object_bodies().size(); ++i) {
      // an object low enough to step over is no obstacle (docs/outcomes.md): stepping on it is
      // not running into it
      if (sim.world().objects[i].spec.Height() < kStepOverHeight) continue;
      object_of_body_[sim.object_bodies()[i]] = static_cast<int>(i);
    }
  }
  bool walking = false;
  std::set<int> touched;  // the objects (index) the robot touched while walking

  void AfterStep(sim::Simulation& sim) override {
    if (!walking) return;
    const mjModel* m = sim.model();
    const mjData* d = sim.data();
    for (int c = 0; c < d->ncon; ++c) {
      const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
      for (auto [robot, other] : {std::pair{b1, b2}, std::pair{b2, b1}}) {
        auto it = object_of_body_.find(other);
        if (m->body_rootid[robot] != robot_root_ || it == object_of_body_.end()) continue;
        touched.insert(it->second);
        if (!w_.obstacle_contact) {  // the first contact, told in the record
          w_.obstacle_contact = true;
          w_.contact_object = sim.world().objects[it->second].spec.name;
          const char* body = mj_id2name(m, mjOBJ_BODY, robot);
          w_.contact_robot_body = body ? body : "";
          w_.contact_time_s = d->time;
        }
      }
    }
    const auto& idx = sim.robot();
    for (int k = 0; k < kJoints; ++k) {
      w_.peak_abs_effort_max = std::max(w_.peak_abs_effort_max, std::abs(sim.servos().true_effort(k)));
      const double power = d->actuator_force[idx.actuator[k]] * d->qvel[idx.dof[k]];
      if (power > 0) w_.positive_work_j += power * sim.timestep();
    }
    const sim::TorsoPose torso = sim.Torso();
    w_.max_tilt_deg = std::max(w_.max_tilt_deg, torso.tilt_deg);
    const Eigen::Vector3d d_start = torso.position - start_.position;
    const double offset = -std::sin(start_.yaw_rad) * d_start.x() +
                          std::cos(start_.yaw_rad) * d_start.y();
    w_.max_lane_offset_m = std::max(w_.max_lane_offset_m, std::abs(offset));
  }

 private:
  TrialRecord::Walk& w_;
  const sim::TorsoPose start_;
  int robot_root_ = -1;
  std::map<int, int> object_of_body_;  // body -> object index
};

}  // namespace legi::experiment::internal
