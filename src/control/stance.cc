#include "legi/control/stance.h"

#include <algorithm>
#include <cmath>

namespace legi::control {

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return 0.5 - 0.5 * std::cos(M_PI * s);
}

StanceController::StanceController(const kinematics::RobotKinematics& kin,
                                   const JointArray& stance_q, const StanceParams& params)
    : kin_(kin), stance_q_(stance_q), params_(params) {
  for (int l = 0; l < kLegs; ++l) {
    kinematics::LegVector q;
    for (int j = 0; j < kJointsPerLeg; ++j) q[j] = stance_q[JointIndex(l, j)];
    tips_[l] = kin_.leg(l).TipPose(q).translation();
  }
}

Eigen::Vector2d StanceController::SupportShift(int lifted_leg) const {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  int n = 0;
  for (int l = 0; l < kLegs; ++l) {
    if (l == lifted_leg) continue;
    c += tips_[l].head<2>();
    ++n;
  }
  c /= std::max(n, 1);
  c *= params_.support_margin_frac;
  if (c.norm() > params_.max_shift_m) c *= params_.max_shift_m / c.norm();
  return c;
}

JointArray StanceController::Goals(const Eigen::Vector2d& shift,
                                   const PerLeg<Eigen::Vector3d>& tips,
                                   const JointArray& seed, double* worst_error_m) const {
  JointArray out;
  const Eigen::Vector3d down(0, 0, -1);
  double worst = 0;
  for (int l = 0; l < kLegs; ++l) {
    kinematics::LegVector q;
    for (int j = 0; j < kJointsPerLeg; ++j) q[j] = seed[JointIndex(l, j)];
    // the torso moves by shift: in the moved body frame the tip is at tip - shift
    Eigen::Vector3d target = tips[l];
    target.head<2>() -= shift;
    kinematics::Posture posture;
    for (int j = 0; j < kJointsPerLeg; ++j) posture.q[j] = stance_q_[JointIndex(l, j)];
    posture.gain = params_.posture_gain;
    posture.max_step_rad = params_.posture_max_step_rad;
    kinematics::IkResult r = kinematics::TrackIk(kin_.leg(l), target, &down, q, 8, 0.02,
                                                 params_.posture_gain > 0 ? &posture : nullptr);
    if (r.position_error_m > 0.001) {
      // stuck in a local minimum (the tracking solver is local): the global solver, kept only
      // when its answer is near the current one, so the goals never jump to another branch
      kinematics::IkResult g = kinematics::SolveIk(kin_.leg(l), target, &down, q);
      if (g.position_error_m + 0.002 < r.position_error_m &&
          (g.q - q).cwiseAbs().maxCoeff() < 0.5) {
        r = g;
      }
    }
    worst = std::max(worst, r.position_error_m);
    for (int j = 0; j < kJointsPerLeg; ++j) out[JointIndex(l, j)] = r.q[j];
  }
  if (worst_error_m) *worst_error_m = worst;
  return out;
}

}  // namespace legi::control
