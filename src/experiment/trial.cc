#include "legi/experiment/trial.h"

#include <chrono>
#include <cmath>

#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/control/stance.h"
#include "legi/kinematics/leg_chain.h"

namespace legi::experiment {
namespace {

constexpr double kTiltFellDeg = 30.0;     // degree (DESIGN.md)
constexpr double kCorridorAhead = 0.6;    // metre ahead of the torso front (DESIGN.md)
constexpr double kCorridorMargin = 0.02;  // metre beyond the torso half width (DESIGN.md)
constexpr double kStepOverHeight = 0.05;  // metre: lower obstacles are stepped over

struct TorsoPose {
  double x, y, z, yaw, tilt_deg;
};

TorsoPose Torso(const sim::Simulation& sim) {
  const mjData* d = sim.data();
  const mjtNum* p = d->qpos + sim.robot().root_qpos;
  const mjtNum* q = p + 3;
  TorsoPose t;
  t.x = p[0];
  t.y = p[1];
  t.z = p[2];
  t.yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
  // angle between the torso's z axis and the world's
  double zz = 1 - 2 * (q[1] * q[1] + q[2] * q[2]);
  t.tilt_deg = std::acos(std::clamp(zz, -1.0, 1.0)) * 180.0 / M_PI;
  return t;
}

// world pose -> body frame of a torso pose
std::array<double, 3> ToBody(const std::array<double, 3>& w, const TorsoPose& t) {
  double c = std::cos(t.yaw), s = std::sin(t.yaw);
  double dx = w[0] - t.x, dy = w[1] - t.y;
  double yaw = std::remainder(w[2] - t.yaw, 2 * M_PI);
  return {c * dx + s * dy, -s * dx + c * dy, yaw};
}

// the torso box's half extents from the model
std::array<double, 3> TorsoHalfSize(const mjModel* m) {
  int g = mj_name2id(m, mjOBJ_GEOM, "torso");
  if (g < 0) throw RunError("model has no geom 'torso'");
  return {m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]};
}

uint64_t TrialSeed(const scenario::Scenario& s, const TrialOptions& o) {
  return o.seed_given ? o.seed : s.seed + static_cast<uint64_t>(o.trial);
}

sim::WorldSpec TrialWorld(const scenario::Scenario& s, uint64_t seed, const sim::ModelFiles& f) {
  Rng rng(Rng::Mix(seed, 1));
  return sim::BuildWorld(s, f, rng);
}

}  // namespace

void ValidateTrial(const scenario::Scenario& s, const TrialOptions& o) {
  sim::WorldSpec world = TrialWorld(s, TrialSeed(s, o), o.files);
  sim::Simulation sim(world, scenario::LoadServoConfig(o.files.servos));
  sim::CheckPlacement(s, sim);
}

bool InCorridor(const scenario::Object& o, const std::array<double, 3>& pose, const Corridor& c) {
  // corridor as an axis-aligned box in the body frame
  const double cx = 0.5 * (c.x_min_m + c.x_max_m), cy = 0.0;
  const double hx = 0.5 * (c.x_max_m - c.x_min_m), hy = c.half_width_m;
  if (o.shape == scenario::Shape::kSphere ||
      (o.shape == scenario::Shape::kCylinder && !o.lying)) {
    // circle against the box: nearest point of the box to the centre
    double r = o.HalfX();
    double nx = std::clamp(pose[0], cx - hx, cx + hx);
    double ny = std::clamp(pose[1], cy - hy, cy + hy);
    return std::hypot(pose[0] - nx, pose[1] - ny) < r;
  }
  // oriented rectangle against the box: separating axis test
  const double ca = std::cos(pose[2]), sa = std::sin(pose[2]);
  const double ox = o.HalfX(), oy = o.HalfY();
  const double dx = pose[0] - cx, dy = pose[1] - cy;
  // axes of the corridor
  if (std::abs(dx) > hx + std::abs(ca) * ox + std::abs(sa) * oy) return false;
  if (std::abs(dy) > hy + std::abs(sa) * ox + std::abs(ca) * oy) return false;
  // axes of the object
  if (std::abs(ca * dx + sa * dy) > ox + std::abs(ca) * hx + std::abs(sa) * hy) return false;
  if (std::abs(-sa * dx + ca * dy) > oy + std::abs(sa) * hx + std::abs(ca) * hy) return false;
  return true;
}

std::string Score(const ScoreInput& in) {
  if (in.any_shutdown) return "shutdown";
  if (in.fell) return "fell";
  if (in.overload_abort) return "overload_abort";
  if (!in.obstacle_at_start) return "no_obstacle";
  if (in.obstacle_at_end) return in.detected ? "blocked" : "not_detected";
  return in.manipulated ? "cleared" : "blocked";
}

