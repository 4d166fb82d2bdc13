// An observer of a trial's loop (private to the experiment module): the ROS 1 bag (run --bag).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "legi/common/cpu_clock.h"
#include "legi/common/robot_layout.h"
#include "legi/control/manipulation.h"
#include "legi/control/walk.h"
#include "legi/experiment/control_loop.h"
#include "legi/perception/cloud.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/rosbag/bag.h"
#include "legi/sensor/depth_camera.h"
#include "legi/sim/world.h"

namespace legi::experiment::internal {

// The bag: the bus as the controller read it and the plant's truth beside it at every bus
// cycle, the frames from the joint readings through the URDF, each frame the robot looked at,
// what perception reported and the plan, the actual tip path, and the trial's events.
class Bag : public LoopObserver {
 public:
  Bag(const sim::Simulation& sim, const std::string& path, const std::string& urdf_path)
      : writer_(path), frames_(urdf_path) {
    for (int k = 0; k < kJoints; ++k) names_.push_back(JointName(k));
    // the camera's frames as the RealSense driver names them, its optical frame where the
    // images say (the calibration), x right, y down, z forward
    body_from_optical_ = sensor::BodyFromOptical(sim.model(), sim.data(), sim.robot().camera,
                                                 sim.robot().root_body);
  }

  int attempt = 1;  // from 1, as in the record
  double cpu_ms = 0;

  void OnBusCycle(sim::Simulation& sim, const control::BusReadings& bus) override {
    CpuScope cpu(&cpu_ms);
    const double t = sim.time();
    if (!started_) Start(t);
    // what the controller read: the encoders (radian) and the current register (mA)
    writer_.Joints("/joint_states", t,
                   {names_, Vec(bus.positions), {}, Vec(bus.efforts)});
    // the plant's truth: joint angles and rates, the motor torque (N m); its current (mA)
    const mjData* d = sim.data();
    std::vector<double> q(kJoints), qd(kJoints), torque(kJoints), current(kJoints);
    for (int k = 0; k < kJoints; ++k) {
      q[k] = d->qpos[sim.robot().qpos[k]];
      qd[k] = d->qvel[sim.robot().dof[k]];
      torque[k] = d->actuator_force[sim.robot().actuator[k]];
      current[k] = sim.servos().true_effort(k);
    }
    writer_.Joints("/legipulate/plant_joint_states", t, {names_, q, qd, torque});
    writer_.Joints("/legipulate/plant_current", t, {names_, {}, {}, current});
    // odom -> base_link from the simulation, the links from the encoders
    std::vector<rosbag::Transform> tf = {{rosbag::kOdomFrame, rosbag::kBaseFrame, Torso(sim)}};
    for (rosbag::Transform& j : frames_.Moving(names_, Vec(bus.positions))) tf.push_back(j);
    writer_.Transforms(t, tf);
  }

  // a frame the robot looked at: the depth image and the cloud perception gets from it
  void OnFrame(const DepthImage& image) {
    CpuScope cpu(&cpu_ms);
    writer_.Depth(image, perception::CloudFromDepth(image));
  }

  void OnCycle(sim::Simulation& sim, const Cycle& c) override {
    CpuScope cpu(&cpu_ms);
    const double t = sim.time();
    if (c.out.phase != phase_) {
      phase_ = c.out.phase;
      Event(t, {{"event", "phase"}, {"phase", control::PhaseName(c.out.phase)}});
    }
    if (c.ctl.overload() && !overload_seen_) {
      overload_seen_ = true;
      Event(t, {{"event", "overload"}, {"joint", JointName(c.ctl.overload()->joint)},
                {"effort", c.ctl.overload()->effort}});
    }
    if (c.ctl.fault() && !fault_seen_) {
      fault_seen_ = true;
      Event(t, {{"event", "abort"}, {"joint", JointName(c.ctl.fault()->joint)},
                {"reason", c.ctl.fault()->reason}});
    }
    actual_.push_back(Torso(sim) * sim.TipInTorso(c.ctl.legs()[0]));
  }

  void OnWalkCycle(sim::Simulation& sim, const WalkCycle&) override {
    if (walking_) return;
    CpuScope cpu(&cpu_ms);
    walking_ = true;
    Event(sim.time(), {{"event", "phase"}, {"phase", "walk"}});
  }

  // a manipulation begins: what perception reported and the plan, in odom where the robot stood
  void StartAttempt(const sim::Simulation& sim, const perception::Detection& det,
                    const control::ManipulationController& ctl);
  // a manipulation ended: the tip's actual path
  void EndAttempt(const sim::Simulation& sim);
  // an event of the trial's own (a look, the outcome), a line of JSON with its time and attempt
  void Event(double t_s, nlohmann::json e) {
    CpuScope cpu(&cpu_ms);
    e["t"] = std::round(t_s * 1e6) / 1e6;  // second, simulated (to the microsecond)
    e["attempt"] = attempt;
    writer_.Event(t_s, e.dump());
  }
  void Finish() {
    CpuScope cpu(&cpu_ms);
    writer_.Close();
  }

 private:
  static std::vector<double> Vec(const JointArray& a) { return {a.begin(), a.end()}; }
  static Eigen::Isometry3d Torso(const sim::Simulation& sim) {
    const sim::TorsoPose p = sim.Torso();
    Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
    w.translation() = p.position;
    w.linear() = p.orientation.normalized().toRotationMatrix();
    return w;
  }
  // the latched topics, once: the URDF, its fixed joints and the camera's frames
  void Start(double t_s);

  rosbag::BagWriter writer_;
  rosbag::UrdfFrames frames_;
  std::vector<std::string> names_;
  Eigen::Isometry3d body_from_optical_;
  bool started_ = false, walking_ = false, overload_seen_ = false, fault_seen_ = false;
  std::optional<control::Phase> phase_;
  std::vector<Eigen::Vector3d> actual_;  // the first manipulating tip this attempt, odom
};

}  // namespace legi::experiment::internal
