// The trial record as JSON (docs/records.md), and the pieces the trial fills in as it runs.
#include <cmath>
#include <cstdlib>

#include "legi/common/robot_layout.h"
#include "legi/experiment/trial.h"
#include "record_json.h"

namespace legi::experiment {
namespace internal {

nlohmann::json ScalarJson(const std::string& yaml_text) {
  std::string t = yaml_text;
  // a flow list of values (the scenario reader writes a model block's list so): each a value
  if (t.size() >= 2 && t.front() == '[' && t.back() == ']') {
    nlohmann::json list = nlohmann::json::array();
    for (size_t a = 1, b; a < t.size() - 1; a = b + 1) {
      b = t.find(',', a);
      if (b == std::string::npos || b > t.size() - 1) b = t.size() - 1;
      std::string item = t.substr(a, b - a);
      while (!item.empty() && item.front() == ' ') item.erase(item.begin());
      list.push_back(ScalarJson(item));
    }
    return list;
  }
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (!t.empty() && end == t.c_str() + t.size() && std::isfinite(v)) return v;
  if (t == "true" || t == "false") return t == "true";
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'')) return t.substr(1, t.size() - 2);
  return t;
}

nlohmann::json PlantSpreadJson(const scenario::PlantSpread& p) {
  return {{"stall_torque_frac", p.stall_torque_frac},
          {"torque_constant_frac", p.torque_constant_frac},
          {"kp_frac", p.kp_frac},
          {"no_load_speed_frac", p.no_load_speed_frac},
          {"joint_friction_frac", p.joint_friction_frac},
          {"joint_damping_frac", p.joint_damping_frac},
          {"link_mass_frac", p.link_mass_frac},
          {"scale", p.scale}};
}

nlohmann::json BeliefJson(const scenario::ServoConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  for (int t = 0; t < kJointsPerLeg; ++t) {
    const scenario::ServoConfig f = c.ForJoint(t);
    j[kJointTypeNames[t]] = {{"model", f.model},
                             {"stall_torque_nm", f.stall_torque_nm},
                             {"torque_constant_nm_per_a", f.torque_constant_nm_per_a},
                             {"no_load_speed_rad_s", f.no_load_speed_rad_s},
                             {"kp_nm_per_rad", f.kp_nm_per_rad}};
  }
  return j;
}

}  // namespace internal

namespace {
using nlohmann::json;

// each object by name: x and y in metres, yaw in radians
json NamedPoses(const std::vector<std::string>& names,
                const std::vector<std::array<double, 3>>& poses) {
  json a = json::array();
  for (size_t i = 0; i < poses.size(); ++i) {
    a.push_back({{"name", i < names.size() ? names[i] : ""},
                 {"x_m", poses[i][0]},
                 {"y_m", poses[i][1]},
                 {"yaw_rad", poses[i][2]}});
  }
  return a;
}

json WalkJson(const TrialRecord::Walk& w) {
  return {{"gait", w.gait},
          {"commanded_m", w.commanded_m},
          {"distance_m", w.distance_m},
          {"lateral_drift_m", w.lateral_drift_m},
          {"heading_drift_deg", w.heading_drift_deg},
          {"max_tilt_deg", w.max_tilt_deg},
          {"obstacle_contact", w.obstacle_contact},
          {"contact_object", w.contact_object},
          {"contact_robot_body", w.contact_robot_body},
          {"contact_time_s", w.contact_time_s},
          {"peak_abs_effort_max", w.peak_abs_effort_max},
          {"stopped_reason", w.stopped_reason},
          {"duration_s", w.duration_s},
          {"positive_work_j", w.positive_work_j},
          {"cost_of_transport", w.cost_of_transport},
          {"lane_m", w.lane_m},
          {"max_lane_offset_m", w.max_lane_offset_m},
          {"goal_error_m", w.goal_error_m},
          {"in_lane", w.in_lane},
          {"reached_goal", w.reached_goal}};
}

json GuardJson(const std::vector<TrialRecord::GuardEvent>& events) {
  json guard = json::array();
  for (const auto& g : events) {
    guard.push_back(
        {{"phase", g.phase}, {"time_s", g.time_s}, {"joint", g.joint}, {"effort", g.effort}});
  }
  return guard;
}

json FaultsJson(const TrialRecord& r) {
  json aborts = json::array();
  for (const auto& a : r.fault_aborts) {
    aborts.push_back(
        {{"attempt", a.attempt}, {"time_s", a.time_s}, {"joint", a.joint}, {"reason", a.reason}});
  }
  const bool shut = !r.injected_shutdown_joint.empty();
  return {{"injected", r.faults_injected},
          {"frames_dropped", r.frames_dropped},
          {"frames_stale", r.frames_stale},
          {"status_dropouts", r.status_dropouts},
          {"injected_shutdown_joint", shut ? json(r.injected_shutdown_joint) : json(nullptr)},
          {"injected_shutdown_time_s", shut ? json(r.injected_shutdown_time_s) : json(nullptr)},
          {"aborts", aborts},
          {"ground_tilt_deg", r.ground_tilt_deg}};
}

}  // namespace

