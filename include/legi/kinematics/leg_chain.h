// Kinematic chains of the robot's legs, read from the URDF with urdfdom.
//
// The controller side sees the robot only through this model (never MuJoCo's): forward
// kinematics, analytic Jacobians and damped least squares inverse kinematics for a 5-DoF leg.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"

namespace legi::kinematics {

using LegVector = Eigen::Matrix<double, kJointsPerLeg, 1>;

// One revolute joint: fixed transform from the parent joint's frame, then rotation about axis.
struct ChainJoint {
  std::string name;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // parent frame -> joint frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // in the joint frame
  double lower = 0, upper = 0;                               // radian
  double effort = 0;                                         // newton metre
  double velocity = 0;                                       // radian per second
};

// Frames of a leg at a configuration: every joint (after its rotation) and the tip.
struct LegFrames {
  std::array<Eigen::Isometry3d, kJointsPerLeg> joint;
  Eigen::Isometry3d tip;
};

class LegChain {
 public:
  LegChain() = default;
  LegChain(std::string leg, Eigen::Isometry3d mount, std::vector<ChainJoint> joints,
           Eigen::Isometry3d tip_offset);

  const std::string& leg() const { return leg_; }
  const std::vector<ChainJoint>& joints() const { return joints_; }
  const Eigen::Isometry3d& mount() const { return mount_; }  // body frame -> first joint's parent
  const Eigen::Isometry3d& tip_offset() const { return tip_offset_; }  // last joint -> tip

  // frames in the body frame
  LegFrames Frames(const LegVector& q) const;
  Eigen::Isometry3d TipPose(const LegVector& q) const { return Frames(q).tip; }
  // the chain's points in the body frame, from the mount through every joint to the tip: the
  // leg's links are the segments between them
  std::array<Eigen::Vector3d, kJointsPerLeg + 2> LinkPoints(const LegVector& q) const;

  // 6 x 5 geometric Jacobian of the tip (linear rows first) in the body frame
  Eigen::Matrix<double, 6, kJointsPerLeg> Jacobian(const LegVector& q) const;
  // the same from frames already computed (Frames(q))
  Eigen::Matrix<double, 6, kJointsPerLeg> Jacobian(const LegFrames& frames) const;

  LegVector Lower() const;
  LegVector Upper() const;
  LegVector Clamp(const LegVector& q) const;

