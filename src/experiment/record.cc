// The trial record as JSON (docs/records.md), and the pieces the trial fills in as it runs.
#include <cmath>
#include <cstdlib>

#include "legi/common/robot_layout.h"
#include "legi/experiment/trial.h"
#include "legi/experiment/record_fields.h"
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

namespace internal {
using nlohmann::json;

json Vec(const std::array<double, 3>& p) { return json::array({p[0], p[1], p[2]}); }

json NamedPoses(const std::vector<std::string>& names,
                const std::vector<std::array<double, 3>>& poses) {
  json a = json::array();
  for (size_t i = 0; i < poses.size(); ++i) {
    a.push_back({{"name", i < names.size() ? names[i] : ""},
                 {"x_m", poses[i][0]}, {"y_m", poses[i][1]}, {"yaw_rad", poses[i][2]}});
  }
  return a;
}

json WalkJson(const TrialRecord::Walk& w) {
  return {{"gait", w.gait},
          {"commanded_m", w.commanded_m},
          {"distance_m", w.distance_m},
          {"odometry_m", w.odometry_m},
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
          {"reached_goal", w.reached_goal},
          {"plan", w.plan},
          {"offset_m", w.offset_m}};
}

json ObstaclesJson(const std::vector<TrialRecord::Obstacle>& obstacles) {
  if (obstacles.empty()) return nullptr;
  json all = json::array();
  for (const auto& o : obstacles) {
    all.push_back({{"name", o.name},
                   {"met_at_m", o.met ? json(o.met_at_m) : json(nullptr)},
                   {"actions", o.actions},
                   {"first_attempt", o.manipulated() ? json{{"end", o.first_attempt},
                                                          {"in_corridor", o.first_attempt_in_corridor}}
                                                   : json(nullptr)},
                   {"final", o.final_result}});
  }
  return all;
}

json GuardJson(const std::vector<TrialRecord::GuardEvent>& events) {
  json guard = json::array();
  for (const auto& g : events) {
    guard.push_back({{"phase", g.phase}, {"time_s", g.time_s}, {"joint", g.joint},
                     {"effort", g.effort}});
  }
  return guard;
}

namespace {
// the declared fields as JSON, each present one with its value
class JsonFields : public RecordVisitor {
 public:
  json out = json::object();
  void Field(const RecordField& f, bool present, const json& value) override {
    if (present) out[f.key] = value;
  }
};
}  // namespace

json FaultsJson(const TrialRecord& r) {
  JsonFields j;
  VisitRecordFaults(r, j);
  return j.out;
}

}  // namespace internal

nlohmann::json TrialRecord::ToJson() const {
  internal::JsonFields j;
  VisitRecord(*this, j);
  return j.out;
}

}  // namespace legi::experiment
