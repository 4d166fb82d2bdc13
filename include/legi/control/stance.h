// Standing: joint goals that hold the stance legs' tips on the ground while the torso shifts
// (for support before a leg is lifted, as OpenSHC does), and lift a leg for manipulation.
//
// Sees the robot only as the controller on the real robot would: its URDF kinematics and the
// stance joint angles.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/kinematics/leg_chain.h"

namespace legi::control {

struct StanceParams {
  // 0..1: how far towards the centroid of the support polygon the torso moves. Half way keeps
  // the centre of mass 12 cm inside the five-leg polygon (9.7 cm unshifted) without taking
  // the manipulating leg's mount away from the obstacle.
  double support_margin_frac = 0.5;
  double max_shift_m = 0.06;         // metre: cap on the torso shift
  // the tracking IK's posture task: each leg is pulled towards its stance configuration inside
  // what the tip position and the tarsus direction leave free, so that a leg that was pushed
  // somewhere and brought back returns on the branch it left on (gain 0: no posture task)
  double posture_gain = 0.05;         // share of the configuration error per IK iteration
  double posture_max_step_rad = 0.002;  // radian per IK iteration and joint
};

class StanceController {
 public:
  StanceController(const kinematics::RobotKinematics& kin, const JointArray& stance_q,
                   const StanceParams& params = StanceParams());

  // stance tip positions, body frame at stance (metre)
  const PerLeg<Eigen::Vector3d>& stance_tips() const { return tips_; }

  // torso shift (body frame x, y) that moves the centre of the torso over the centroid of the
  // support polygon left when `lifted_leg` is off the ground (capped by max_shift_m)
  Eigen::Vector2d SupportShift(int lifted_leg) const;

  // joint goals with the torso shifted by `shift` (body frame, metre) and each leg's tip at
  // `tips[leg]` (stance frame: body frame before the shift). Tracking IK from `seed` (the
  // previous cycle's goals): continuous in the targets.
  JointArray Goals(const Eigen::Vector2d& shift, const PerLeg<Eigen::Vector3d>& tips,
                   const JointArray& seed, double* worst_error_m = nullptr) const;

  const kinematics::RobotKinematics& kinematics() const { return kin_; }
  const JointArray& stance_q() const { return stance_q_; }

 private:
  const kinematics::RobotKinematics& kin_;
  JointArray stance_q_;
  StanceParams params_;
  PerLeg<Eigen::Vector3d> tips_;
};

// a smooth 0..1 ramp over [0, 1] (zero velocity at both ends)
double SmoothStep(double s);

}  // namespace legi::control
