// Walking: a periodic gait for the six legs, in the spirit of OpenSHC's walk controller (the
// controller that ran Weaver), on the same 100 Hz loop, servos and effort monitor as standing and
// manipulating.
//
// - The step frequency is fixed by the cruise: a stance lasts stride / speed, a gait cycle that
//   over the gait's duty factor (tripod 1/2: the tripods AR CR BL and AL CL BR in turn; wave
//   5/6: one leg at a time, CR BR AR CL BL AL). The body speed ramps up from rest and down to
//   rest over `ramp_cycles` gait cycles (a smooth step; a walk too short to reach the cruise
//   speed ramps as long, to the speed that covers it), and every stance tip moves backwards in
//   the body frame at that speed, so that no two feet on the ground slip against each other.
// - The body walks along `direction` (body frame, forward by default) without turning: the
//   stance tips move the opposite way and every step is placed along it.
// - Each step is placed on the leg's stance circle: a tip touches down ahead of its stance tip by
//   half the body's travel during the stance to come, and lifts off behind it by half the travel
//   of the stance it ends (the stride at cruise: the circle's diameter). The legs standing at the
//   start move from their stance tips until their first swing. The swing is a cubic
//   Bezier (trajectory/bezier.h) from lift-off to touch-down that rises and falls vertically and
//   peaks at step_height, run through with zero speed at both ends (a smooth step in time).
// - The tarsus is kept vertical on every leg (StanceController::Goals: the tracking IK with the
//   tip direction pointing down).
// - The distance is closed on leg odometry: the body's travel as the stance legs' encoders see
//   it (their tips' mean displacement in the body frame), times the controller's calibrated
//   odometry_scale (the feet give a little on the ground at each stance). From one gait cycle into the cruise,
//   the cruise is lengthened by the share of the planned travel the odometry found missing (the
//   servos' lag shortens every stance by a few millimetres), for as long as the ramp down lies
//   beyond every step in flight.
// - After the ramp down, each leg takes one more step, onto its stance tip, and then no more: the
//   walk ends with the robot at its stance.
// - The walk is guarded as the manipulation is (goal_filter.h, the same GuardParams): near its
//   threshold on any servo the gait's clock slows, down to min_feed of real time; the goals'
//   speed and acceleration are limited and their velocity is fed forward low passed.
// - Any servo reading at or over its threshold stops the walk with the manipulation's reaction:
//   every goal is set where its encoder reads, nothing fed forward, so that the load falls at
//   once; the legs on the ground hold there, the swinging tips are lowered onto the ground from
//   where they are over settle_s, and the walk ends.
//
// Sees only what the real robot's controller would: the servos' readings and the URDF.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "legi/common/robot_layout.h"
#include "legi/control/goal_filter.h"
#include "legi/control/manipulation.h"
#include "legi/control/stance.h"
#include "legi/scenario/scenario.h"
#include "legi/trajectory/bezier.h"

namespace legi::control {

enum class Gait { kTripod, kWave };
const char* GaitName(Gait gait);
// "tripod" or "wave"; throws std::invalid_argument otherwise
Gait GaitFromName(const std::string& name);

// The walk's figures as a scenario gives them (scenario::WalkSpec, whose fields, defaults and
// rules are declared once in scenario/fields.cc: gait, distance_m, speed_m_s, stride_m,
// step_height_m), the guard's (GuardParams, shared with the manipulation) and the controller's
// own.
struct WalkParams : scenario::WalkSpec, GuardParams {
  double ramp_cycles = 1.0;     // gait cycles to reach the cruise speed, and to stop
  // effort: a reading at or over it on any joint stops the walk (the manipulation's supporting
  // threshold, the paper's 3200)
  std::array<double, kJointsPerLeg> threshold = kPaperLegThresholds;
  double settle_s = 0.5;        // second: lowering the swinging tips after a stop
  // the body's travel per metre of leg odometry (the controller's calibration,
  // models/weaver/controller.yaml; 1: the encoders' figure as it is)
  double odometry_scale = 1.0;
  // the body's direction of travel, body frame (x forward, y left; made a unit vector): the
  // robot walks along it without turning, every stance tip moving the opposite way (OpenSHC's
  // linear velocity command; a path of several straight legs is several walks)
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();
};

// One cycle of the walk.
struct WalkOutput {
  JointArray goals{};             // radian
  JointArray goal_velocity{};     // radian per second: the goals' rate, low passed, fed forward
  PerLeg<Eigen::Vector3d> tips;   // desired tips, body frame, metre
  PerLeg<bool> swing{};           // the leg is in the air
  double ik_error_m = 0;          // worst IK position error this cycle
};

class WalkController {
 public:
  // Throws std::invalid_argument for parameters a walk cannot have (not positive, a stride
  // beyond the legs' stance circles).
  WalkController(const StanceController& stance, const WalkParams& params);

