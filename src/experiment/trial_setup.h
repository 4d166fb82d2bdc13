// A trial's set-up, private to the experiment module: its seeds and world, its behaviour from
// the behaviours file, its walk checked against the legs' reach, its provenance.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "legi/common/rng.h"
#include "legi/control/stance.h"
#include "legi/control/walk.h"
#include "legi/experiment/trial.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/scenario/behaviour_spec.h"
#include "legi/sim/world.h"

namespace legi::experiment::internal {

// the trial's seed: the given one, else the scenario's seed + the trial's number
TrialSeeds SeedsOf(const scenario::Scenario& s, const TrialOptions& o);
sim::WorldSpec TrialWorld(const scenario::Scenario& s, const TrialSeeds& seeds,
                          const sim::ModelFiles& f);
std::string UrdfOf(const sim::ModelFiles& f);  // the robot's URDF, beside its MJCF
control::WalkParams WalkParamsOf(const scenario::Scenario& s,
                                 const scenario::ControllerConfig& controller);
// the walk looks' perception (walk.around: the passthrough across is walk.look_y_m); none
// without walk.around
std::optional<scenario::PerceptionParams> WalkLookParams(const scenario::Scenario& s);
// a stride or a step the legs cannot make is bad input (legi::InputError naming `walk`)
void CheckWalk(const scenario::Scenario& s, const control::StanceController& stance);
// checks the objects' placement, builds the plant, resets the simulation to its stance
// keyframe and returns the stance joint angles
JointArray AtStance(const scenario::Scenario& s, const TrialSeeds& seeds, sim::Simulation& sim);
// The behaviour `name` (the scenario's `key`: by default its behaviour) from the behaviours
// file. Throws legi::InputError naming the scenario's key, the known behaviours and the file.
scenario::BehaviourSpec TrialBehaviour(const scenario::Scenario& s, const TrialOptions& o,
                                       const std::string& name, const std::string& key);
inline scenario::BehaviourSpec TrialBehaviour(const scenario::Scenario& s, const TrialOptions& o) {
  return TrialBehaviour(s, o, s.behaviour, "behaviour");
}
// The robot's legs as the robot knows them, body frame: each link from its joint to the next
// (mount, joints, tip) at the encoders' angles q, for perception to leave out. The radius:
// the URDF's links (12 mm, the tip 15 mm) and 2 cm for the depth noise and the 1 cm voxels.
constexpr float kSelfRadiusM = 0.035f;
std::vector<perception::Capsule> RobotLegs(const kinematics::RobotKinematics& kin,
                                           const JointArray& q);
// the record's provenance: the build, the scenario (its text and as it ran), the model files
nlohmann::json Provenance(const scenario::Scenario& s, const TrialOptions& o);

}  // namespace legi::experiment::internal
