// A trial's set-up: its seeds, its world, its behaviour and walk checked, and where it came from
// (the record's provenance).
#include "trial_setup.h"

#include <filesystem>
#include <stdexcept>

#include "legi/common/did_you_mean.h"
#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/common/provenance.h"
#include "legi/control/walk.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/scenario/fields.h"

namespace legi::experiment {
namespace internal {

TrialSeeds SeedsOf(const scenario::Scenario& s, const TrialOptions& o) {
  return {o.seed_given ? o.seed : s.seed + static_cast<uint64_t>(o.trial)};
}

sim::WorldSpec TrialWorld(const scenario::Scenario& s, const TrialSeeds& seeds,
                          const sim::ModelFiles& f) {
  Rng rng(seeds.world());
  return sim::BuildWorld(s, f, rng);
}

// the robot's URDF, beside its MJCF
std::string UrdfOf(const sim::ModelFiles& f) {
  return (std::filesystem::path(f.mjcf).parent_path() / "weaver.urdf").string();
}

control::WalkParams WalkParamsOf(const scenario::Scenario& s,
                                 const scenario::ControllerConfig& controller) {
  control::WalkParams p;
  static_cast<scenario::WalkSpec&>(p) = s.walk;
  p.odometry_scale = controller.odometry_scale;
  // the walking legs are watched as the supporting legs of a manipulation are
  return p;
}

std::optional<scenario::PerceptionParams> WalkLookParams(const scenario::Scenario& s) {
  if (!s.walk.enabled || !s.walk.around) return std::nullopt;
  scenario::PerceptionParams p = s.perception;
  p.workspace.y_min_m = s.walk.look_y_min_m;
  p.workspace.y_max_m = s.walk.look_y_max_m;
  return p;
}

// a stride or a step the legs cannot make is bad input, found before the trial runs
void CheckWalk(const scenario::Scenario& s, const control::StanceController& stance) {
  try {
    control::WalkController check(stance, WalkParamsOf(s, scenario::ControllerConfig()));
  } catch (const std::invalid_argument& e) {
    throw InputError(s.file, "walk", e.what());
  }
}

// checks the objects' placement, resets the simulation to its stance keyframe and returns the
// stance joint angles
JointArray AtStance(const scenario::Scenario& s, const TrialSeeds& seeds, sim::Simulation& sim) {
  sim::CheckPlacement(s, sim);
  sim.BuildPlant(s.randomize.plant, seeds.plant());
  sim.Reset(seeds.servos());
  JointArray q;
  for (int k = 0; k < kJoints; ++k) q[k] = sim.stance()[k];
  return q;
}

std::vector<perception::Capsule> RobotLegs(const kinematics::RobotKinematics& kin,
                                           const JointArray& q) {
  std::vector<perception::Capsule> links;
  for (int leg = 0; leg < kLegs; ++leg) {
    const auto points = kin.leg(leg).LinkPoints(kinematics::LegSlice(q, leg));
    for (size_t i = 0; i + 1 < points.size(); ++i) {
      links.push_back({points[i].cast<float>(), points[i + 1].cast<float>(), kSelfRadiusM});
    }
  }
  return links;
}

}  // namespace internal

using namespace internal;

nlohmann::json BuildProvenance() {
  return {{"version", Version()},
          {"git_commit", GitCommit()},
          {"git_dirty", GitDirty()},
          {"compiler", Compiler()},
          {"build_type", BuildType()}};
}

namespace {
// the behaviours file a trial with these options reads
std::string BehavioursFile(const TrialOptions& o) {
  return o.behaviours.empty() ? ProjectPath("models/behaviours.yaml") : o.behaviours;
}
}  // namespace

std::map<std::string, std::string> TrialModelFiles(const TrialOptions& o) {
  return {{"mjcf", o.files.mjcf},
          {"urdf", UrdfOf(o.files)},
          {"servos", o.files.servos},
          {"surfaces", o.files.surfaces},
          {"controller", o.files.controller},
          {"behaviours", BehavioursFile(o)}};
}

namespace internal {

nlohmann::json Provenance(const scenario::Scenario& s, const TrialOptions& o) {
  nlohmann::json p = BuildProvenance();
  p["scenario_file"] = s.file;
  p["scenario_sha256"] = Sha256OfText(s.text);
  p["scenario_text"] = s.text;
  p["scenario"] = scenario::EffectiveScenario(s);  // as it ran, every default filled in
  nlohmann::json models = nlohmann::json::object();
  for (const auto& [role, path] : TrialModelFiles(o)) {
    models[role] = {{"file", path}, {"sha256", Sha256OfFile(path)}};
  }
  p["models"] = models;
  return p;
}

// The scenario's behaviour from the behaviours file. Throws legi::InputError naming the
// scenario's key, the known behaviours and the file it read (its full path, as every model
// file's error does: it tells which checkout's models/ were read).
scenario::BehaviourSpec TrialBehaviour(const scenario::Scenario& s, const TrialOptions& o,
                                       const std::string& name, const std::string& key) {
  const std::string behaviours_file = BehavioursFile(o);
  auto behaviours = scenario::LoadBehaviours(behaviours_file, s.model);
  auto bit = behaviours.find(name);
  if (bit == behaviours.end()) {
    std::string known;
    std::vector<std::string> names;
    for (const auto& kv : behaviours) {
      known += (known.empty() ? "" : ", ") + kv.first;
      names.push_back(kv.first);
    }
    const std::string nearest = NearestName(name, names);
    throw InputError(s.file, key,
                     "'" + name + "' is not in " + behaviours_file +
                         (nearest.empty() ? "" : " (did you mean " + nearest + "?)") +
                         " (known: " + known + ")");
  }
  return bit->second;
}

}  // namespace internal

void ValidateTrial(const scenario::Scenario& s, const TrialOptions& o) {
  TrialBehaviour(s, o);
  if (s.walk.enabled && s.walk.around) {
    TrialBehaviour(s, o, s.walk.at_feet_behaviour, "walk.at_feet_behaviour");
  }
  scenario::LoadControllerConfig(o.files.controller, s.model);
  sim::WorldSpec world = TrialWorld(s, SeedsOf(s, o), o.files);
  sim::Simulation sim(world, scenario::LoadServoConfig(o.files.servos, s.model));
  sim::CheckPlacement(s, sim);
  if (s.walk.enabled) {
    const auto kin = kinematics::RobotKinematics::FromUrdf(UrdfOf(o.files));
    JointArray q;
    for (int k = 0; k < kJoints; ++k) q[k] = sim.stance()[k];
    CheckWalk(s, control::StanceController(kin, q));
  }
}

}  // namespace legi::experiment
