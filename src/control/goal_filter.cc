#include "legi/control/goal_filter.h"

#include <algorithm>
#include <cmath>

namespace legi::control {

double ClockFeed(double load_ratio, const GuardParams& p) {
  if (p.caution_frac >= 1) return 1.0;
  const double left = std::clamp((1.0 - load_ratio) / (1.0 - p.caution_frac), 0.0, 1.0);
  return std::max(p.min_feed, left * left);
}

double GoalFilter::FastestGoal(const JointArray& goals, const std::array<bool, kJoints>& skip,
                               double dt) const {
  double m = 0;
  for (int k = 0; k < kJoints; ++k) {
    if (!skip[k]) m = std::max(m, std::abs(goals[k] - last_[k]));
  }
  return dt > 0 ? m / dt : 0.0;
}

void GoalFilter::Limit(double dt, JointArray* goals) const {
  if (dt <= 0) return;
  const double dv = p_.max_joint_accel_radps2 * dt;
  const double v_max = p_.max_joint_speed_radps;
  for (int k = 0; k < kJoints; ++k) {
    const double v = std::clamp(((*goals)[k] - last_[k]) / dt, std::max(-v_max, speed_[k] - dv),
                                std::min(v_max, speed_[k] + dv));
    (*goals)[k] = last_[k] + v * dt;
  }
}

void GoalFilter::FeedForward(double dt, bool held, const std::array<bool, kJoints>& off,
                             const JointArray& goals, JointArray* velocity) {
  const double alpha = dt > 0 ? dt / (dt + p_.feedforward_time_constant_s) : 0.0;
  for (int k = 0; k < kJoints; ++k) {
    const double v = dt > 0 && !held ? (goals[k] - last_[k]) / dt : 0.0;
    speed_[k] = off[k] ? 0.0 : v;  // the acceleration limit's next reference
    feedforward_[k] += alpha * (v - feedforward_[k]);
    (*velocity)[k] = feedforward_[k];
  }
}

}  // namespace legi::control
