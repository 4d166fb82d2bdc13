// The trial's walk (trial_run.h): straight ahead, or with walk.around planned from looks.
#include <algorithm>
#include <cmath>

#include "legi/mission/walk_path.h"
#include "observers/walk_watch.h"
#include "scoring.h"
#include "trial_run.h"
#include "trial_setup.h"

namespace legi::experiment::internal {

// the scenario's walk from where the robot stands: a look first, the path planned from what it
// shows (mission/walk_path.h: straight, or aside within the lane, past and back), each straight
// part walked in turn
void TrialRun::Walk() {
  std::string why;
  if (!mission_.ShouldWalk(ReadBus(sim_), &why)) {
    if (!why.empty()) r_.note = why;
    return;
  }
  mission::WalkPath path = s_.walk.around ? PlanTheWalk() : mission::StraightWalk(s_.walk);
  // a box the walk cannot pass within its lane: the behaviour again while the mission allows
  // (the box may still be within the legs' reach), then a fresh look and plan
  while (!path.passable && may_retry_ && mission_.LookBefore(r_.attempts)) {
    const int before = r_.attempts;
    Attempt(r_.attempts, true);
    if (r_.attempts == before) break;  // not acted on
    Observe();
    path = PlanTheWalk();
  }
  TrialRecord::Walk& w = r_.walk;
  w.plan = path.why;
  w.offset_m = path.offset_m;
  if (!path.passable) {  // the walk the scenario asks for is not made: blocked, at stance
    walk_refused_ = true;
    r_.note = path.why;
    return;
  }
  w.walked = true;
  w.gait = s_.walk.gait;
  w.commanded_m = s_.walk.distance_m;
  w.lane_m = s_.walk.lane_m;
  EnsureLog();
  WalkWatch watch(sim_, w, start_);
  loop_.Observe(&watch);
  const sim::TorsoPose from = sim_.Torso();
  const double t0 = sim_.time();
  watch.walking = true;
  w.stopped_reason = "completed";
  for (const mission::WalkLeg& leg : path.legs) {
    control::WalkParams p = WalkParamsOf(s_);
    p.distance_m = leg.distance_m;
    p.direction = leg.direction;
    control::WalkController ctl(stance_, p);
    // the odometry may stretch the cruise (Replan: up to twice the distance)
    const double longest = 2 * p.distance_m / p.speed_m_s + 3 * ctl.period_s();
    loop_.Walk(ctl, std::max(ctl.duration_s(), longest) + o_.max_motion_s);
    w.stopped_reason = ctl.stopped_reason();
    if (w.stopped_reason != "completed") break;  // an overload stops the whole walk
  }
  watch.walking = false;
  loop_.Unobserve(&watch);
  w.duration_s = sim_.time() - t0;
  loop_.Stand(o_.walk_settle_s);
  MeasureWalk(sim_, from, start_, s_.walk, &r_.walk);
}

// walk.around: a look, and the walk's path from what it shows
mission::WalkPath TrialRun::PlanTheWalk() {
  StandLooking(true);  // what lies ahead now, as the robot sees it, its own legs left out
  return mission::PlanWalk(kin_, stance_.stance_q(), perception_.Latest(), s_.walk,
                           s_.perception.workspace);
}

}  // namespace legi::experiment::internal
