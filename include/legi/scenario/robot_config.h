// The robot's configuration files beside its model (models/weaver/servos.yaml).
#pragma once

#include "legi/scenario/model_overrides.h"

#include <array>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"

namespace legi::scenario {

// The figures that differ between Dynamixel models.
struct ServoModel {
  std::string name;
  double stall_torque_nm = 8.4;             // newton metre
  double no_load_speed_rad_s = 2.356;       // radian per second
  double torque_constant_nm_per_a = 1.615;  // newton metre per ampere
};

// A simulated Dynamixel servo. Every joint uses `model` unless joint_models names another one
// of `models` for its place in the leg (coxa, coxat, femur, tibia, tarsus).
struct ServoConfig {
  std::string model = "MX-106";
  double stall_torque_nm = 8.4;           // newton metre
  double no_load_speed_rad_s = 2.356;     // radian per second
  double kp_nm_per_rad = 80;              // newton metre per radian of position error
  double velocity_feedforward = 1.0;      // 0..1
  // "present_current": the current register in mA, 1000 * tau / kt (the paper's effort);
  // "torque_proportional": effort_full_scale * tau / stall (a what-if, no register's scale)
  std::string effort_mapping = "present_current";
  double torque_constant_nm_per_a = 1.615;  // newton metre per ampere (present_current)
  double effort_full_scale = 4603;          // effort at stall torque (torque_proportional)
  double effort_quantum = 4.5;            // effort per register count
  double effort_noise_counts = 2.0;       // reading noise, register counts (1 sigma)
  int reading_latency_cycles = 1;
  double bus_period_s = 0.01;             // second
  // what a bus read of the current register returns: "sample", the present current at the
  // moment of the read (a register holds one value); "cycle_peak_hold", the largest current
  // since the last read (a kinder sensor than a Dynamixel has; a what-if)
  std::string current_reading = "sample";
  // encoder resolution: present positions in whole counts of this many a turn (MX series
  // 4096); 0 reads the joint angle exactly
  int position_counts_per_turn = 4096;
  double shutdown_effort = 3500;
  // second: how long the load must stay at or above shutdown_effort before the servo shuts down
  double shutdown_persistence_s = 0.03;

  std::vector<ServoModel> models;               // other models a joint may use
  std::array<std::string, kJointsPerLeg> joint_models{};     // per joint of a leg; "" is `model`

  // effort on the paper's scale for a motor torque
  double EffortFromTorque(double torque_nm) const;
  double TorqueFromEffort(double effort) const;
  // the configuration of the servo at joint j of a leg (0 coxa .. 4 tarsus): this one with
  // that joint's model's figures
  ServoConfig ForJoint(int j) const;
};

// Reads a servos.yaml. Throws legi::InputError.
// With a scenario's `model:` entries (servo.*) applied when o has any.
ServoConfig LoadServoConfig(const std::string& path, const ModelOverrides& o = {});

// What the robot's controller holds of itself beyond the datasheet and the gains it sets:
// figures measured on the robot (models/weaver/controller.yaml). Read by the controller, never
// by the simulation.
struct ControllerConfig {
  // the body's travel per metre of leg odometry (the stance tips' travel the encoders see);
  // below 1 when the feet give on the ground. Calibrated: tools/calibrate_odometry.sh
  double odometry_scale = 1.0;
};

// Reads a controller.yaml. Throws legi::InputError.
// With a scenario's `model:` entries (controller.*) applied when o has any.
ControllerConfig LoadControllerConfig(const std::string& path, const ModelOverrides& o = {});

}  // namespace legi::scenario
