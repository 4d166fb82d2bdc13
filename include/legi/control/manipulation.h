// The 100 Hz legipulation loop: shift the torso for support, run the manipulating legs' tip
// trajectories through inverse kinematics, watch their efforts, and return to stance (at the
// end, or at once on overload), then shift the torso back.
//
// Sees only what the real robot's controller would: the servos' position and effort readings,
// the URDF kinematics and the obstacle as perception reported it.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/control/goal_filter.h"
#include "legi/control/stance.h"
#include "legi/legipulation/sequence.h"
#include "legi/scenario/robot_config.h"

namespace legi::control {

struct ManipulationParams : GuardParams {
  double shift_s = 1.0;    // second: torso shift before the legs move
  double unshift_s = 1.0;  // second: torso back to the middle at the end
  // tip speed and acceleration of the return to stance; the behaviour's own segments run at
  // its tip_speed_m_s (models/behaviours.yaml) with the other limits here. 0.15 m/s, the
  // middle of the sweep speeds that worked on the prototype (docs/robot.md: 0.12-0.18 m/s)
  trajectory::MotionLimits limits{0.15, 1.0, 1.5, 6.0};
  std::array<double, kJointsPerLeg> overload_threshold = kPaperLegThresholds;  // effort
  // How the abort protects the servos (their shutdown, 3500, is close above the threshold, and
  // a reading reaches the controller a bus cycle late, so against a rigid obstacle the load
  // rises a few hundred past the threshold before an abort takes hold):
  // - above caution_frac of its threshold on any watched joint, the manipulating legs' clock
  //   slows with the square of the share of the band left below the threshold, down to
  //   min_feed of real time, so that the load rises slowly when it nears the threshold; and
  //   the joint's trim (below) stops integrating, so that it does not wind up against an
  //   obstacle;
  // - the supporting legs are watched too (they share the shutdown), against
  //   supporting_threshold (the paper's 3200; the scenario's threshold is the manipulating
  //   legs');
  // - the manipulating legs' goals never ask a servo for more than stall_cap_frac of its
  //   threshold's torque at stall: the position error (at the servo's gain) and the fed-forward
  //   velocity (at the servo's torque-speed line) together, the error first. The reading then
  //   crosses the threshold when the leg stalls against the obstacle, but the load cannot run
  //   on past it while the reading is on its way (a joint pressed against an obstacle that
  //   slips and sticks loses its back-EMF at once: a thousand in one bus cycle, faster than a
  //   monitor of late readings sees). Uses `servo`, the servos' configuration (the
  //   controller set their gains; the defaults are the shipped MX-106's); a stall torque of 0
  //   turns the cap off;
  // - after an abort the tip first backs off along the push's reverse by back_off_m;
  // - every phase is guarded, not the motion alone: in the shift, the return and the unshift
  //   the same band slows the phase's clock (the torso's shift, the leg's way back), over every
  //   servo of the robot, and a reading at or over its threshold there is recorded
  //   (guard_events); the unshift never leans on a leg whose servo reports a hardware error
  //   (it takes the torso over the legs that still carry it).
  // (caution_frac and min_feed: GuardParams, goal_filter.h)
  bool watch_supporting = true;
  std::array<double, kJointsPerLeg> supporting_threshold = kPaperLegThresholds;  // effort
  double back_off_m = 0.03;  // metre
  double stall_cap_frac = 1.03;
  scenario::ServoConfig servo{};
  double return_lift_m = 0.06;                 // metre: how far a returning tip rises first
  // the goals' speed, acceleration and feedforward: GuardParams (goal_filter.h), as the walk's
  // The servos' position loop is proportional only: a load (the lifted leg's own weight, up to
  // about 2000 on the effort scale) holds each joint short of its goal by torque / gain (several
  // centimetres at the tip). The manipulating legs' goals are trimmed by the integral of what the
  // encoders measure short of the previous cycle's goal (an outer integral loop on the
  // encoders), with this time constant, and by at most trim_max_rad per joint.
  double trim_time_constant_s = 0.15;  // second; 0 turns the trim off
  double trim_max_rad = 0.06;          // radian
  // servo faults during the motion: a hardware error (torque off) on any servo, or a
  // manipulating joint without a status packet for more than this many bus cycles (its load
  // is not watched any more), abandons the motion and the legs return to stance from where
  // they are, as on overload; a servo with torque off is given its present position
  int max_silent_cycles = 5;
  // legs that do not carry the body (a servo shut down): the torso shifts over the others
  PerLeg<bool> not_supporting{};
};

// The servo bus as the controller reads it in one cycle.
struct BusReadings {
  JointArray positions{};  // radian, present positions of the last status packets
  JointArray efforts{};    // present current, mA (the paper's effort)
  std::array<bool, kJoints> fresh{};           // the status packet arrived this cycle
  std::array<bool, kJoints> hardware_error{};  // the servo reports a hardware error (torque off)
  // every servo answered with no error (what a plain positions-and-efforts cycle means)
  static BusReadings Healthy(const JointArray& positions, const JointArray& efforts);
};

// Why the motion was abandoned when it was not an overload.
struct FaultEvent {
  double time_s = 0;  // second, from the start of the manipulation
  int joint = -1;     // OpenSHC order
  std::string reason;
};

enum class Phase { kShift, kMotion, kReturn, kUnshift, kDone };
const char* PhaseName(Phase p);

// A reading at or over its threshold outside the motion (the motion's abandons it: overload()),
// as the guard saw it: the first of each phase.
struct GuardEvent {
  Phase phase = Phase::kShift;
  double time_s = 0;  // second, from the start of the manipulation
  int joint = -1;     // OpenSHC order
  double effort = 0;  // the reading
};

// What a control cycle decided.
struct ControlOutput {
  JointArray goals{};           // radian
  JointArray goal_velocity{};   // radian per second (fed forward)
  Phase phase = Phase::kShift;
  // desired tip of each manipulating leg, body frame (at the shifted torso), metre
  std::vector<std::pair<int, Eigen::Vector3d>> desired_tips;
  double ik_error_m = 0;        // worst IK position error this cycle (outside the workspace)
  std::string segment;          // the first manipulating leg's trajectory segment, "" if none