 private:
  std::string leg_;
  Eigen::Isometry3d mount_ = Eigen::Isometry3d::Identity();
  std::vector<ChainJoint> joints_;
  Eigen::Isometry3d tip_offset_ = Eigen::Isometry3d::Identity();
};

// IK request: a tip position, and optionally the direction the tarsus should point along
// (its x axis, for example straight down to keep the tip normal to the ground).
struct IkOptions {
  int max_iterations = 100;
  double position_tolerance_m = 1e-4;     // metre
  double direction_tolerance_rad = 1e-3;  // radian
  double damping = 0.02;                  // DLS damping (metre-scaled)
  double direction_weight = 0.1;          // metre per radian: how much the direction counts
  double limit_margin_rad = 0.05;         // joint-limit avoidance starts this far from a limit
  double max_step_rad = 0.3;              // per iteration, per joint
  // SolveIk tries the closed-form solutions before any descent (false: only the descents from
  // the seed and the restart seeds, the solver as it was; kept as the benchmark's baseline)
  bool analytic_seed = true;
};

struct IkResult {
  LegVector q = LegVector::Zero();
  double position_error_m = 0;      // |desired - achieved| tip position
  double direction_error_rad = 0;   // angle between the desired and achieved tarsus direction
  int iterations = 0;
  bool converged = false;           // both errors within tolerance
};

// Global IK for a tip position and, when given, the tarsus direction. A seed that already solves
// the task is returned as it is. Otherwise the closed-form solutions from the leg's geometry
// (coxa and coxat put the leg's plane through the target and the direction, the planar
// femur-tibia pair knee up or down, the tarsus along the direction; for a position alone, a
// few tarsus directions in the plane nearest the seed's, then in the upright one) that are
// within the limits are tried nearest the seed first, each polished by a few damped least
// squares steps.
// When none converges (or options.analytic_seed is off): damped least squares from the seed,
// with joint-limit avoidance in the null space of the task and a Levenberg-Marquardt damping
// schedule (starts at options.damping, shrinks while steps lower the error, grows when they do
// not), then from a fixed set of restart seeds spread over the joint ranges, the best result
// kept (position first, then direction); `iterations` counts the descents' steps. Deterministic.
// Outside the workspace it returns the closest configuration it found (never throws) and
// reports the error: the trajectory's behaviour is followed as closely as the leg can (to plan
// within the leg's reach, use NearestReachable, whose answer does not depend on a seed).
IkResult SolveIk(const LegChain& chain, const Eigen::Vector3d& target_position,
                 const Eigen::Vector3d* target_direction, const LegVector& seed,
                 const IkOptions& options = IkOptions());

// The tracking IK's lowest-priority task: a pull towards a reference configuration (the
// leg's stance), inside what the position and direction tasks leave free.
struct Posture {
  LegVector q = LegVector::Zero();  // radian: the reference configuration
  double gain = 0.05;               // share of the error taken per iteration
  double max_step_rad = 0.002;      // radian per iteration and joint
};

// IK for following a trajectory: a few prioritised damped least squares steps from the previous
// solution, position first, then the tarsus direction in the position task's null space, then
// (when given) the posture, no restarts. The position task has strict priority: the step of
// the lower tasks is backtracked (halved, up to 6 times, then dropped) until the tip ends no
// further from the target than the position step alone leaves it, because the null space of
// the position Jacobian is only first order and a large direction step leaves it. Without the
// posture the redundant motion is free to wander (a leg pushed and brought back can come back
// on another branch); the posture keeps it near the reference. Continuous in the target (no
// jump to another branch of the solution), so that a servo following the result at 100 Hz sees
// no step; outside the workspace it stays at the closest configuration it reaches. (SolveIk is
// the global solver, with restarts.)
IkResult TrackIk(const LegChain& chain, const Eigen::Vector3d& target_position,
                 const Eigen::Vector3d* target_direction, const LegVector& previous,
                 int iterations = 8, double damping = 0.02, const Posture* posture = nullptr);

// Where a leg's tip can get to, closest to a point: for planning a trajectory that stays within
// the leg's reach (the paper's rule: beyond it, follow the behaviour as closely as the leg can).
struct ReachOptions {
  double limit_margin_rad = 0.06;  // radian: every joint stays this far inside its limits
  double tolerance_m = 1e-4;       // metre: a target this close to the workspace is reachable
};

struct ReachResult {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the target itself when reachable, else
                                                    // the closest point of the workspace
  LegVector q = LegVector::Zero();  // a configuration within the margins that puts the tip there
  double distance_m = 0;            // metre: from the target to the workspace
  bool reachable = false;           // distance_m under options.tolerance_m
  bool direction_reached = false;   // q also points the tarsus along the preferred direction
};

// The point of the leg's workspace closest to target, the workspace being where the tip gets
// with every joint at least options.limit_margin_rad inside its limits. A reachable target is
// its own answer; otherwise the answer is the minimum of the tip's distance to the target over
// that joint box, taken over descents from a fixed set of starts (closed-form guesses from the
// target, a grid over the joint ranges), the first of equally close ends kept. The point
// depends on the target, the chain and the options only: not on a seed, on the preferred
// direction, or on which local minimum another solver stops in. For a reachable target, q
// points the tarsus along preferred_direction (for example straight down; null for no
// preference) when SolveIk finds a way to, within the margins. Deterministic; never throws.
ReachResult NearestReachable(const LegChain& chain, const Eigen::Vector3d& target,
                             const Eigen::Vector3d* preferred_direction,
                             const ReachOptions& options = ReachOptions());

// The robot's six legs in OpenSHC order (AR BR CR CL BL AL), from a URDF file.
class RobotKinematics {
 public:
  // throws legi::InputError naming the file on a missing or malformed URDF
  static RobotKinematics FromUrdf(const std::string& path);

  const PerLeg<LegChain>& legs() const { return legs_; }
  const LegChain& leg(int i) const { return legs_[i]; }
  double total_mass_kg() const { return total_mass_kg_; }
  // the torso's box (base_link's collision box): half extents, metre, and its centre in the
  // body frame (what the robot knows of its own size, for the path it needs)
  const Eigen::Vector3d& torso_half_extents() const { return torso_half_extents_; }
  const Eigen::Vector3d& torso_center() const { return torso_center_; }
  // every leg's tip position, body frame, at the 30 joint angles q (the encoders': where the
  // tips are)
  PerLeg<Eigen::Vector3d> Tips(const JointArray& q) const;

 private:
  PerLeg<LegChain> legs_;
  double total_mass_kg_ = 0;
  Eigen::Vector3d torso_half_extents_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d torso_center_ = Eigen::Vector3d::Zero();
};

// leg `leg`'s five joints out of the 30
inline LegVector LegSlice(const JointArray& q, int leg) {
  LegVector v;
  for (int j = 0; j < kJointsPerLeg; ++j) v[j] = q[JointIndex(leg, j)];
  return v;
}

}  // namespace legi::kinematics