  // one control cycle at time t (second, from the start of the walk); the gait runs on its own
  // clock (clock_s()), which the guard slows near a threshold
  WalkOutput Tick(double t, const BusReadings& bus);
  double clock_s() const { return clock_; }

  bool done() const { return done_; }
  // "" while walking; "completed"; or why it stopped: "overload <joint> (<effort>)"
  const std::string& stopped_reason() const { return stopped_; }

  // the gait's desired tips at time t (body frame), and which legs are in the air
  PerLeg<Eigen::Vector3d> TipsAt(double t, PerLeg<bool>* swing = nullptr) const;
  double period_s() const { return period_; }          // a gait cycle
  double stance_s() const { return stance_; }          // a leg's stance in it
  double swing_s() const { return period_ - stance_; } // a leg's swing
  double duration_s() const { return end_; }  // the whole walk to the stance, on the gait's clock
  // the body's commanded travel from the start to time t (metre), in the plan as it stands
  double Travel(double t) const;
  // the body's travel so far as the stance legs' encoders see it (metre)
  double odometry_m() const { return odometry_m_; }
  const WalkParams& params() const { return params_; }
  // leg's phase offset in the gait cycle (0..1): its swings start at (k + offset) periods
  double offset(int leg) const { return offset_[leg]; }

 private:
  // s along the walk's direction, z up, in the body frame
  Eigen::Vector3d Along(double s, double z) const;
  // one leg's tip relative to its stance tip at time t (along the direction, z up), and
  // whether it swings
  Eigen::Vector3d LegOffset(int leg, double t, bool* swing) const;
  void Odometry(const PerLeg<Eigen::Vector3d>& measured, const PerLeg<bool>& swing);
  void Replan(double t);
  // the cruise's length, and with it when the speed is back to 0 and when the walk ends
  void SetCruise(double cruise_s);
  WalkOutput Stop(double t, const BusReadings& bus);  // the overload's cycle
  void Step(double dt, const BusReadings& bus, WalkOutput* out);  // walking
  void Settle(double t, WalkOutput* out);                         // after a stop

  const StanceController& stance_ctl_;
  WalkParams params_;
  double period_ = 0, stance_ = 0, ramp_ = 0, cruise_ = 0, stop_ = 0, end_ = 0;
  double speed_ = 0;  // metre per second: the top speed, below the cruise's for a short walk
  PerLeg<double> offset_{};
  Eigen::Vector2d direction_;  // unit
  legipulation::OverloadMonitor monitor_;  // the load guard's reading of params_.threshold
  bool done_ = false;
  std::string stopped_;
  double stopped_at_ = -1;                // second: when the walk stopped (overload)
  PerLeg<Eigen::Vector3d> frozen_;       // the tips when it stopped (encoders, URDF)
  PerLeg<bool> stop_swing_{};            // the legs in the air then
  JointArray held_{};                    // the joints' positions then
  GoalFilter filter_;  // the goals' speed and acceleration limits, their feedforward
  double clock_ = 0;   // second: the gait's time
  double last_t_ = 0;
  bool started_ = false;
  PerLeg<Eigen::Vector3d> last_measured_;
  bool have_measured_ = false;
  PerLeg<bool> last_swing_{};
  double odometry_m_ = 0;
};

}  // namespace legi::control