  // back to a default output, keeping what the containers hold room for
  void Clear();
};

class ManipulationController {
 public:
  // obstacle in the body frame when perceived (torso in the middle). Throws
  // std::invalid_argument when the behaviour cannot be planned.
  ManipulationController(const StanceController& stance, const scenario::BehaviourSpec& behaviour,
                         const std::vector<int>& legs, const legipulation::ObstacleView& obstacle,
                         const ManipulationParams& params);

  // one control cycle at time t (second, from the start of the manipulation) with the servos'
  // latest readings: positions (radian) and efforts
  // (the output is the controller's own, valid until the next Tick: the 100 Hz loop allocates
  // nothing)
  const ControlOutput& Tick(double t, const JointArray& positions, const JointArray& efforts);
  // the same with the bus's status: lost packets and hardware errors
  const ControlOutput& Tick(double t, const BusReadings& bus);

  bool done() const { return phase_ == Phase::kDone; }
  Phase phase() const { return phase_; }
  const std::optional<legipulation::OverloadEvent>& overload() const { return overload_; }
  // a servo fault that abandoned the motion, if one did
  const std::optional<FaultEvent>& fault() const { return fault_; }
  // readings at or over their thresholds in the shift, return and unshift (each phase's first)
  const std::vector<GuardEvent>& guard_events() const { return guard_events_; }
  // where the unshift takes the torso (body frame, metre): the middle, or over the legs that
  // still carry it when a servo reports a hardware error
  Eigen::Vector2d unshift_target() const { return unshift_target_; }
  // a manipulating leg given up after one of its servos reported a hardware error in the
  // motion: it does not return, its other servos hold where they were
  bool given_up(int leg) const { return given_up_[leg]; }
  const std::vector<legipulation::LegPlan>& plans() const { return plans_; }
  const std::vector<int>& legs() const { return legs_; }
  Eigen::Vector2d shift() const { return shift_; }
  double max_ik_error_m() const { return max_ik_error_m_; }

