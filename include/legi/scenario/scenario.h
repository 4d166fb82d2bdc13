// The scenario spec: a YAML file (docs/scenario.md) to a validated plain struct.
//
// Parsing is strict: unknown keys, wrong types, missing required keys and impossible values
// throw legi::InputError naming the file and the key (for example "objects[0].mass_kg").
// Units inside are SI; the file's mm and deg are converted here, once.
#pragma once

#include "legi/scenario/model_overrides.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "legi/common/robot_layout.h"
#include "legi/scenario/camera_params.h"
#include "legi/scenario/fault_params.h"
#include "legi/scenario/perception_params.h"

namespace legi::scenario {

// the floor's half extent, metre: a 10 m square centred on the robot at start, which every
// object lies within
inline constexpr double kFloorHalfM = 5.0;

enum class Shape { kBox, kCylinder, kSphere };
const char* ShapeName(Shape shape);

struct Object {
  std::string name;
  Shape shape = Shape::kBox;
  // box: {length along the robot's y at yaw 0, width along x, height};
  // cylinder: {diameter, height}; sphere: {diameter}
  std::vector<double> size_m;
  double mass_kg = 0.0;
  double x_m = 0.0, y_m = 0.0;  // centre on the floor, robot body frame
  double yaw_rad = 0.0;
  bool lying = false;           // cylinder on its side (axis along y at yaw 0)
  bool fixed = false;           // welded to the floor: nothing moves it (mass_kg optional)