nlohmann::json TrialRecord::ToJson() const {
  using nlohmann::json;
  auto poses = [](const std::vector<std::array<double, 3>>& v) {
    json a = json::array();
    for (const auto& p : v) a.push_back({p[0], p[1], p[2]});
    return a;
  };
  json j;
  j["scenario"] = scenario;
  j["file"] = file;
  j["trial"] = trial;
  j["seed"] = seed;
  j["expected_outcome"] = expected_outcome;
  j["outcome"] = outcome;
  j["success"] = success;
  j["note"] = note;
  j["detected"] = nullptr;
  j["leg"] = leg.empty() ? json(nullptr) : json(leg);
  j["key_point_m"] = nullptr;
  j["key_point_truth_m"] = nullptr;
  j["key_point_error_m"] = nullptr;
  j["object_start_m"] = poses(object_start_m);
  j["object_final_m"] = poses(object_final_m);
  j["corridor"] = {{"x_min_m", corridor.x_min_m}, {"x_max_m", corridor.x_max_m},
                   {"half_width_m", corridor.half_width_m}};
  j["tip_rms_error_m"] = nullptr;
  j["tip_max_error_m"] = nullptr;
  j["peak_abs_effort"] = peak_abs_effort;
  j["overload_triggered"] = overload_triggered;
  j["shutdown"] = shutdown;
  j["shutdown_joints"] = shutdown_joints;
  j["robot_fell"] = robot_fell;
  j["max_tilt_deg"] = max_tilt_deg;
  j["torso_drift_m"] = torso_drift_m;
  j["perception_hz"] = nullptr;
  j["sim_time_s"] = sim_time_s;
  j["wall_time_s"] = wall_time_s;
  j["warnings"] = warnings;
  j["stages_missing"] = stages_missing;
  return j;
}

TrialRecord RunTrial(const scenario::Scenario& s, const TrialOptions& o) {
  auto wall0 = std::chrono::steady_clock::now();
  TrialRecord r;
  r.scenario = s.name;
  r.file = s.file;
  r.trial = o.trial;
  r.seed = TrialSeed(s, o);
  r.expected_outcome = s.expect.outcome;

  // world of this trial, seeded from (scenario seed, trial)
  scenario::ServoConfig servo = scenario::LoadServoConfig(o.files.servos);
  sim::WorldSpec world = TrialWorld(s, r.seed, o.files);
  sim::Simulation sim(world, servo);
  sim::CheckPlacement(s, sim);
  sim.Reset(r.seed);

  const int bus_steps = std::max(1, static_cast<int>(std::lround(servo.bus_period_s /
                                                                 sim.timestep())));
  double max_tilt = 0;
  auto run_for = [&](double seconds) {
    int steps = static_cast<int>(std::lround(seconds / sim.timestep()));
    for (int i = 0; i < steps; ++i) {
      if (i % bus_steps == 0) sim.servos().BusCycle();
      sim.Step();
      if (sim.Diverged()) throw RunError("simulation diverged at t=" + std::to_string(sim.time()));
      max_tilt = std::max(max_tilt, Torso(sim).tilt_deg);
    }
  };

  // settle from the stance keyframe; the body frame "at start" is the settled torso
  run_for(o.settle_s);
  TorsoPose start = Torso(sim);
  const auto half = TorsoHalfSize(sim.model());
  r.corridor = {half[0], half[0] + kCorridorAhead, half[1] + kCorridorMargin};
  bool obstacle_at_start = false;
  for (size_t i = 0; i < world.objects.size(); ++i) {
    r.object_start_m.push_back(ToBody(sim.ObjectPose(static_cast<int>(i)), start));
    const auto& spec = world.objects[i].spec;
    if (spec.Height() >= kStepOverHeight && InCorridor(spec, r.object_start_m.back(), r.corridor)) {
      obstacle_at_start = true;
    }
  }

  // perception and legipulation are not built yet: the robot keeps standing
  r.stages_missing = {"perception", "legipulation"};
  run_for(o.observe_s);

  // score from the physics
  TorsoPose end = Torso(sim);
  bool obstacle_at_end = false;
  for (size_t i = 0; i < world.objects.size(); ++i) {
    r.object_final_m.push_back(ToBody(sim.ObjectPose(static_cast<int>(i)), start));
    const auto& spec = world.objects[i].spec;
    if (spec.Height() >= kStepOverHeight && InCorridor(spec, r.object_final_m.back(), r.corridor)) {
      obstacle_at_end = true;
    }
  }
  r.max_tilt_deg = max_tilt;
  r.robot_fell = max_tilt > kTiltFellDeg || end.z < 0.5 * start.z;
  r.torso_drift_m = std::hypot(end.x - start.x, end.y - start.y);
  static const char* kLegs[6] = {"AR", "BR", "CR", "CL", "BL", "AL"};
  static const char* kJoints[5] = {"coxa", "coxat", "femur", "tibia", "tarsus"};
  for (int k = 0; k < 30; ++k) {
    std::string name = std::string(kLegs[k / 5]) + "_" + kJoints[k % 5] + "_joint";
    r.peak_abs_effort[name] = sim.servos().peak_abs_effort(k);
    if (sim.servos().shutdown(k)) r.shutdown_joints.push_back(name);
  }
  r.shutdown = sim.servos().any_shutdown();
  ScoreInput in;
  in.any_shutdown = r.shutdown;
  in.fell = r.robot_fell;
  in.obstacle_at_start = obstacle_at_start;
  in.obstacle_at_end = obstacle_at_end;
  in.manipulated = false;
  r.outcome = Score(in);
  r.success = r.outcome == r.expected_outcome;
  if (obstacle_at_end && !in.manipulated) {
    r.note = "stood still: perception and legipulation are not built yet";
  }
  r.warnings = sim.Warnings();
  r.sim_time_s = sim.time();
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace legi::experiment
