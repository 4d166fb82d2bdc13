#include "legi/mission/mission.h"

#include <algorithm>
#include <cmath>

namespace legi::mission {

PerLeg<bool> LegsWithHardwareError(const control::BusReadings& bus) {
  PerLeg<bool> legs{};
  for (int k = 0; k < kJoints; ++k) legs[LegOf(k)] = legs[LegOf(k)] || bus.hardware_error[k];
  return legs;
}

Mission::Mission(const kinematics::RobotKinematics& kin, const scenario::Scenario& s,
                 const scenario::BehaviourSpec& behaviour)
    : leg_(s.leg), behaviour_(behaviour), attempts_(s.attempts), walk_(s.walk.enabled) {
  const Eigen::Vector3d& half = kin.torso_half_extents();
  const Eigen::Vector3d& c = kin.torso_center();
  path_ = scenario::PathCorridor(c.x() + half.x(), half.y());
  reachable_ = path_;
  reachable_.x_max_m = std::min(path_.x_max_m, s.perception.workspace.x_max_m);
}

bool Mission::InPath(const perception::Detection& d) const {
  scenario::Object box;
  box.shape = scenario::Shape::kBox;
  // the box's size along body x, y is its footprint's (an Object's L is along y at yaw 0)
  box.size_m = {d.box.size_m.y(), d.box.size_m.x(), d.box.size_m.z()};
  return scenario::InCorridor(box, {d.box.center_m.x(), d.box.center_m.y(), d.box.yaw_rad},
                              reachable_);
}

std::string Mission::Overloaded(const control::BusReadings& bus) const {
  for (int k = 0; k < kJoints; ++k) {
    if (bus.fresh[k] && std::abs(bus.efforts[k]) >= stance_threshold_[JointType(k)]) {
      return JointName(k) + " reads " + std::to_string(std::lround(std::abs(bus.efforts[k]))) +
             " standing";
    }
  }
  return "";
}

Act Mission::Decide(const std::optional<perception::Detection>& latest,
                    const control::BusReadings& bus, bool for_walk,
                    const scenario::BehaviourSpec* behaviour) const {
  Act a;
  if (!latest || !latest->detected || (!for_walk && !InPath(*latest))) return a;
  if (const std::string over = Overloaded(bus); !over.empty()) {
    a.why_not = "not acted: " + over + " (at or over its threshold)";
    return a;
  }
  const perception::Detection& det = *latest;
  a.obstacle.key_points_m = det.key_points_m;
  a.obstacle.center_m = det.box.center_m;
  a.obstacle.ground_z_m = det.ground_found ? -det.ground.offset_m : 0.0;
  a.not_supporting = LegsWithHardwareError(bus);
  a.legs = behaviour ? legipulation::ChooseLegs(scenario::LegChoice::kAuto, *behaviour,
                                                a.obstacle, a.not_supporting)
                     : legipulation::ChooseLegs(leg_, behaviour_, a.obstacle, a.not_supporting);
  if (a.legs.empty()) {
    a.why_not = "no leg left to manipulate with (a servo reports a hardware error)";
    return a;
  }
  a.act = true;
  return a;
}

bool Mission::Retry(int attempt, const AttemptEnd& end, const control::BusReadings& bus) const {
  return attempt + 1 < attempts_ && MayActAgain(end, bus);
}

bool Mission::MayActAgain(const AttemptEnd& end, const control::BusReadings& bus) const {
  if (end.overload) return false;
  return !(end.fault_joint >= 0 && bus.hardware_error[end.fault_joint]);
}

bool Mission::ShouldWalk(const control::BusReadings& bus, std::string* why) const {
  if (!walk_) return false;
  for (int k = 0; k < kJoints; ++k) {
    if (bus.hardware_error[k]) {
      if (why) *why = "not walked: " + JointName(k) + " reports a hardware error (torque off)";
      return false;
    }
  }
  if (const std::string over = Overloaded(bus); !over.empty()) {
    if (why) *why = "not walked: " + over + " (at or over its threshold)";
    return false;
  }
  return true;
}

}  // namespace legi::mission
