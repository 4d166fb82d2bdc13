// The robot's own decisions in a trial: when to look, whether to act on what it saw, with which
// leg, whether to try again, and whether to walk. What it decides from is what a controller on
// the robot has: the detections perception reports, the servo bus's readings (encoders, present
// currents, the hardware error bit), its URDF and the scenario's choices. It cannot reach the
// simulation: this library links neither MuJoCo nor the sim or sensor libraries, and a test
// fails if it does (tests/mission).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/control/manipulation.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/legipulation/sequence.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/scenario/behaviour_spec.h"
#include "legi/scenario/corridor.h"
#include "legi/scenario/scenario.h"

namespace legi::mission {

// What a manipulation ended with, as the controller knows it.
struct AttemptEnd {
  bool overload = false;  // the monitor abandoned the motion on an effort reading
  int fault_joint = -1;   // a servo fault abandoned it (OpenSHC order), -1 when none
};

// A decision to act, or why not.
struct Act {
  bool act = false;
  std::vector<int> legs;        // the manipulating legs
  PerLeg<bool> not_supporting{};  // legs with a servo reporting a hardware error
  legipulation::ObstacleView obstacle;  // what perception reported, body frame
  std::string why_not;          // for the record, when act is false; "" when nothing was seen
};

class Mission {
 public:
  // kin: the robot's URDF (the torso's size sets the path); workspace_x_max_m: the front legs'
  // reach ahead (perception's workspace), beyond which an obstacle is not one to manipulate
  Mission(const kinematics::RobotKinematics& kin, const scenario::Scenario& s,
          const scenario::BehaviourSpec& behaviour);

  // the path the robot needs, body frame, from its URDF (docs/outcomes.md's corridor), and its
  // part within the front legs' reach
  const scenario::Corridor& path() const { return path_; }
  const scenario::Corridor& reachable() const { return reachable_; }

  // look before attempt k (from 0)? The first look follows the settle; every later attempt
  // looks afresh, for the obstacle may have moved.
  bool LookBefore(int attempt) const { return attempt < attempts_; }

  // is the box perception reported in the reachable path?
  bool InPath(const perception::Detection& d) const;

  // act on the newest detection of the look, with the bus as last read? for_walk: the box is
  // in the walk's way (mission/walk_path.h found no way past it), whether or not it is in the
  // path corridor; with `behaviour` (the walk's own, walk.at_feet_behaviour) its legs are
  // chosen by its rule, not by the scenario's `leg`
  Act Decide(const std::optional<perception::Detection>& latest, const control::BusReadings& bus,
             bool for_walk = false, const scenario::BehaviourSpec* behaviour = nullptr) const;

  // after attempt k (from 0) ended so: another look and attempt? Not after an overload (the
  // obstacle is too heavy for the leg: the paper's behaviour), not after a servo fault whose
  // servo still reports a hardware error (it stays off until a power cycle), not past the
  // scenario's attempts. Lost status packets are not final.
  bool Retry(int attempt, const AttemptEnd& end, const control::BusReadings& bus) const;
  // after a manipulation ended so, may the robot manipulate again at all (the walk's pushes)?
  // Not after an overload, nor with a servo reporting a hardware error.
  bool MayActAgain(const AttemptEnd& end, const control::BusReadings& bus) const;

  // walk at the end? Only with every servo answering without a hardware error (a leg with a
  // servo off cannot carry its share of a gait) and none at or over its threshold. why gets
  // the reason when not. Decide does not act on an overloaded servo either.
  bool ShouldWalk(const control::BusReadings& bus, std::string* why) const;

 private:
  scenario::LegChoice leg_;
  scenario::BehaviourSpec behaviour_;
  int attempts_;
  bool walk_;
  scenario::Corridor path_, reachable_;
  // the supporting legs' threshold, on every servo while the robot stands
  std::array<double, kJointsPerLeg> stance_threshold_ =
      control::ManipulationParams{}.supporting_threshold;
  // "" or which servo reads at or over its threshold
  std::string Overloaded(const control::BusReadings& bus) const;
};

// legs with a servo whose status packet reports a hardware error (torque off)
PerLeg<bool> LegsWithHardwareError(const control::BusReadings& bus);

}  // namespace legi::mission
