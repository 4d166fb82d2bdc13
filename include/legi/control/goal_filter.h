// What stands between a controller's goals and the servos, one for the manipulation and the
// walk alike (each controller keeps its own):
// - the load guard: near an overload threshold the controller's clock slows (ClockFeed), so
//   that a load rises slowly where it would otherwise run past the threshold by what a reading
//   a bus cycle late lets through;
// - the goal filter: each goal's speed and its change of speed are limited, as a servo's
//   profile velocity and profile acceleration would (a goal rate limited on one cycle and not
//   on the next steps and stops on alternate cycles, and the efforts chatter), and the goals'
//   velocity is fed forward low passed (an IK that hesitates between ticks would otherwise turn
//   into torque spikes through the servos' feedforward).
#pragma once

#include <algorithm>
#include <array>

#include "legi/common/robot_layout.h"

namespace legi::control {

struct GuardParams {
  // above caution_frac of its threshold on any watched servo the clock slows with the square of
  // the share of the band left below the threshold, down to min_feed of real time
  double caution_frac = 0.8;
  double min_feed = 0.05;
  // radian per second: the fastest a goal may move. Near awkward configurations a bounded
  // tip speed can still ask for joint speeds beyond the servo (2.36 rad/s at no load); the
  // manipulation's clock then slows so that no goal moves faster than this.
  double max_joint_speed_radps = 1.2;
  // radian per second squared: the fastest a goal's speed may change (about ten times what the
  // tip's own acceleration asks of a joint)
  double max_joint_accel_radps2 = 30.0;
  double feedforward_time_constant_s = 0.03;  // second: low pass on the fed-forward velocity
};

// The clock's rate, 0..1, for the largest |reading| / threshold over the watched servos
// (1 at the threshold): 1 below caution_frac, then the square of the share of the band left,
// never below min_feed.
double ClockFeed(double load_ratio, const GuardParams& p);

class GoalFilter {
 public:
  explicit GoalFilter(const GuardParams& p) : p_(p) {}
  // the goals before the first cycle (the stance's)
  void Start(const JointArray& goals) { last_ = goals; }
  // the last cycle's goals as sent (before any trim): the limits' reference, the IK's seed
  const JointArray& last() const { return last_; }
  // a servo that follows nothing (torque off): its goal is where it is
  void Hold(int k, double position) { last_[k] = position; }
  // a joint stopped where it is (an abort): its goal there, nothing fed forward
  void Stop(int k, double position) {
    last_[k] = position;
    feedforward_[k] = 0;
  }
  // radian per second: the fastest any goal would move from the last cycle's, servos in `skip`
  // aside
  double FastestGoal(const JointArray& goals, const std::array<bool, kJoints>& skip,
                     double dt) const;
  // A controller's clock step, at most `step`, whose goals move no faster than
  // max_joint_speed_radps: goals_at(s) gives the goals at the clock plus s; the step shrinks
  // (4 tries, never below a tenth of dt) while they would. *goals gets the last step's goals.
  // (a template: the 100 Hz loop allocates nothing)
  template <typename GoalsAt>
  double Pace(double dt, double step, const std::array<bool, kJoints>& skip, GoalsAt&& goals_at,
              JointArray* goals) const {
    *goals = goals_at(step);
    const double v_max = p_.max_joint_speed_radps;
    for (int i = 0; i < 4 && dt > 0 && FastestGoal(*goals, skip, dt) > v_max; ++i) {
      step = std::max(0.1 * dt, step * 0.95 * v_max / FastestGoal(*goals, skip, dt));
      *goals = goals_at(step);
    }
    return step;
  }
  // each goal's speed from the last cycle's within max_joint_speed_radps, and its change from
  // the last cycle's speed within max_joint_accel_radps2
  void Limit(double dt, JointArray* goals) const;
  // the goals' velocity, low passed, into `velocity`; on a held cycle (an abort's: the goals
  // were set where the joints are) the velocity fed in is zero. `off`: servos with torque off,
  // whose speed is no reference for the next cycle's limit
  void FeedForward(double dt, bool held, const std::array<bool, kJoints>& off,
                   const JointArray& goals, JointArray* velocity);
  void Commit(const JointArray& goals) { last_ = goals; }

 private:
  GuardParams p_;
  JointArray last_{};
  JointArray speed_{};        // radian per second: how fast each goal moved last cycle
  JointArray feedforward_{};  // radian per second: the low-passed goal velocity
};

}  // namespace legi::control
