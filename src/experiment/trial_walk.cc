// The trial's walk (trial_run.h): straight ahead, or with walk.around planned from looks.
#include <algorithm>
#include <cmath>

#include "legi/mission/walk_path.h"
#include "observers/walk_watch.h"
#include "scoring.h"
#include "trial_run.h"
#include "trial_setup.h"

namespace legi::experiment::internal {

namespace {
constexpr double kArrivedM = 0.02;  // metre: less than this left to the goal, the walk is over
constexpr int kMostLooks = 20;      // looks in one walk, at most
}  // namespace

// the scenario's walk from where the robot stands: straight ahead, or (walk.around) planned
// from looks, and what it did
void TrialRun::Walk() {
  std::string why;
  if (!mission_.ShouldWalk(ReadBus(sim_), &why)) {
    if (!why.empty()) r_.note = why;
    return;
  }
  TrialRecord::Walk& w = r_.walk;
  w.gait = s_.walk.gait;
  w.commanded_m = s_.walk.distance_m;
  w.lane_m = s_.walk.lane_m;
  w.stopped_reason = "completed";
  EnsureLog();
  WalkWatch watch(sim_, w, start_);
  loop_.Observe(&watch);
  const sim::TorsoPose from = sim_.Torso();
  const double t0 = sim_.time();
  double progress = 0;
  if (s_.walk.around) {
    WalkAround(&watch, &progress);
  } else {
    WalkParts(mission::StraightWalk(s_.walk).legs, &watch, &progress);
  }
  loop_.Unobserve(&watch);
  if (!w.walked) return;  // refused before its first step: nothing walked
  w.odometry_m = progress;
  w.duration_s = sim_.time() - t0;
  loop_.Stand(o_.walk_settle_s);
  MeasureWalk(sim_, from, start_, s_.walk, &r_.walk);
}

// walk.around: look, plan from what the look shows (mission/walk_path.h), walk (a straight part
// only as far as the look saw), and again until the robot's odometry puts it at the goal; a box
// it cannot pass is pushed again while the mission allows, else the walk ends there, refused
void TrialRun::WalkAround(WalkWatch* watch, double* odometry_m) {
  TrialRecord::Walk& w = r_.walk;
  double& progress = *odometry_m;  // metre along the line, the walk's own odometry
  int pushes = 0;       // the walk's own manipulations (walk.pushes)
  for (int look = 0; look < kMostLooks && s_.walk.distance_m - progress > kArrivedM; ++look) {
    scenario::WalkSpec rest = s_.walk;
    rest.distance_m = s_.walk.distance_m - progress;
    mission::WalkPath path = PlanTheWalk(rest);
    if (video_) video_->ShowLook(sim_, perception_.Latest(), path, look + 1);
    while (!path.passable && may_act_ && pushes < s_.walk.pushes) {
      ++pushes;
      const int before = r_.attempts;
      // a box at the front feet is moved ahead of them (walk.at_feet_behaviour), any other
      // pushed again by the scenario's behaviour
      const scenario::BehaviourSpec& b = path.at_feet ? at_feet_ : behaviour_;
      w.plan += (w.plan.empty() ? "" : "; ") + path.why + "; so " + b.name;
      Attempt(r_.attempts, true, &b);
      if (r_.attempts == before) break;  // not acted on
      Observe();
      path = PlanTheWalk(rest);
      if (video_) video_->ShowLook(sim_, perception_.Latest(), path, look + 1);
    }
    w.plan += (w.plan.empty() ? "" : "; ") + path.why;
    if (std::abs(path.offset_m) > std::abs(w.offset_m)) w.offset_m = path.offset_m;
    if (!path.passable) {  // the walk the scenario asks for is not made: blocked, at stance
      walk_refused_ = true;
      r_.note = path.why;
      return;
    }
    // straight: as far as this look saw ahead, or all that is left when that is little more
    // (a short walk is mostly its ramps, and its odometry least sure)
    if (path.legs.size() == 1 && path.legs[0].distance_m > 1.5 * s_.walk.look_every_m) {
      path.legs[0].distance_m = s_.walk.look_every_m;
    }
    if (!WalkParts(path.legs, watch, &progress)) return;
  }
}

// the parts in turn; progress gains each part's travel along the line as its leg odometry has
// it; false when a servo reading stopped the walk
bool TrialRun::WalkParts(const std::vector<mission::WalkLeg>& parts, WalkWatch* watch,
                         double* progress) {
  TrialRecord::Walk& w = r_.walk;
  w.walked = true;
  watch->walking = true;
  for (const mission::WalkLeg& part : parts) {
    control::WalkParams p = WalkParamsOf(s_, controller_);
    p.distance_m = part.distance_m;
    p.direction = part.direction;
    // a part mostly across takes half the stride: at the full stride the stance circle's
    // sideways reach loaded a middle leg's femur past its threshold, and 4 of 50 course trials
    // ended in its protective shutdown (none of 10 at half)
    // and steps one leg at a time (wave): on a tripod, the one middle leg of its side held its
    // femur over the threshold at the first step across in 6 of 30 Object 2 walks
    if (std::abs(part.direction.y()) > std::abs(part.direction.x())) {
      p.stride_m /= 2;
      p.gait = "wave";
    }
    control::WalkController ctl(stance_, p);
    // the odometry may stretch the cruise (Replan: up to twice the distance)
    const double longest = 2 * p.distance_m / p.speed_m_s + 3 * ctl.period_s();
    loop_.Walk(ctl, std::max(ctl.duration_s(), longest) + o_.max_motion_s);
    *progress += ctl.odometry_m() * part.direction.x();
    w.stopped_reason = ctl.stopped_reason();
    if (w.stopped_reason != "completed") break;  // an overload stops the whole walk
  }
  watch->walking = false;
  return w.stopped_reason == "completed";
}

// walk.around: a look, and the path of the walk that is left from what it shows
mission::WalkPath TrialRun::PlanTheWalk(const scenario::WalkSpec& rest) {
  StandLooking(true);  // what lies ahead now, as the robot sees it, its own legs left out
  return mission::PlanWalk(kin_, stance_.stance_q(), perception_.Latest(), rest,
                           s_.perception.workspace);
}

}  // namespace legi::experiment::internal
