// Leg sequences: a behaviour (data) and the obstacle's key points (perception) to a timed tip
// trajectory per manipulating leg; the choice of leg; the overload monitor.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/scenario/behaviour_spec.h"
#include "legi/scenario/scenario.h"
#include "legi/trajectory/trajectory.h"

namespace legi::legipulation {

// The obstacle as perception reports it (body frame, metre).
struct ObstacleView {
  std::array<Eigen::Vector3d, 5> key_points_m;  // the paper's Figure 4, in its order
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double ground_z_m = 0;                        // floor height in the body frame
};

// The leg(s) a behaviour uses: AL, AR, both, or auto (the leg on the side the obstacle reaches
// least into, so that it is swept towards the side it already leans to). Legs marked in
// `unusable` (a servo that shut down) are not used: auto takes the other front leg, and nothing
// is returned when no leg the choice allows is left.
std::vector<int> ChooseLegs(scenario::LegChoice choice, const scenario::BehaviourSpec& b,
                            const ObstacleView& obstacle,
                            const PerLeg<bool>& unusable = {});

// +1 for a left leg, -1 for a right one: the mirror of the behaviour's frame
double SideSign(int leg);

// The key point a leg uses: the behaviour's (numbered for the left leg), mirrored for a right leg.
Eigen::Vector3d KeyPointFor(const scenario::BehaviourSpec& b, int leg, const ObstacleView& o);

// The tip orientation that keeps the tarsus normal to the ground (its x axis straight down).
Eigen::Quaterniond TipDown();

// A leg's motion: the tip trajectory in the body frame (at the shifted torso).
struct LegPlan {
  int leg = -1;
  Eigen::Vector3d key_point_m = Eigen::Vector3d::Zero();
  trajectory::Trajectory trajectory;
};

// Where a leg's tip can get closest to a point (its workspace); identity when not given.
using ReachFn = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

// The behaviour's segments for one leg, from its tip's start (body frame). Every named point
// is first brought within the leg's reach: a point beyond it becomes the closest one the leg
// can reach, so the trajectory keeps the behaviour's shape as closely as the leg allows (the
// paper's rule) instead of stretching the leg into its singular pose. Throws
// std::invalid_argument when the behaviour's curves cannot be built.
LegPlan BuildLegPlan(const scenario::BehaviourSpec& b, int leg, const ObstacleView& obstacle,
                     const Eigen::Vector3d& tip_start, const trajectory::MotionLimits& limits,
                     const ReachFn& reach = nullptr);

// Back to stance from wherever the tip is: up, over, and down onto the stance tip. The way
// over bows away from the leg's mount (`mount`, body frame) by `bow_m`, so that the leg swings
// round extended instead of folding close to the torso. A non-zero `back_off` (metre, body
// frame) is a straight first segment, "back_off", by that much: after an abandoned push, the
// tip leaves the object along the push's reverse before it rises.
trajectory::Trajectory ReturnToStance(const Eigen::Vector3d& from, const Eigen::Vector3d& stance_tip,
                                      const trajectory::MotionLimits& limits,
                                      double lift_m = 0.06,
                                      const Eigen::Vector3d* mount = nullptr, double bow_m = 0.08,
                                      const Eigen::Vector3d& back_off = Eigen::Vector3d::Zero());

// Watches the manipulating legs' effort readings every control cycle.
struct OverloadEvent {
  double time_s = 0;
  int joint = -1;      // 0..29, OpenSHC order
  double effort = 0;   // the reading that crossed
  double threshold = 0;
};

class OverloadMonitor {
 public:
  // threshold per joint of a leg (coxa, coxat, femur, tibia, tarsus), absolute effort
  explicit OverloadMonitor(const std::array<double, kJointsPerLeg>& threshold) : threshold_(threshold) {}
  // the first reading of a watched leg at or over its threshold, if any
  std::optional<OverloadEvent> Check(double time_s, const JointArray& readings,
                                     const std::vector<int>& legs) const;
  // the largest |reading| / threshold over the watched legs' joints (1 at the threshold)
  double LoadRatio(const JointArray& readings, const std::vector<int>& legs) const;
  const std::array<double, kJointsPerLeg>& threshold() const { return threshold_; }

 private:
  std::array<double, kJointsPerLeg> threshold_;
};

}  // namespace legi::legipulation
