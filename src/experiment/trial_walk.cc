// The trial's walk (trial_run.h): straight ahead, or with walk.around planned from looks.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "legi/mission/walk_path.h"
#include "observers/walk_watch.h"
#include "scoring.h"
#include "trial_run.h"
#include "trial_setup.h"

namespace legi::experiment::internal {

namespace {
constexpr double kArrivedM = 0.02;  // metre: less than this left to the goal, the walk is over
constexpr int kMostLooks = 20;      // looks in one walk, at most
// metre: a look's box whose centre is further than this from every object's true centre
// stands for none of them (the box seen is the part in view: of a box cut by the view's edge,
// its centre lies off the object's by up to half its size)
constexpr double kMatchM = 0.2;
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
  touched_ = watch.touched;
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
    mission::WalkPath path = PlanTheWalk(rest, look + 1);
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
      path = PlanTheWalk(rest, look + 1);
    }
    w.plan += (w.plan.empty() ? "" : "; ") + path.why;
    if (std::abs(path.offset_m) > std::abs(w.offset_m)) w.offset_m = path.offset_m;
    if (!path.passable) {  // the walk the scenario asks for is not made: blocked, at stance
      walk_refused_ = true;
      if (perception_.Latest()) refused_at_ = ObjectSeen(*perception_.Latest());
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
mission::WalkPath TrialRun::PlanTheWalk(const scenario::WalkSpec& rest, int look) {
  StandLooking(true);  // what lies ahead now, as the robot sees it, its own legs left out
  const mission::WalkPath path = mission::PlanWalk(kin_, stance_.stance_q(), perception_.Latest(),
                                                   rest, walk_look_->workspace);
  if (video_) video_->ShowLook(sim_, perception_.Latest(), path, look);
  NoteThePlan(path);
  return path;
}

// what a look's plan did about the object it saw in the way (a step past, or none within the
// lane): that object's course in the record; a box the walk passes straight is not in the way
void TrialRun::NoteThePlan(const mission::WalkPath& path) {
  const auto& look = perception_.Latest();
  if (r_.obstacles.empty() || !look || (path.passable && path.offset_m == 0)) return;
  char text[64];
  if (path.passable) {
    std::snprintf(text, sizeof text, "stepped past, %.3f m %s", std::abs(path.offset_m),
                  path.offset_m > 0 ? "left" : "right");
  } else {
    std::snprintf(text, sizeof text, "no way past: %s",
                  path.at_feet ? "at the front feet" : "not within the lane");
  }
  ObstacleAction(ObjectSeen(*look), text);
}

int TrialRun::ObjectSeen(const perception::Detection& det) const {
  if (!det.detected) return -1;
  const sim::TorsoPose now = sim_.Torso();
  const Eigen::Vector3d c = now.position + now.orientation * det.box.center_m;
  int best = -1;
  double nearest = kMatchM;
  for (size_t i = 0; i < world_.objects.size(); ++i) {
    const std::array<double, 3> p = sim_.ObjectPose(static_cast<int>(i));
    const double d = std::hypot(p[0] - c.x(), p[1] - c.y());
    if (d < nearest) {
      nearest = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

double TrialRun::TravelNow() const {
  const Eigen::Vector3d p = sim_.Torso().position;
  return ToBody({p.x(), p.y(), 0}, start_)[0];
}

void TrialRun::ObstacleAction(int i, const std::string& action) {
  if (i < 0 || i >= static_cast<int>(r_.obstacles.size())) return;
  TrialRecord::Obstacle& o = r_.obstacles[i];
  if (!o.met) {
    o.met = true;
    o.met_at_m = TravelNow();
  }
  o.actions.push_back(action);
}

// each object at the end: touched while walking, the one the walk refused at, passed (the torso
// ended beyond its centre along the line), or not reached
void TrialRun::ObstaclesAtTheEnd() {
  for (size_t i = 0; i < r_.obstacles.size(); ++i) {
    const int k = static_cast<int>(i);
    const double x = ToBody(sim_.ObjectPose(k), start_)[0];
    std::string& end = r_.obstacles[i].final_result;
    if (touched_.count(k)) end = "touched";
    else if (k == refused_at_) end = "blocked";
    else if (r_.walk.walked && x < r_.walk.distance_m) end = "passed";
    else end = "not_reached";
  }
}

}  // namespace legi::experiment::internal
