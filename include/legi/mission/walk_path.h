// The walk's path, planned from what the robot saw before it walks (its last look's detection)
// and its own kinematics, never from the simulation: straight ahead when the feet's path is
// clear; else a step sideways within the lane that puts the obstacle beside the robot's legs
// (or under its body, between them), a walk past it, and back to the line to the goal.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/scenario/perception_params.h"
#include "legi/scenario/scenario.h"

namespace legi::mission {

// one straight part of the walk, in the body frame at its start (the robot does not turn)
struct WalkLeg {
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // unit
  double distance_m = 0;
};

struct WalkPath {
  std::vector<WalkLeg> legs;  // in order; empty when there is no way past
  double offset_m = 0;        // the sideways step: the torso's offset from the line, left +
  bool passable = true;       // false: no offset within the lane clears the obstacle
  bool at_feet = false;       // not passable for the box is at the front feet (moved, it may be)
  std::string why;            // what the plan did and why, for the record
};

// Clearances of the plan (metre), the robot's own figures: how far the obstacle must stay from
// the legs and the body, and how much of the lane the step may use (the walk's own drift
// takes the rest)
struct PathMargins {
  double legs_m = 0.04;   // the links' half thickness and the box's edge as perceived (1 cm voxels)
  double lane_m = 0.02;   // of walk.lane_m kept for the walk's drift across its line
  double past_m = 0.05;   // beyond the obstacle before the walk turns back to its line
  double step_m = 0.005;  // the offsets tried, this far apart
  double edge_m = 0.02;   // a box this near the edge of what perception sees may go on past it
};

// walk.distance_m straight ahead, unplanned (walk.around off)
WalkPath StraightWalk(const scenario::WalkSpec& walk);

// kin and stance_q: the robot's URDF and its stance (where the legs are when it walks);
// look: the box of the look before the walk (none, or not detected: the path is clear as far
// as the robot knows); seen: the part of the world perception looks at (its passthrough), for
// a box cut by its edge, or by the image's (Detection::cut_*), may go on beyond it.
WalkPath PlanWalk(const kinematics::RobotKinematics& kin, const JointArray& stance_q,
                  const std::optional<perception::Detection>& look, const scenario::WalkSpec& walk,
                  const scenario::Workspace& seen, const PathMargins& margins = {});

}  // namespace legi::mission