  // footprint half extents in the object's own frame (x, y), metre
  double HalfX() const;
  double HalfY() const;
  double Height() const;
};

// `randomize.plant`: how far the robot's units are from the figures its controller knows (the
// datasheet and the gains it set: models/weaver/servos.yaml and the MJCF's joint defaults and
// masses). Each trial draws every figure of every servo, joint and link uniformly within +- its
// fraction of the nominal, times `scale`. The defaults and their reasons are in docs/robot.md
// ("The plant the controller does not know"); every scenario gets them unless it sets its own.
struct PlantSpread {
  double stall_torque_frac = 0.10;     // per servo: supply 11.4-12.6 V, winding 25-65 C
  double torque_constant_frac = 0.05;  // per servo: magnet flux -0.1 %/K, unit to unit
  double kp_frac = 0.05;               // per servo: the P gain as the unit's driver realises it
  double no_load_speed_frac = 0.05;    // per servo: supply voltage and flux
  double joint_friction_frac = 0.30;   // per joint: gear train wear and lubrication
  double joint_damping_frac = 0.30;    // per joint: the same
  double link_mass_frac = 0.05;        // per link: cables, fasteners, what CAD leaves out
  double scale = 1.0;                  // every fraction times this (0: the nominal robot)
  // the fraction f times scale (clamped below 0.9: no figure is drawn at or below zero)
  double Of(double f) const { return std::min(0.9, f * scale); }
};

struct Randomize {
  double position_m = 0.0;     // uniform +- on x and y of every object
  double yaw_rad = 0.0;        // uniform +- on every object's yaw
  double friction_frac = 0.0;  // uniform +- fraction on the surface's object friction
  PlantSpread plant;           // the robot's units around their datasheet figures
};

// How a trial can end (docs/outcomes.md). Records and scenarios spell them as OutcomeName does.
enum class Outcome {
  kCleared,
  kOverloadAbort,
  kFaultAbort,
  kBlocked,
  kFell,
  kShutdown,
  kNotDetected,
  kNoObstacle,
  kError,
};
const char* OutcomeName(Outcome o);  // "cleared", "overload_abort", ...
// every outcome's name, in the order of the enum
const std::vector<std::string>& Outcomes();
// the outcome of a name; throws std::invalid_argument for another name
Outcome OutcomeFromName(const std::string& name);

// Which leg manipulates (the scenario's `leg`).
enum class LegChoice {
  kAuto,  // the front leg on the side the obstacle reaches least into
  kAL,
  kAR,
  kBoth,
};
const char* LegChoiceName(LegChoice c);  // "auto", "AL", "AR", "both"

struct Expect {
  Outcome outcome = Outcome::kCleared;
  double min_success_rate = 0.9;
  // a second outcome that also counts as a success (`expect.also`; a generated benchmark's
  // overload_abort: the leg gave up safely); none unless has_also
  bool has_also = false;
  Outcome also = Outcome::kOverloadAbort;
  // outcome is `outcome` or, with has_also, `also`
  bool Met(Outcome o) const { return o == outcome || (has_also && o == also); }
  // false for a sweep's variant (legipulate sweep without --expect): its outcomes are reported,
  // not judged against the base file's expectation; never read from a scenario file
  bool judged = true;
};

// `walk:`: after the last manipulation and the final look, the robot walks straight ahead
// (control/walk.h); the outcome then needs the walk (docs/outcomes.md)
struct WalkSpec {
  bool enabled = false;
  double distance_m = 1.0;      // metre, the body's commanded travel
  std::string gait = "tripod";  // tripod | wave
  double speed_m_s = 0.08;      // metre per second at cruise
  double stride_m = 0.08;       // metre: a stance tip's travel per step
  double step_height_m = 0.04;  // metre: the swing's apex
  double lane_m = 0.10;         // metre: the torso centre's largest offset from the line ahead
  bool around = false;          // plan the walk around what a look before it shows
  double look_every_m = 0.4;    // metre: with around, walked straight before the next look
  // metre, body y: with around, the walk looks' passthrough across (the camera's view bounds
  // it), wider than the manipulation's
  double look_y_min_m = -0.45, look_y_max_m = 0.45;
  // with around: the behaviour (models/behaviours.yaml) run on a box at the front feet, where
  // a step aside would take them along its face
  std::string at_feet_behaviour = "nudge_ahead";
  int pushes = 2;  // with around: manipulations the walk may make, beyond `attempts`
};

struct Scenario {
  std::string file;  // where it was read from
  std::string text;  // the YAML text it was parsed from (the record's provenance keeps it)
  std::string name;
  std::string description;
  uint64_t seed = 1;
  int trials = 20;
  std::string surface = "carpet";
  double robot_x_m = 0.0, robot_y_m = 0.0, robot_yaw_rad = 0.0;
  std::vector<Object> objects;
  Randomize randomize;
  std::string behaviour = "push_aside";  // a name in models/behaviours.yaml
  LegChoice leg = LegChoice::kAuto;
  // manipulations at most: after each, a fresh look; while the obstacle is still in the path
  // the behaviour runs again from the new key point (beyond the paper, which made one)
  int attempts = 2;
  // effort threshold of the overload monitor per joint of a leg (coxa, coxat, femur, tibia,
  // tarsus); the paper's 3200 unless the scenario says otherwise
  std::array<double, kJointsPerLeg> overload_threshold = kPaperLegThresholds;
  CameraParams camera;          // the simulated D435 (`camera:`)
  PerceptionParams perception;  // the pipeline's stages (`perception:`)
  FaultParams faults;           // injected faults (`faults:`), none by default
  WalkSpec walk;                // a walk straight ahead at the end (`walk:`), none by default
  ModelOverrides model;         // figures of the model's files for this scenario (`model:`)
  Expect expect;
};

// Reads and validates a scenario file. Throws legi::InputError.
Scenario LoadScenario(const std::string& path);

// The same from the file's text; `file` names it in errors and becomes Scenario::file.
Scenario ParseScenario(const std::string& yaml_text, const std::string& file);

// All *.yaml under a directory (sorted, recursive) or the file itself.
std::vector<std::string> ScenarioFiles(const std::string& file_or_dir);

// Friction of a floor surface (models/surfaces.yaml).
struct Surface {
  std::string name;
  double object_friction = 0.0;  // sliding friction of a cardboard or plastic object on it
  double tip_friction = 0.0;     // sliding friction of the robot's rubber feet on it
  // an object's resistance to rolling and to spinning on it: metre, the resisting torque per
  // newton of normal force (MuJoCo's condim 6 coefficients; docs/robot.md "Rolling")
  double object_rolling_m = 0.0;
  double object_spin_m = 0.0;
  // sliding friction of the robot's rubber feet on an object (the file's `contacts`, the same
  // for every surface)
  double tip_object_friction = 0.0;
  std::string source;            // where the figures come from
};

// Reads models/surfaces.yaml (or another file). Throws legi::InputError.
// With a scenario's `model:` entries (surfaces.*) applied when o has any.
std::map<std::string, Surface> LoadSurfaces(const std::string& path, const ModelOverrides& o = {});

}  // namespace legi::scenario
