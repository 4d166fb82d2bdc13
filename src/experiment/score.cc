// The scorer's rule: a trial's outcome from what the physics did (docs/outcomes.md).
#include <cmath>
#include <cstdio>

#include <mujoco/mujoco.h>

#include "legi/experiment/trial.h"
#include "rules.h"
#include "scoring.h"

namespace legi::experiment {

scenario::Outcome Score(const ScoreInput& in) {
  using scenario::Outcome;
  if (in.any_shutdown) return Outcome::kShutdown;
  if (in.fell) return Outcome::kFell;
  // a walk that touched an object: the path was not clear, whatever the manipulation did
  if (in.walked && in.walk_contact) return Outcome::kBlocked;
  const bool walk_failed = in.walked && !in.walk_complete;
  // an obstacle the leg could not move (the overload abort) and the walk could not pass: the
  // walk's answer, blocked (the record keeps overload_triggered)
  if (in.overload_abort) return walk_failed ? Outcome::kBlocked : Outcome::kOverloadAbort;
  if (!in.obstacle_at_start) return walk_failed ? Outcome::kBlocked : Outcome::kNoObstacle;
  if (in.obstacle_at_end && in.fault_abort) return Outcome::kFaultAbort;
  if (in.obstacle_at_end) return in.detected ? Outcome::kBlocked : Outcome::kNotDetected;
  if (walk_failed) return Outcome::kBlocked;
  return in.manipulated ? Outcome::kCleared : Outcome::kBlocked;
}

namespace internal {

// world pose -> body frame of a torso pose
std::array<double, 3> ToBody(const std::array<double, 3>& w, const sim::TorsoPose& t) {
  double c = std::cos(t.yaw_rad), s = std::sin(t.yaw_rad);
  double dx = w[0] - t.position.x(), dy = w[1] - t.position.y();
  double yaw = std::remainder(w[2] - t.yaw_rad, 2 * M_PI);
  return {c * dx + s * dy, -s * dx + c * dy, yaw};
}

// the true key points of an object, as a perfect perception would report them (scorer only)
std::array<Eigen::Vector3d, 5> TrueKeyPoints(const scenario::Object& o,
                                             const std::array<double, 3>& pose_body,
                                             double ground_z) {
  perception::Box box;
  box.center_m = Eigen::Vector3d(pose_body[0], pose_body[1], ground_z + o.Height() / 2);
  // the box's x axis is the one nearest body x (perception's convention)
  double yaw = std::remainder(pose_body[2], M_PI / 2);
  bool swapped = std::abs(std::remainder(pose_body[2] - yaw, M_PI)) > 1e-6;
  double dx = 2 * o.HalfX(), dy = 2 * o.HalfY();
  if (swapped) std::swap(dx, dy);
  box.size_m = Eigen::Vector3d(dx, dy, o.Height());
  box.yaw_rad = yaw;
  return perception::KeyPoints(box);
}

std::string BlockedWhy(const TrialRecord& r, int in_path, const std::string& in_path_name) {
  char text[256];
  const TrialRecord::Walk& w = r.walk;
  if (w.walked && w.obstacle_contact) {
    std::snprintf(text, sizeof text, "the walk touched '%s' with %s at %.1f s",
                  w.contact_object.c_str(), w.contact_robot_body.c_str(), w.contact_time_s);
    return text;
  }
  if (in_path >= 0) {
    const auto& at = r.object_final_m[in_path];
    std::snprintf(text, sizeof text,
                  "'%s' is still in the path corridor, at (%.2f, %.2f) m, after %d attempt(s)",
                  in_path_name.c_str(), at[0], at[1], r.attempts);
    return text;
  }
  if (w.walked && w.stopped_reason != "completed") {
    std::snprintf(text, sizeof text, "the walk stopped (%s) after %.2f m of %.2f m",
                  w.stopped_reason.c_str(), w.distance_m, w.commanded_m);
    return text;
  }
  if (w.walked && !w.in_lane) {
    std::snprintf(text, sizeof text, "the walk left its lane: the torso %.3f m off the line ahead "
                  "(lane %.3f m)", w.max_lane_offset_m, w.lane_m);
    return text;
  }
  if (w.walked && !w.reached_goal) {
    std::snprintf(text, sizeof text, "the walk ended %.3f m from its goal (at most %.2f m)",
                  w.goal_error_m, kWalkGoalToleranceM);
    return text;
  }
  return "the obstacle left the path without the robot acting on it";
}


// where the walk took the torso, against its goal and lane, and what it cost
void MeasureWalk(const sim::Simulation& sim, const sim::TorsoPose& from,
                 const sim::TorsoPose& start, const scenario::WalkSpec& walk,
                 TrialRecord::Walk* walk_record) {
  TrialRecord::Walk& w = *walk_record;
  const sim::TorsoPose to = sim.Torso();
  const std::array<double, 3> moved =
      ToBody({to.position.x(), to.position.y(), to.yaw_rad}, from);
  w.distance_m = moved[0];
  w.lateral_drift_m = moved[1];
  w.heading_drift_deg = moved[2] * 180 / M_PI;
  // the feet's path: the goal straight ahead of the torso at start, and the lane about that line
  const std::array<double, 3> end = ToBody({to.position.x(), to.position.y(), to.yaw_rad}, start);
  w.goal_error_m = std::hypot(end[0] - walk.distance_m, end[1]);
  w.reached_goal = w.goal_error_m <= kWalkGoalToleranceM;
  w.in_lane = w.max_lane_offset_m <= w.lane_m;
  double mass = 0;
  const mjModel* m = sim.model();
  for (int b = 0; b < m->nbody; ++b) {
    if (m->body_rootid[b] == m->body_rootid[sim.robot().root_body]) mass += m->body_mass[b];
  }
  const double g = std::abs(m->opt.gravity[2]);
  w.cost_of_transport = w.distance_m > 0 ? w.positive_work_j / (mass * g * w.distance_m) : 0;
}

}  // namespace internal
}  // namespace legi::experiment
