// One trial of a scenario: build the world, settle, (perceive, act,) score, record.
#pragma once

#include <nlohmann/json.hpp>
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "legi/scenario/corridor.h"
#include "legi/scenario/scenario.h"
#include "legi/sim/world.h"

namespace legi::experiment {

struct TrialOptions {
  int trial = 0;
  bool seed_given = false;
  uint64_t seed = 0;          // used when seed_given; else scenario seed + trial
  double settle_s = 1.0;      // second: standing still, the camera off, before anything else
  double perceive_s = 0.5;    // second: a look, the camera on; its last frame is acted on
  double observe_s = 1.0;     // second: standing after the manipulation, before scoring
  double max_motion_s = 40;   // second: a manipulation still running then is an error
  double walk_settle_s = 0.5; // second: standing after a walk, before it is measured
  sim::ModelFiles files = sim::ModelFiles::Default();
  std::string behaviours = "";  // models/behaviours.yaml unless set
  std::string log_dir;          // when set: DIR/timeseries.csv, one row per control cycle
  std::string video;            // when set: an H.264 MP4 of the trial (third-person view)
  std::string bag;              // when set: a ROS 1 bag of the trial, written as it runs
};

// The path corridor the obstacle must leave (docs/outcomes.md).
using scenario::Corridor;
using scenario::InCorridor;

// A trial record (docs/records.md); fields that later stages fill stay null until then.
struct TrialRecord {
  std::string scenario;
  std::string file;
  int trial = 0;
  uint64_t seed = 0;
  scenario::Outcome expected_outcome = scenario::Outcome::kCleared;
  scenario::Outcome outcome = scenario::Outcome::kError;
  bool success = false;
  std::string leg;  // manipulating leg ("AL", "AR", "both"), "" when none
  bool detected = false;
  bool has_key_point = false;
  std::array<double, 3> key_point_m{}, key_point_truth_m{};  // body frame at start
  double key_point_error_m = 0;
  bool has_tip_error = false;
  double tip_rms_error_m = 0, tip_max_error_m = 0;  // desired minus actual tip, metre
  double ik_max_error_m = 0;  // worst IK miss (targets outside the workspace)
  double perception_hz = 0;   // identifications per second of wall time the pipeline sustains
  int perception_frames = 0;  // frames identified: the last of each look
  int camera_frames = 0;      // frames the camera delivered while the robot looked
  std::string perception_failure;  // why the last frame found nothing, when it did not
  double overload_time_s = 0;
  std::string overload_joint;
  double overload_effort = 0;
  bool leg_at_stance = true;  // the manipulating legs ended at their stance tips
  int attempts = 0;           // manipulations run (a retry follows when the obstacle stays)
  std::optional<scenario::Outcome> first_attempt_outcome;  // scored right after it
  bool first_attempt_success = false;
  std::string gl_renderer;
  std::string note; // why the outcome is what it is, for a human
  Corridor corridor;
  std::vector<std::string> object_names;                             // scenario order
  std::vector<std::array<double, 3>> object_start_m, object_final_m;  // body frame at start
  std::map<std::string, double> peak_abs_effort;   // joint -> largest true |effort|, every step
  std::map<std::string, double> peak_abs_reading;  // joint -> largest |reading| the bus delivered
  bool overload_triggered = false;
  bool shutdown = false;
  std::vector<std::string> shutdown_joints;
  bool robot_fell = false;
  double max_tilt_deg = 0;
  double torso_drift_m = 0;   // horizontal torso displacement from its settled position
  double sim_time_s = 0;
  int64_t bus_cycles = 0;     // the servos' bus cycles run (every phase)
  double wall_time_s = 0;
  // CPU time by stage, millisecond: setup, physics, control, camera, perception, recording,
  // other, total (varies from run to run, as wall_time_s does)
  std::map<std::string, double> cpu_ms;
  nlohmann::json video;  // what the video cost, when one was made (null otherwise)
  // the walk at the end (`walk:` in the scenario); walked false when there was none
  struct Walk {
    bool walked = false;
    std::string gait;
    double commanded_m = 0;       // metre: the scenario's distance
    double distance_m = 0;        // metre: torso displacement along its heading at the start
    double odometry_m = 0;        // metre: the same as the robot's own leg odometry has it
    double lateral_drift_m = 0;   // metre: the displacement across it (left positive)
    double heading_drift_deg = 0; // degree: the heading's change (left positive)
    double max_tilt_deg = 0;      // degree: the torso's largest tilt while walking
    bool obstacle_contact = false;  // any contact between the robot and an object while walking
    std::string contact_object;     // the first object touched, "" when none
    std::string contact_robot_body; // the robot's body that touched it (e.g. BR_tarsus)
    double contact_time_s = 0;      // second, simulation time of that contact
    double peak_abs_effort_max = 0; // the largest true |effort| of any servo while walking
    std::string stopped_reason;     // "completed" or why the walk stopped
    double duration_s = 0;          // second, from the first step to the end of the walk
    double positive_work_j = 0;     // joule: the servos' positive mechanical work while walking
    double cost_of_transport = 0;   // positive work / (robot weight x distance)
    // the feet's path (docs/outcomes.md): the goal is walk.distance_m ahead of the torso at the
    // trial's start, along its heading then; the lane is the line there, +- lane_m
    double lane_m = 0;              // metre, the scenario's
    double max_lane_offset_m = 0;   // metre: the torso centre's largest |offset| while walking
    double goal_error_m = 0;        // metre: the torso centre's distance from the goal at the end
    bool in_lane = false;           // max_lane_offset_m <= lane_m
    bool reached_goal = false;      // goal_error_m <= 0.05
    // the path planned from the look before the walk (mission/walk_path.h): what it did and why,
    // and its sideways step (metre, left positive; 0 for a straight walk)
    std::string plan;
    double offset_m = 0;
  } walk;
  // each object's own course, in the scenario's order, when the scenario walks (empty
  // otherwise; docs/records.md): where the robot met it, what it did about it, how the first
  // manipulation of it ended and where it is at the end. The scorer's: a look's box is matched
  // to the object whose true centre lies nearest it
  struct Obstacle {
    std::string name;
    bool met = false;      // a look found it in the way, or a manipulation was made on it
    double met_at_m = 0;   // metre: the torso's travel along the line then (truth)
    std::vector<std::string> actions;  // in order: the walk's plans about it, its manipulations
    std::string first_attempt;  // the first manipulation's end (completed, ...); "" when none
    bool first_attempt_in_corridor = false;  // right after it: in the paper's corridor
    bool manipulated() const { return !first_attempt.empty(); }
    std::string final_result;  // touched, blocked (the walk refused at it), passed, not_reached
  };
  std::vector<Obstacle> obstacles;
  // the paper's criterion alone: no obstacle in the path corridor at the end, whatever a walk did
  bool paper_path_clear = false;
  std::string warnings;       // MuJoCo warnings, empty when none
  // the robot as built in this trial (servo units, joint friction and damping, link masses,
  // and the spread they were drawn with), and the servo figures the controller works with
  nlohmann::json plant, controller_belief;
  // the scenario's `model:` block: {dotted key: value} set on the model's files (empty: none)
  nlohmann::json model;
  // where the record came from (docs/records.md#provenance): the build, the scenario's text
  // and the SHA-256 of every model file the trial read
  nlohmann::json provenance;

