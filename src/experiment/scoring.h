// The scorer's geometry and its words, private to the experiment module: it alone reads the
// simulation's truth (docs/outcomes.md).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

#include "legi/experiment/trial.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/scenario/scenario.h"
#include "legi/sim/world.h"

namespace legi::experiment::internal {

// world pose (x, y, yaw) -> the body frame of a torso pose
std::array<double, 3> ToBody(const std::array<double, 3>& w, const sim::TorsoPose& t);

// the true key points of an object at pose_body (body frame at start, the floor at ground_z),
// as a perfect perception would report them
std::array<Eigen::Vector3d, 5> TrueKeyPoints(const scenario::Object& o,
                                             const std::array<double, 3>& pose_body,
                                             double ground_z);

// why a trial ended `blocked`, for its note: the scorer's rule that decided it. in_path: the
// obstacle left in the path corridor at the end (an index of r.object_final_m, -1 when none),
// in_path_name its name
std::string BlockedWhy(const TrialRecord& r, int in_path, const std::string& in_path_name);

// where the walk took the torso (from: its pose when the walk began; start: the body frame at
// the trial's start), against the goal and lane of `walk`, and what it cost: into the record
void MeasureWalk(const sim::Simulation& sim, const sim::TorsoPose& from,
                 const sim::TorsoPose& start, const scenario::WalkSpec& walk,
                 TrialRecord::Walk* walk_record);

}  // namespace legi::experiment::internal