nlohmann::json TrialRecord::ToJson() const {
  using nlohmann::json;
  auto vec = [](const std::array<double, 3>& p) { return json::array({p[0], p[1], p[2]}); };
  json j;
  j["scenario"] = scenario;
  j["file"] = file;
  j["trial"] = trial;
  j["seed"] = seed;
  j["expected_outcome"] = scenario::OutcomeName(expected_outcome);
  j["outcome"] = scenario::OutcomeName(outcome);
  j["success"] = success;
  j["note"] = note;
  j["detected"] = detected;
  j["leg"] = leg.empty() ? json(nullptr) : json(leg);
  j["key_point_m"] = has_key_point ? vec(key_point_m) : json(nullptr);
  j["key_point_truth_m"] = has_key_point ? vec(key_point_truth_m) : json(nullptr);
  j["key_point_error_m"] = has_key_point ? json(key_point_error_m) : json(nullptr);
  j["objects_start"] = NamedPoses(object_names, object_start_m);
  j["objects_final"] = NamedPoses(object_names, object_final_m);
  j["corridor"] = {{"x_min_m", corridor.x_min_m}, {"x_max_m", corridor.x_max_m},
                   {"half_width_m", corridor.half_width_m}};
  j["tip_rms_error_m"] = has_tip_error ? json(tip_rms_error_m) : json(nullptr);
  j["tip_max_error_m"] = has_tip_error ? json(tip_max_error_m) : json(nullptr);
  j["ik_max_error_m"] = ik_max_error_m;
  j["peak_abs_effort"] = peak_abs_effort;
  j["peak_abs_reading"] = peak_abs_reading;
  j["overload_triggered"] = overload_triggered;
  if (overload_triggered) {
    j["overload"] = {{"time_s", overload_time_s}, {"joint", overload_joint},
                     {"effort", overload_effort}};
  }
  j["leg_at_stance"] = leg_at_stance;
  j["attempts"] = attempts;
  j["first_attempt_outcome"] = scenario::OutcomeName(first_attempt_outcome.value_or(outcome));
  j["first_attempt_success"] = first_attempt_success;
  j["shutdown"] = shutdown;
  j["shutdown_joints"] = shutdown_joints;
  j["robot_fell"] = robot_fell;
  j["max_tilt_deg"] = max_tilt_deg;
  j["torso_drift_m"] = torso_drift_m;
  j["perception_hz"] = perception_hz;
  j["perception_frames"] = perception_frames;
  j["camera_frames"] = camera_frames;
  if (!perception_failure.empty()) j["perception_failure"] = perception_failure;
  j["gl_renderer"] = gl_renderer;
  j["sim_time_s"] = sim_time_s;
  j["wall_time_s"] = wall_time_s;
  j["cpu_ms"] = cpu_ms;
  if (!video.is_null()) j["video"] = video;
  j["walk"] = walk.walked ? WalkJson(walk) : json(nullptr);
  j["paper_path_clear"] = paper_path_clear;
  j["model"] = model.is_null() ? json::object() : model;
  j["provenance"] = provenance;
  j["plant"] = plant;
  j["controller_belief"] = controller_belief;
  j["warnings"] = warnings;
  j["guard_events"] = GuardJson(guard_events);
  j["faults"] = FaultsJson(*this);
  return j;
}

}  // namespace legi::experiment