 private:
  // back_off: metre, body frame; the tip's first move (zero for none)
  void StartReturn(double t, const JointArray& positions,
                   const Eigen::Vector3d& back_off = Eigen::Vector3d::Zero());
  // the motion abandoned (overload or fault): hold at the measured positions, then return
  void Abandon(double t, const JointArray& positions);
  void BuildPlans(const std::vector<Eigen::Vector3d>& starts);
  double ReturnDuration() const;  // the longest return of the legs not given up
  JointArray Solve(const Eigen::Vector2d& shift, const PerLeg<Eigen::Vector3d>& tips_stance_frame,
                   double* err);
  // the steps of a cycle (Tick), in their order
  void UpdateTrim(const BusReadings& bus, double dt);
  bool CheckOverload(double t, const BusReadings& bus);  // true: the motion was abandoned
  double Feed(const JointArray& efforts) const;           // the phase's clock rate, 0..1
  void Guard(double t, const BusReadings& bus);           // a phase's first reading over
  // the torso shift that rests on every leg but the ones marked
  Eigen::Vector2d SupportOver(const PerLeg<bool>& not_supporting) const;
  bool CheckFault(double t, const BusReadings& bus);     // true: the motion was abandoned
  void AdvancePhase(double t, const BusReadings& bus);
  JointArray GoalsAt(double clock, ControlOutput* out, double* err);
  void LimitGoals(const BusReadings& bus, double dt, bool aborted, ControlOutput* out);
  void FeedForward(const BusReadings& bus, double dt, bool aborted, ControlOutput* out);
  void CapLoad(const BusReadings& bus, ControlOutput* out) const;
  void ApplyTrim(double clock, ControlOutput* out) const;

  const StanceController& stance_;
  scenario::BehaviourSpec behaviour_;
  legipulation::ObstacleView obstacle_;  // at the shifted torso
  ManipulationParams params_;
  std::vector<int> legs_;
  legipulation::OverloadMonitor monitor_, support_monitor_;
  std::vector<int> supporting_;  // the legs support_monitor_ watches (none unless watch_supporting)
  std::vector<int> non_manipulating_;  // every leg but the manipulating ones (the guard's)
  std::array<scenario::ServoConfig, kJointsPerLeg> joint_servo_;  // params_.servo.ForJoint(j)
  Eigen::Vector2d shift_ = Eigen::Vector2d::Zero();
  std::vector<legipulation::LegPlan> plans_;
  std::vector<trajectory::Trajectory> returns_;
  Phase phase_ = Phase::kShift;
  double phase_start_ = 0;
  std::optional<legipulation::OverloadEvent> overload_;
  std::optional<FaultEvent> fault_;
  std::vector<GuardEvent> guard_events_;
  PerLeg<bool> given_up_{};  // manipulating legs with a servo off: they hold at held_
  JointArray held_{};
  Eigen::Vector2d unshift_target_ = Eigen::Vector2d::Zero();
  std::array<int, kJoints> silent_cycles_{};
  std::array<bool, kJoints> known_errors_{};  // hardware errors already there at the first cycle

  GoalFilter filter_;  // the goals' speed and acceleration limits, their feedforward
  ControlOutput out_;  // the last Tick's
  double last_t_ = -1;
  double clock_ = 0;  // second: the trajectories' own time within the current phase
  JointArray trim_{};         // radian: integral trim of the manipulating legs' goals
  double max_ik_error_m_ = 0;
};

}  // namespace legi::control