  // faults: what the scenario injected and what the controller saw of them
  bool faults_injected = false;
  int64_t frames_dropped = 0;          // due camera frames that never arrived
  int64_t frames_stale = 0;            // frames that arrived again, ignored by their stamp
  int64_t status_dropouts = 0;         // servo status packets lost
  std::string injected_shutdown_joint; // the servo the scenario shut down, "" if none
  double injected_shutdown_time_s = 0;
  struct FaultAbort {
    int attempt = 1;  // the manipulation, from 1
    double time_s = 0;
    std::string joint, reason;
  };
  std::vector<FaultAbort> fault_aborts;  // motions abandoned for a servo fault
  // readings at or over their thresholds outside a motion (which such a reading abandons):
  // standing, the shift, the return and the unshift (each one's first); a walk stops on one
  // (walk.stopped_reason)
  struct GuardEvent {
    std::string phase;  // stand | shift | return | unshift
    double time_s = 0;  // simulation time
    std::string joint;
    double effort = 0;  // the reading
  };
  std::vector<GuardEvent> guard_events;
  double ground_tilt_deg = 0;  // the perceived ground plane's tilt from body z (camera pose check)

  nlohmann::json ToJson() const;
};

// The build a record came from: version, git commit (and whether the tree had changes),
// compiler, build type (docs/records.md#provenance).
nlohmann::json BuildProvenance();

// The model files a trial with these options reads, by their role: mjcf, urdf, servos,
// surfaces, behaviours.
std::map<std::string, std::string> TrialModelFiles(const TrialOptions& options);

// Runs one trial. Throws legi::InputError for a bad scenario, legi::RunError when the
// simulation fails.
TrialRecord RunTrial(const scenario::Scenario& s, const TrialOptions& options);

// Builds trial k's world and checks the placement without running it: bad input surfaces
// before a batch writes anything. Throws legi::InputError.
void ValidateTrial(const scenario::Scenario& s, const TrialOptions& options);

// Outcome of the physics at the end of a trial, before expectations (the scorer).
struct ScoreInput {
  bool any_shutdown = false;
  bool fell = false;
  bool overload_abort = false;  // overload triggered and the leg returned to stance
  bool fault_abort = false;     // the last motion was abandoned for a servo fault
  bool manipulated = false;     // a leg moved to manipulate
  bool obstacle_at_start = false;
  bool obstacle_at_end = false;
  bool detected = true;         // perception reported an obstacle
  // a scenario that walks: the walk must cover 95 % of its distance without touching an object
  bool walked = false;
  bool walk_contact = false;    // the robot touched an object while walking
  bool walk_complete = false;   // it covered at least 95 % of the distance
};
scenario::Outcome Score(const ScoreInput& in);

}  // namespace legi::experiment
