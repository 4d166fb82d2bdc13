// The trial record's fields, declared once (record_fields.h): result.json, trials.csv and
// docs/records.md are written from these.
#include "legi/experiment/record_fields.h"

#include <algorithm>
#include <sstream>

#include "record_json.h"

namespace legi::experiment {
namespace {
using nlohmann::json;
using internal::FaultsJson;
using internal::GuardJson;
using internal::NamedPoses;
using internal::ObstaclesJson;
using internal::Vec;
using internal::WalkJson;
}  // namespace

namespace {

// the trial, its outcome and the leg that acted
void VisitOutcome(const TrialRecord& r, RecordVisitor& v) {
  v.Field({"scenario", "string",
           "the scenario's `name`", 1},
          r.scenario);
  v.Field({"file", "string",
           "the scenario file, as given"},
          r.file);
  v.Field({"trial", "integer",
           "the trial index k", 2},
          r.trial);
  v.Field({"seed", "integer",
           "the trial's seed: scenario `seed + k`, or `run --seed`", 3},
          r.seed);
  v.Field({"expected_outcome", "string",
           "the scenario's `expect.outcome`", 4},
          scenario::OutcomeName(r.expected_outcome));
  v.Field({"outcome", "string",
           "see [outcomes.md](outcomes.md)", 5},
          scenario::OutcomeName(r.outcome));
  v.Field({"success", "boolean",
           "`outcome == expected_outcome`, or the scenario's `expect.also` when it has one", 6},
          r.success);
  v.Field({"note", "string",
           "why the outcome is what it is, for a person; `\"\"` when there is nothing to add. "
           "For example `perception: <stage>: <why>`, `overload, but the leg did not get back to "
           "stance`, `motion abandoned (<joint>: <reason>); the leg did not get back to stance`, "
           "`no leg left to manipulate with (a servo shut down)`"},
          r.note);
  v.Field({"detected", "boolean",
           "the last frame of the first look reported an obstacle"},
          r.detected);
  v.Field({"leg", "string or null",
           "the manipulating leg of the first attempt: `AL`, `AR`, `both`; null when none moved", 7},
          r.leg.empty() ? json(nullptr) : json(r.leg));
  v.Field({"key_point_m", "[x, y, z] m or null",
           "the key point the first attempt's plan started from (the behaviour's key point of "
           "the perceived box, mirrored for a right leg), in the body frame of the perceived "
           "frame with the torso unshifted (the body frame at start, give or take the robot's "
           "creep while it looks); null when nothing was manipulated"},
          r.has_key_point ? Vec(r.key_point_m) : json(nullptr));
  v.Field({"key_point_truth_m", "[x, y, z] m or null",
           "the same key point of the nearest true obstacle (its true pose at start, as a "
           "perfect perception's box would give it), body frame at start; `[0, 0, 0]` when the "
           "scorer found no obstacle at start"},
          r.has_key_point ? Vec(r.key_point_truth_m) : json(nullptr));
  v.Field({"key_point_error_m", "metre or null",
           "distance between the two", 8},
          r.has_key_point ? json(r.key_point_error_m) : json(nullptr));
}

// where the objects were and went, and how the tip followed its plan
void VisitObjects(const TrialRecord& r, RecordVisitor& v) {
  v.Field({"objects_start", "list of {`name`, `x_m` m, `y_m` m, `yaw_rad` rad}",
           "every object's true pose after the settle, in scenario order, in the body frame at "
           "start (below)"},
          NamedPoses(r.object_names, r.object_start_m));
  v.Field({"objects_final", "the same",
           "the same after the last second of standing, still in the body frame at start"},
          NamedPoses(r.object_names, r.object_final_m));
  v.Field({"corridor", "{`x_min_m`, `x_max_m`, `half_width_m`} metre",
           "the path corridor of [outcomes.md](outcomes.md#the-path-corridor) (0.19, 0.79, 0.14 "
           "for this robot)"},
          {{"x_min_m", r.corridor.x_min_m}, {"x_max_m", r.corridor.x_max_m}, {"half_width_m", r.corridor.half_width_m}});
  v.Field({"paper_path_clear", "boolean",
           "the paper's criterion alone: no obstacle in that corridor at the end. A walking "
           "scenario's `cleared` needs the walk as well, so the two can differ (an obstacle "
           "pushed out of the corridor and onto a foot's line)"},
          r.paper_path_clear);
  v.Field({"tip_rms_error_m", "metre or null",
           "RMS of \\|desired - actual tip\\| over every 100 Hz cycle of every manipulation that "
           "had a desired tip (motion and return phases), every manipulating leg; actual is the "
           "simulation's tip site in the current torso frame, desired the controller's target in "
           "the body frame at the shifted torso; null when nothing was manipulated", 9},
          r.has_tip_error ? json(r.tip_rms_error_m) : json(nullptr));
  v.Field({"tip_max_error_m", "metre or null",
           "the largest of those", 10},
          r.has_tip_error ? json(r.tip_max_error_m) : json(nullptr));
  v.Field({"ik_max_error_m", "metre",
           "the worst position error any leg's IK left in any cycle (a target outside the "
           "workspace)"},
          r.ik_max_error_m);
}

// the servos, the robot as built and where the record came from
void VisitRobot(const TrialRecord& r, RecordVisitor& v) {
  v.Field({"peak_abs_effort", "{joint name: effort}",
           "largest \\|effort\\| of each of the 30 servos since the start of the trial, noise "
           "free, sampled at every 1 ms physics step (the settle included): the true current the "
           "servo saw, what its protective shutdown judges; not a register value"},
          r.peak_abs_effort);
  v.Field({"peak_abs_reading", "{joint name: effort}",
           "largest \\|reading\\| of each servo's status packets since the start: what the "
           "controller's overload monitor saw, in whole register counts (4.5 mA), with the "
           "reading's noise, a cycle late and only at bus cycles, so it may be below or (with "
           "noise) above `peak_abs_effort`; the time series' efforts are these readings"},
          r.peak_abs_reading);
  v.Field({"plant", "object",
           "the robot as built in this trial (docs/robot.md, \"The plant the controller does not "
           "know\"): `servos` {joint name: {`stall_torque_nm`, `torque_constant_nm_per_a`, "
           "`no_load_speed_rad_s`, `kp_nm_per_rad` (the P gain the unit realises), "
           "`joint_friction_nm`, `joint_damping_nm_s_per_rad`}}, `link_mass_kg` {body: kg}, "
           "`robot_mass_kg`, and `spread` (the scenario's `randomize.plant`)"},
          r.plant);
  v.Field({"model", "{dotted key: value}",
           "the scenario's `model:` figures ([scenario.md](scenario.md#model)), flat; `{}` when "
           "it sets none"},
          r.model.is_null() ? json::object() : r.model);
  v.Field({"provenance", "object",
           "where the record came from (below)"},
          r.provenance);
  v.Field({"controller_belief", "{joint of a leg: {`model`, `stall_torque_nm`, `torque_constant_nm_per_a`, "
           "`no_load_speed_rad_s`, `kp_nm_per_rad`}}",
           "the servo figures the controller works with: the configuration's (datasheet and "
           "gains), whatever the draw"},
          r.controller_belief);
  v.Field({"guard_events", "list of {`phase`, `time_s` s, `joint`, `effort`}",
           "readings at or over their threshold outside a motion (a motion's abandons it: "
           "`overload`): the first of each standing period (`stand`) and of each `shift`, "
           "`return` and `unshift`, in time order; the guard slows those phases near a "
           "threshold, and the robot neither acts nor walks on a servo that reads over it. A "
           "walk stops on one (`walk.stopped_reason`)"},
          GuardJson(r.guard_events));
}

// the overload, the attempts and the robot's own safety
void VisitSafety(const TrialRecord& r, RecordVisitor& v) {
  v.Field({"overload_triggered", "boolean",
           "the overload monitor fired in some manipulation", 11},
          r.overload_triggered);
  v.Field({"overload", "{`time_s` s, `joint`, `effort`}",
           "only when it fired: the simulation time, the joint and the (signed) reading that "
           "crossed"},
          r.overload_triggered, {{"time_s", r.overload_time_s}, {"joint", r.overload_joint}, {"effort", r.overload_effort}});
  v.Field({"leg_at_stance", "boolean",
           "after the last manipulation every manipulating tip was within 0.02 m of its stance "
           "tip (true when nothing was manipulated)"},
          r.leg_at_stance);
  v.Field({"attempts", "integer",
           "manipulations run", 17},
          r.attempts);
  v.Field({"first_attempt_outcome", "string",
           "the outcome scored right after the first manipulation "
           "([outcomes.md](outcomes.md#the-first-attempt))", 18},
          scenario::OutcomeName(r.first_attempt_outcome.value_or(r.outcome)));
  v.Field({"first_attempt_success", "boolean",
           "it equals `expected_outcome`"},
          r.first_attempt_success);
  v.Field({"shutdown", "boolean",
           "a servo went into its protective shutdown (an injected one is not counted)", 12},
          r.shutdown);
  v.Field({"shutdown_joints", "list of joint names",
           "the servos that did"},
          r.shutdown_joints);
  v.Field({"robot_fell", "boolean",
           "the fall rule of [outcomes.md](outcomes.md) held", 13},
          r.robot_fell);
  v.Field({"max_tilt_deg", "degree",
           "the torso's largest tilt from vertical over the trial"},
          r.max_tilt_deg);
  v.Field({"torso_drift_m", "metre",
           "horizontal distance the torso moved from its settled position to the end of the "
           "manipulations and the second of standing (before any walk)"},
          r.torso_drift_m);
}

// perception, the clock and what the trial cost
void VisitSensing(const TrialRecord& r, RecordVisitor& v) {
  v.Field({"perception_hz", "hertz, wall time",
           "frame-to-identification rate the camera and pipeline sustain: 1 / (wall time per "
           "delivered frame, render and noise, + wall time per identification)", 14},
          r.perception_hz);
  v.Field({"perception_frames", "integer",
           "frames the pipeline identified: the last frame of each look, the one acted on"},
          r.perception_frames);
  v.Field({"camera_frames", "integer",
           "frames the camera rendered and delivered while the robot looked (stale and dropped "
           "ones not counted). The camera is off while the robot settles, manipulates and walks; "
           "a frame of a look that a later frame surely replaces is not rendered (without "
           "dropped or repeated frames, only a look's last frame is)"},
          r.camera_frames);
  v.Field({"perception_failure", "string",
           "only when the first look's last frame found nothing: `<stage>: <why>`"},
          !r.perception_failure.empty(), r.perception_failure);
  v.Field({"gl_renderer", "string",
           "the OpenGL renderer that drew the depth frames (`llvmpipe ...`)"},
          r.gl_renderer);
  v.Field({"sim_time_s", "second",
           "simulation time at the end of the trial", 15},
          r.sim_time_s);
  v.Field({"bus_cycles", "integer",
           "the servos' bus cycles the trial ran (standing, manipulating and walking): the "
           "controller's readings, one `/joint_states` message each in a bag (`run --bag`)"},
          r.bus_cycles);
  v.Field({"wall_time_s", "second",
           "wall time the trial took", 16},
          r.wall_time_s);
  v.Field({"cpu_ms", "{stage: ms}",
           "CPU time of the trial's thread by stage: `setup` (reading the files, building and "
           "compiling the world, the GL context), `physics` (MuJoCo's steps with the servos' "
           "torques, and the bus cycles), `control` (the controller's ticks, its IK included), "
           "`camera_render` (the depth render and its read back), `camera_noise` (the D435 noise "
           "model and a fault's extra noise), `camera_other` (the rest of a capture: the frame "
           "faults' draws, copies), `perception` (the pipeline on each frame), `recording` (the "
           "time series and the video's rendering; ffmpeg's encoding runs in a process of its "
           "own and is not counted), `bag` (`run --bag`'s messages, clouds and writes; 0 "
           "without one), `other` (the rest: the loop, scoring), `total`; like "
           "`wall_time_s` it varies from run to run"},
          r.cpu_ms);
  v.Field({"video", "object",
           "only with `run --video`: `frames` in the file, `renders` (a frame rendered once for "
           "several due ones counts once), `render_wall_ms` and `render_cpu_ms` (scene update, "
           "GL render, read back; the CPU of llvmpipe's threads included), "
           "`waiting_for_encoder_ms` (wall time blocked writing frames to ffmpeg: the encoder "
           "lagging), `encoder_cpu_s` (ffmpeg's own CPU)"},
          !r.video.is_null(), r.video);
}

// the walk, warnings and faults
void VisitAfter(const TrialRecord& r, RecordVisitor& v) {
  v.Field({"walk", "object or null",
           "the walk at the end (`walk:` in the scenario; null without one): `gait`, "
           "`commanded_m` (the scenario's distance), `distance_m` (the torso's displacement "
           "along the heading it started the walk with, metre), `odometry_m` (the robot's own "
           "leg odometry along the line it planned on, with the controller's calibrated scale: "
           "what the robot believes it walked, metre), `lateral_drift_m` (across it, "
           "left positive), `heading_drift_deg` (left positive), `max_tilt_deg` (while walking), "
           "`obstacle_contact` (any contact between the robot and an object while walking) and "
           "`contact_object` (the first one, `\"\"` when none), `contact_robot_body` (the "
           "robot's body that touched it, `\"\"` when none), `contact_time_s` (the simulation "
           "time of that first contact, second; 0 when none), `peak_abs_effort_max` (the largest "
           "true current of any servo while walking, mA), `stopped_reason` (`completed`, or "
           "`overload <joint> (<reading>)`), `duration_s` (simulated, the last step included), "
           "`positive_work_j` (the servos' positive mechanical work, the sum over joints and 1 "
           "ms steps of max(0, torque x joint speed) x dt), `cost_of_transport` (that work / "
           "(the robot's weight x `distance_m`)), and the feet's path "
           "([outcomes.md](outcomes.md#the-walk-and-the-feets-path)): `lane_m` (the scenario's), "
           "`max_lane_offset_m` (the torso centre's largest distance from the line ahead of it "
           "at the trial's start, while walking), `goal_error_m` (the torso centre's distance at "
           "the end from the goal, `walk.distance_m` along that line), `in_lane` "
           "(`max_lane_offset_m <= lane_m`) and `reached_goal` (`goal_error_m <= 0.05`); and "
           "its path (with `walk.around`, planned from a look before the walk, "
           "[outcomes.md](outcomes.md#the-walk-and-the-feets-path)): `plan` (what it did and "
           "why: straight, or aside, ahead and back to the line; `\"\"` without `walk.around`) "
           "and `offset_m` (its sideways step, metre, left positive; 0 when straight). When the "
           "plan finds no way past within the lane the robot does not walk: the block then "
           "holds `plan` and zeros"},
          r.walk.walked || !r.walk.plan.empty() ? WalkJson(r.walk) : json(nullptr));
  v.Field({"obstacles", "array or null",
           "each object's own course when the scenario walks (null when it does not, or has no "
           "objects), in the "
           "scenario's order: `name`; `met_at_m` (the torso's travel along the line, metre, when "
           "a look first found it in the way or a manipulation was first made on it; null when "
           "never); `actions` (what the robot did about it, in order: each manipulation as "
           "`<behaviour> (<leg>): <end>` with end `completed`, `overload_abort` or "
           "`fault_abort`, and each walk plan about it as `stepped past, <m> m <side>` or `no "
           "way past: at the front feet` / `not within the lane`); `first_attempt` (null when "
           "never manipulated, else its first manipulation's `end` and `in_corridor`, whether "
           "it was in the paper's corridor right after it); `final`: `touched` (the robot "
           "touched it while walking), `blocked` (the walk refused at it), `passed` (the torso "
           "ended beyond its centre along the line) or `not_reached`. The scorer's: a look's box "
           "stands for the object whose true centre lies nearest the box's centre, within 0.2 m"},
          ObstaclesJson(r.obstacles));
  v.Field({"warnings", "string",
           "MuJoCo warnings, `\"\"` when none (a warning while stepping ends the trial as a run "
           "error)"},
          r.warnings);
  v.Field({"faults", "object",
           "below"},
          FaultsJson(r));
}

}  // namespace

void VisitRecord(const TrialRecord& r, RecordVisitor& v) {
  VisitOutcome(r, v);
  VisitObjects(r, v);
  VisitRobot(r, v);
  VisitSafety(r, v);
  VisitSensing(r, v);
  VisitAfter(r, v);
}

void VisitRecordFaults(const TrialRecord& r, RecordVisitor& v) {
  json aborts = json::array();
  for (const auto& a : r.fault_aborts) {
    aborts.push_back({{"attempt", a.attempt}, {"time_s", a.time_s}, {"joint", a.joint},
                      {"reason", a.reason}});
  }
  const bool shut = !r.injected_shutdown_joint.empty();
  v.Field({"injected", "boolean",
           "the scenario injects any fault"},
          r.faults_injected);
  v.Field({"frames_dropped", "integer",
           "due camera frames that never arrived"},
          r.frames_dropped);
  v.Field({"frames_stale", "integer",
           "frames that arrived again (the previous frame and its stamp)"},
          r.frames_stale);
  v.Field({"status_dropouts", "integer",
           "servo status packets lost, all servos"},
          r.status_dropouts);
  v.Field({"injected_shutdown_joint", "joint name or null",
           "the servo the scenario shut down"},
          shut ? json(r.injected_shutdown_joint) : json(nullptr));
  v.Field({"injected_shutdown_time_s", "second or null",
           "the simulation time it did"},
          shut ? json(r.injected_shutdown_time_s) : json(nullptr));
  v.Field({"aborts", "list of {`attempt`, `time_s` s, `joint`, `reason`}",
           "motions abandoned for a servo fault: the attempt (from 1, as `attempts` counts), the "
           "simulation time, the joint, `hardware error (torque off)` or `no status packet for N "
           "bus cycles`"},
          aborts);
  v.Field({"ground_tilt_deg", "degree",
           "the perceived ground plane's normal against body z at the first look (0 when no "
           "plane was found): what a camera pose error shows"},
          r.ground_tilt_deg);
}

namespace {

// a default record's visit, for what does not depend on the values
class Collect : public RecordVisitor {
 public:
  std::vector<RecordField> fields;
  void Field(const RecordField& f, bool, const json&) override { fields.push_back(f); }
};

std::string Table(void (*visit)(const TrialRecord&, RecordVisitor&)) {
  Collect c;
  visit(TrialRecord(), c);
  std::ostringstream t;
  t << "| field | type, unit | meaning |\n|---|---|---|\n";
  for (const RecordField& f : c.fields) {
    t << "| `" << f.key << "` | " << f.type << " | " << f.meaning << " |\n";
  }
  return t.str();
}

}  // namespace

std::vector<std::string> TrialsCsvColumns() {
  Collect c;
  VisitRecord(TrialRecord(), c);
  std::vector<RecordField> in;
  for (const RecordField& f : c.fields) {
    if (f.csv_column > 0) in.push_back(f);
  }
  std::sort(in.begin(), in.end(),
            [](const RecordField& a, const RecordField& b) { return a.csv_column < b.csv_column; });
  std::vector<std::string> columns;
  for (const RecordField& f : in) columns.push_back(f.key);
  return columns;
}

std::vector<std::pair<std::string, std::string>> DocumentedRecordTables() {
  std::string header;
  for (const std::string& c : TrialsCsvColumns()) header += c + ",";
  header += "manipulating_leg_peak_effort";
  // the header as a code block, wrapped at 100 columns after a comma
  std::string block = "```\n", line;
  std::istringstream cells(header);
  for (std::string cell; std::getline(cells, cell, ',');) {
    const std::string piece = line.empty() ? cell : "," + cell;
    if (line.size() + piece.size() + 1 > 100) {
      block += line + ",\n";
      line = cell;
    } else {
      line += piece;
    }
  }
  block += line + "\n```\n";
  return {{"result.json", Table(VisitRecord)},
          {"faults", Table(VisitRecordFaults)},
          {"trials.csv", block}};
}

}  // namespace legi::experiment
