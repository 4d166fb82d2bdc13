#include "legi/experiment/trial.h"

#include <chrono>
#include <cmath>

#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/control/stance.h"
#include "legi/control/manipulation.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/media/trial_video.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/sensor/depth_camera.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>

namespace legi::experiment {
namespace {

constexpr double kTiltFellDeg = 30.0;     // degree (docs/outcomes.md)
constexpr double kCorridorAhead = 0.6;    // metre ahead of the torso front (docs/outcomes.md)
constexpr double kCorridorMargin = 0.02;  // metre beyond the torso half width (docs/outcomes.md)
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

// The scenario's behaviour from the behaviours file. Throws legi::InputError naming the
// scenario's key, the known behaviours and the file (by its place in the project).
scenario::BehaviourSpec TrialBehaviour(const scenario::Scenario& s, const TrialOptions& o) {
  const std::string behaviours_file =
      o.behaviours.empty() ? ProjectPath("models/behaviours.yaml") : o.behaviours;
  auto behaviours = scenario::LoadBehaviours(behaviours_file);
  auto bit = behaviours.find(s.behaviour);
  if (bit == behaviours.end()) {
    std::string known;
    for (const auto& kv : behaviours) known += (known.empty() ? "" : ", ") + kv.first;
    std::string shown = behaviours_file;
    const std::string root = ProjectRoot() + "/";
    if (shown.rfind(root, 0) == 0) shown = shown.substr(root.size());
    throw InputError(s.file, "behaviour",
                     "'" + s.behaviour + "' is not in " + shown + " (known: " + known + ")");
  }
  return bit->second;
}

}  // namespace

void ValidateTrial(const scenario::Scenario& s, const TrialOptions& o) {
  TrialBehaviour(s, o);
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
  if (in.obstacle_at_end && in.fault_abort) return "fault_abort";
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
  auto vec = [](const std::array<double, 3>& p) { return json::array({p[0], p[1], p[2]}); };
  json j;
  j["scenario"] = scenario;
  j["file"] = file;
  j["trial"] = trial;
  j["seed"] = seed;
  j["expected_outcome"] = expected_outcome;
  j["outcome"] = outcome;
  j["success"] = success;
  j["note"] = note;
  j["detected"] = detected;
  j["leg"] = leg.empty() ? json(nullptr) : json(leg);
  j["key_point_m"] = has_key_point ? vec(key_point_m) : json(nullptr);
  j["key_point_truth_m"] = has_key_point ? vec(key_point_truth_m) : json(nullptr);
  j["key_point_error_m"] = has_key_point ? json(key_point_error_m) : json(nullptr);
  j["object_start_m"] = poses(object_start_m);
  j["object_final_m"] = poses(object_final_m);
  j["corridor"] = {{"x_min_m", corridor.x_min_m}, {"x_max_m", corridor.x_max_m},
                   {"half_width_m", corridor.half_width_m}};
  j["tip_rms_error_m"] = has_tip_error ? json(tip_rms_error_m) : json(nullptr);
  j["tip_max_error_m"] = has_tip_error ? json(tip_max_error_m) : json(nullptr);
  j["ik_max_error_m"] = ik_max_error_m;
  j["peak_abs_effort"] = peak_abs_effort;
  j["overload_triggered"] = overload_triggered;
  if (overload_triggered) {
    j["overload"] = {{"time_s", overload_time_s}, {"joint", overload_joint},
                     {"effort", overload_effort}};
  }
  j["leg_at_stance"] = leg_at_stance;
  j["attempts"] = attempts;
  j["first_attempt_outcome"] = first_attempt_outcome;
  j["first_attempt_success"] = first_attempt_success;
  j["shutdown"] = shutdown;
  j["shutdown_joints"] = shutdown_joints;
  j["robot_fell"] = robot_fell;
  j["max_tilt_deg"] = max_tilt_deg;
  j["torso_drift_m"] = torso_drift_m;
  j["perception_hz"] = perception_hz;
  j["perception_frames"] = perception_frames;
  if (!perception_failure.empty()) j["perception_failure"] = perception_failure;
  j["gl_renderer"] = gl_renderer;
  j["sim_time_s"] = sim_time_s;
  j["wall_time_s"] = wall_time_s;
  j["warnings"] = warnings;
  json aborts = json::array();
  for (const auto& a : fault_aborts) {
    aborts.push_back({{"attempt", a.attempt}, {"time_s", a.time_s}, {"joint", a.joint},
                      {"reason", a.reason}});
  }
  j["faults"] = {{"injected", faults_injected},
                 {"frames_dropped", frames_dropped},
                 {"frames_stale", frames_stale},
                 {"status_dropouts", status_dropouts},
                 {"injected_shutdown_joint", injected_shutdown_joint.empty()
                                                 ? json(nullptr) : json(injected_shutdown_joint)},
                 {"injected_shutdown_time_s", injected_shutdown_joint.empty()
                                                  ? json(nullptr) : json(injected_shutdown_time_s)},
                 {"aborts", aborts},
                 {"ground_tilt_deg", ground_tilt_deg}};
  return j;
}

namespace {

// the true key points of an object, as a perfect perception would report them (scorer only)
std::array<Eigen::Vector3d, 5> TrueKeyPoints(const scenario::Object& o,
                                             const std::array<double, 3>& pose_body,
                                             double ground_z) {
  perception::Box box;
  box.center_m = Eigen::Vector3d(pose_body[0], pose_body[1], ground_z + o.Height() / 2);
  // the box's x axis is the one nearest body x (perception's convention)
  double yaw = std::remainder(pose_body[2], M_PI / 2);
  bool swapped = std::abs(std::remainder(pose_body[2] - yaw, M_PI)) > 1e-6;
  double dx = 2 * o.HalfX(), dy = 2 * o.HalfY();
  if (swapped) std::swap(dx, dy);
  box.size_m = Eigen::Vector3d(dx, dy, o.Height());
  box.yaw_rad = yaw;
  return perception::KeyPoints(box);
}

}  // namespace

TrialRecord RunTrial(const scenario::Scenario& s, const TrialOptions& o) {
  auto wall0 = std::chrono::steady_clock::now();
  TrialRecord r;
  r.scenario = s.name;
  r.file = s.file;
  r.trial = o.trial;
  r.seed = TrialSeed(s, o);
  r.expected_outcome = s.expect.outcome;

  // the behaviour, as data
  const scenario::BehaviourSpec behaviour = TrialBehaviour(s, o);

  // world of this trial, seeded from (scenario seed, trial)
  scenario::ServoConfig servo = scenario::LoadServoConfig(o.files.servos);
  sim::WorldSpec world = TrialWorld(s, r.seed, o.files);
  sim::Simulation sim(world, servo);
  sim::CheckPlacement(s, sim);
  sim.Reset(r.seed);

  // the controller's side: URDF kinematics, camera, perception
  auto kin = kinematics::RobotKinematics::FromUrdf(
      (std::filesystem::path(o.files.mjcf).parent_path() / "weaver.urdf").string());
  control::JointArray stance_q;
  for (int k = 0; k < 30; ++k) stance_q[k] = sim.stance()[k];
  control::StanceController stance(kin, stance_q);
  sensor::DepthCamera camera(sim, s.camera, Rng::Mix(r.seed, 2));
  camera.SetFaults(s.faults.camera);
  sim.servos().SetBusFaults(s.faults.servos.effort_noise_counts, s.faults.servos.dropout_fraction);
  r.faults_injected = s.faults.any();
  r.gl_renderer = camera.gl_info().renderer;
  perception::ObstacleDetector detector(s.perception);

  const int bus_steps = std::max(1, static_cast<int>(std::lround(servo.bus_period_s /
                                                                 sim.timestep())));
  // the video, when asked for: frames only at its own rate, what the controller knows drawn in
  std::unique_ptr<media::TrialVideo> video;
  media::Overlay overlay;
  if (!o.video.empty()) {
    std::filesystem::path parent = std::filesystem::path(o.video).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    video = std::make_unique<media::TrialVideo>(sim, o.video);
  }
  double max_tilt = 0;
  double perception_wall = 0;
  std::optional<perception::Detection> latest;
  double last_stamp = -1;
  auto step = [&](bool perceive) {
    if (perceive && camera.Due(sim.time())) {
      auto t0 = std::chrono::steady_clock::now();
      std::optional<DepthImage> frame = camera.MaybeCapture(sim);
      // a frame no newer than the last one used is stale (a repeat or a late delivery)
      if (frame && frame->stamp_s > last_stamp) {
        last_stamp = frame->stamp_s;
        latest = detector.Detect(*frame);
        ++r.perception_frames;
      }
      perception_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    sim.Step();
    if (video) video->MaybeFrame(sim, overlay);
    if (sim.Diverged()) throw RunError("simulation diverged at t=" + std::to_string(sim.time()));
    std::string w = sim.Warnings();
    if (!w.empty()) throw RunError("MuJoCo warning at t=" + std::to_string(sim.time()) + ": " + w);
    max_tilt = std::max(max_tilt, Torso(sim).tilt_deg);
  };
  auto stand = [&](double seconds, bool perceive) {
    int steps = static_cast<int>(std::lround(seconds / sim.timestep()));
    for (int i = 0; i < steps; ++i) {
      if (i % bus_steps == 0) sim.BusCycle();
      step(perceive);
    }
  };

  // settle from the stance keyframe, perceiving at the camera rate; the body frame "at start"
  // is the settled torso
  stand(o.settle_s, true);
  TorsoPose start = Torso(sim);
  const auto half = TorsoHalfSize(sim.model());
  r.corridor = {half[0], half[0] + kCorridorAhead, half[1] + kCorridorMargin};
  // the part of the corridor the front legs can work in (an obstacle beyond it is not one to
  // manipulate: docs/outcomes.md no_obstacle)
  Corridor reachable = r.corridor;
  reachable.x_max_m = std::min(r.corridor.x_max_m, s.perception.workspace.x_max_m);
  auto obstacles_in = [&](const Corridor& c, std::vector<std::array<double, 3>>* poses) {
    int nearest = -1;
    poses->clear();
    for (size_t i = 0; i < world.objects.size(); ++i) {
      poses->push_back(ToBody(sim.ObjectPose(static_cast<int>(i)), start));
      const auto& spec = world.objects[i].spec;
      if (spec.Height() >= kStepOverHeight && InCorridor(spec, poses->back(), c) &&
          (nearest < 0 || poses->back()[0] < (*poses)[nearest][0])) {
        nearest = static_cast<int>(i);
      }
    }
    return nearest;
  };
  const int nearest = obstacles_in(reachable, &r.object_start_m);
  const bool obstacle_at_start = nearest >= 0;
  stand(o.perceive_s, true);
  r.perception_hz = perception_wall > 0 ? r.perception_frames / perception_wall : 0;
  r.detected = latest && latest->detected;
  if (latest && !latest->detected) r.perception_failure = latest->failed_stage + ": " + latest->failure;
  if (latest && latest->ground_found) {
    r.ground_tilt_deg = std::acos(std::clamp(latest->ground.normal_up.z(), -1.0, 1.0)) * 180 / M_PI;
  }

  // does perception see an obstacle in the path? (the controller's own judgement, on its box)
  auto perceived_in_path = [&](const perception::Detection& d) {
    scenario::Object box;
    box.shape = scenario::Shape::kBox;
    box.size_m = {d.box.size_m.y(), d.box.size_m.x(), d.box.size_m.z()};
    return InCorridor(box, {d.box.center_m.x(), d.box.center_m.y(), d.box.yaw_rad}, reachable);
  };

  // legipulation on what perception reported (ground truth stays with the scorer), again with
  // a fresh look while the obstacle is still in the path, up to the scenario's attempts
  bool manipulated = false;
  bool last_fault_abort = false;
  const scenario::ServoFaults& inject = s.faults.servos;
  double motion_start = -1;  // simulation time the first motion began (for the injected fault)
  double tip_sq = 0;
  int tip_n = 0;
  std::ofstream log;
  for (int attempt = 0; attempt < s.attempts; ++attempt) {
    if (attempt > 0) {
      latest.reset();
      stand(o.perceive_s, true);
    }
    if (!latest || !latest->detected || !perceived_in_path(*latest)) break;
    const perception::Detection& det = *latest;
    // drawn where perception saw it, in the torso frame of that moment
    overlay.has_box = true;
    overlay.box_center_m = det.box.center_m;
    overlay.box_size_m = det.box.size_m;
    overlay.box_yaw_rad = det.box.yaw_rad;
    overlay.key_points_m.assign(det.key_points_m.begin(), det.key_points_m.end());
    {
      TorsoPose now = Torso(sim);
      Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
      w.translation() = Eigen::Vector3d(now.x, now.y, now.z);
      w.linear() = Eigen::AngleAxisd(now.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      overlay.world_from_body = w;
    }
    legipulation::ObstacleView view;
    view.key_points_m = det.key_points_m;
    view.center_m = det.box.center_m;
    view.ground_z_m = det.ground_found ? -det.ground.offset_m : 0.0;
    // a leg with a servo that shut down (a fault) is not used again
    std::array<bool, 6> unusable{};
    for (int k = 0; k < 30; ++k) unusable[k / 5] = unusable[k / 5] || sim.servos().shutdown(k);
    std::vector<int> legs = legipulation::ChooseLegs(s.leg, behaviour, view, unusable);
    if (legs.empty()) {
      r.note = "no leg left to manipulate with (a servo shut down)";
      break;
    }
    control::ManipulationParams mp;
    mp.overload_threshold = s.overload_threshold;
    mp.not_supporting = unusable;
    mp.servo = servo;
    control::ManipulationController ctl(stance, behaviour, legs, view, mp);
    overlay.selected_key_point = behaviour.key_point - 1;
    overlay.planned_path_m.clear();
    for (const auto& plan : ctl.plans()) {
      const Eigen::Vector3d s3(ctl.shift().x(), ctl.shift().y(), 0);
      for (double t = 0; t <= plan.trajectory.duration(); t += 0.05) {
        overlay.planned_path_m.push_back(plan.trajectory.Sample(t).position + s3);
      }
    }
    if (attempt == 0) {
      r.leg = legs.size() == 2 ? "both" : kinematics::LegNames()[legs[0]];
      const auto& kp = ctl.plans()[0].key_point_m;
      r.has_key_point = true;
      Eigen::Vector3d kp_body = kp + Eigen::Vector3d(ctl.shift().x(), ctl.shift().y(), 0);
      r.key_point_m = {kp_body.x(), kp_body.y(), kp_body.z()};
      if (nearest >= 0) {
        double gz = -start.z;  // the floor in the body frame at start
        auto truth = TrueKeyPoints(world.objects[nearest].spec, r.object_start_m[nearest], gz);
        // the true counterpart of the key point the controller used (mirrored for a right leg)
        legipulation::ObstacleView tv;
        tv.key_points_m = truth;
        Eigen::Vector3d t = legipulation::KeyPointFor(behaviour, legs[0], tv);
        r.key_point_truth_m = {t.x(), t.y(), t.z()};
        r.key_point_error_m = (t - kp_body).norm();
      }
    }

    // the time series of the manipulation (PlotJuggler and pandas read it as is)
    if (!o.log_dir.empty() && !log.is_open()) {
      std::filesystem::create_directories(o.log_dir);
      log.open(o.log_dir + "/timeseries.csv");
      log << "sim_time,attempt,phase,segment,leg,desired_x,desired_y,desired_z,actual_x,actual_y,actual_z,"
             "ik_error_m";
      for (const char* column : {",effort_", ",q_", ",goal_"}) {
        for (int k = 0; k < 30; ++k) {
          log << column << kinematics::LegNames()[k / 5] << "_" << kinematics::JointNames()[k % 5];
        }
      }
      log << "\n";
    }

    // the 100 Hz loop, the servos in between
    manipulated = true;
    ++r.attempts;
    const double t0 = sim.time();
    int steps = 0;
    const int max_steps = static_cast<int>(o.max_motion_s / sim.timestep());
    while (!ctl.done()) {
      if (steps++ > max_steps) throw RunError("manipulation did not finish in " +
                                              std::to_string(o.max_motion_s) + " s");
      if ((steps - 1) % bus_steps == 0) {
        sim.BusCycle();
        control::BusReadings bus;
        bus.positions = sim.PositionReadings();
        bus.efforts = sim.EffortReadings();
        for (int k = 0; k < 30; ++k) {
          bus.fresh[k] = sim.servos().fresh(k);
          bus.hardware_error[k] = sim.servos().hardware_error(k);
        }
        const control::JointArray& pos = bus.positions;
        const control::JointArray& eff = bus.efforts;
        control::ControlOutput out = ctl.Tick(sim.time() - t0, bus);
        // the injected servo fault, a set time into the first manipulation's motion
        if (inject.has_shutdown && r.injected_shutdown_joint.empty()) {
          if (out.phase == control::Phase::kMotion && motion_start < 0) motion_start = sim.time();
          if (motion_start >= 0 && sim.time() - motion_start >= inject.shutdown_after_motion_s) {
            const int leg = inject.shutdown_leg == "manipulating"
                                ? legs[0]
                                : static_cast<int>(std::find(kinematics::LegNames().begin(),
                                                             kinematics::LegNames().end(),
                                                             inject.shutdown_leg) -
                                                   kinematics::LegNames().begin());
            const int k = leg * 5 + inject.shutdown_joint;
            sim.servos().ForceShutdown(k);
            r.injected_shutdown_joint = kinematics::JointName(k);
            r.injected_shutdown_time_s = sim.time();
          }
        }
        overlay.caption = std::string("attempt ") + std::to_string(attempt + 1) + ": " +
                          control::PhaseName(out.phase) + (ctl.overload() ? " (overload)" : "");
        for (int k = 0; k < 30; ++k) sim.servos().SetGoal(k, out.goals[k], out.goal_velocity[k]);
        // tracking: desired tip against the true tip, both in the current torso frame
        const mjtNum* tp = sim.data()->qpos + sim.robot().root_qpos;
        Eigen::Quaterniond tq(tp[3], tp[4], tp[5], tp[6]);
        Eigen::Vector3d torso(tp[0], tp[1], tp[2]);
        Eigen::Vector3d desired0 = Eigen::Vector3d::Constant(NAN), actual0 = desired0;
        for (const auto& [leg, desired] : out.desired_tips) {
          Eigen::Vector3d site(sim.data()->site_xpos + 3 * sim.robot().tip_site[leg]);
          Eigen::Vector3d actual = tq.conjugate() * (site - torso);
          double e = (desired - actual).norm();
          tip_sq += e * e;
          ++tip_n;
          r.tip_max_error_m = std::max(r.tip_max_error_m, e);
          if (leg == legs[0]) {
            desired0 = desired;
            actual0 = actual;
          }
        }
        if (log.is_open()) {
          log << sim.time() << "," << attempt << "," << control::PhaseName(out.phase) << ","
              << out.segment << "," << kinematics::LegNames()[legs[0]];
          for (int i = 0; i < 3; ++i) log << "," << desired0[i];
          for (int i = 0; i < 3; ++i) log << "," << actual0[i];
          log << "," << out.ik_error_m;
          for (int k = 0; k < 30; ++k) log << "," << eff[k];
          for (int k = 0; k < 30; ++k) log << "," << pos[k];
          for (int k = 0; k < 30; ++k) log << "," << out.goals[k];
          log << "\n";
        }
      }
      step(false);
    }
    r.ik_max_error_m = std::max(r.ik_max_error_m, ctl.max_ik_error_m());
    if (ctl.overload()) {
      r.overload_triggered = true;
      r.overload_time_s = t0 + ctl.overload()->time_s;
      int k = ctl.overload()->joint;
      r.overload_joint = kinematics::JointName(k);
      r.overload_effort = ctl.overload()->effort;
    }
    if (ctl.fault()) {
      const control::FaultEvent& f = *ctl.fault();
      r.fault_aborts.push_back({attempt, t0 + f.time_s, kinematics::JointName(f.joint), f.reason});
    }
    // back at stance: every manipulating tip within 2 cm of its stance tip
    auto q = sim.JointPositions();
    r.leg_at_stance = true;
    for (int leg : legs) {
      kinematics::LegVector lq;
      for (int j = 0; j < 5; ++j) lq[j] = q[leg * 5 + j];
      double d = (kin.leg(leg).TipPose(lq).translation() - stance.stance_tips()[leg]).norm();
      if (d > 0.02) r.leg_at_stance = false;
    }
    // (a leg with a dead joint may not get back: leg_at_stance says so)
    last_fault_abort = ctl.fault().has_value();
    // the first attempt's outcome, scored as the final one would be
    if (attempt == 0) {
      std::vector<std::array<double, 3>> poses;
      ScoreInput in;
      in.any_shutdown = sim.servos().any_overload_shutdown();
      in.fault_abort = last_fault_abort;
      in.fell = max_tilt > kTiltFellDeg || Torso(sim).z < 0.5 * start.z;  // as the final score
      in.overload_abort = r.overload_triggered && r.leg_at_stance;
      in.obstacle_at_start = obstacle_at_start;
      in.obstacle_at_end = obstacles_in(r.corridor, &poses) >= 0;
      in.manipulated = true;
      in.detected = true;
      r.first_attempt_outcome = Score(in);
    }
    // an overload is final: the obstacle is too heavy for this leg (the paper's behaviour); so
    // is a servo that shut down (it stays off until reset: docs/robot.md). Lost status packets are
    // not: the next attempt starts afresh.
    if (ctl.overload()) break;
    if (ctl.fault() && sim.servos().shutdown(ctl.fault()->joint)) break;
  }
  r.has_tip_error = tip_n > 0;
  r.tip_rms_error_m = tip_n ? std::sqrt(tip_sq / tip_n) : 0;

  // stand, then score from the physics
  stand(o.observe_s, false);
  TorsoPose end = Torso(sim);
  const bool obstacle_at_end = obstacles_in(r.corridor, &r.object_final_m) >= 0;
  r.max_tilt_deg = max_tilt;
  r.robot_fell = max_tilt > kTiltFellDeg || end.z < 0.5 * start.z;
  r.torso_drift_m = std::hypot(end.x - start.x, end.y - start.y);
  for (int k = 0; k < 30; ++k) {
    std::string name = kinematics::JointName(k);
    r.peak_abs_effort[name] = sim.servos().peak_abs_effort(k);
    if (sim.servos().overload_shutdown(k)) r.shutdown_joints.push_back(name);
  }
  // the protective shutdown only: a servo the scenario shut down is a fault, not an overload
  r.shutdown = sim.servos().any_overload_shutdown();
  r.frames_dropped = camera.frames_dropped();
  r.frames_stale = camera.frames_stale();
  r.status_dropouts = sim.servos().dropouts();
  ScoreInput in;
  in.any_shutdown = r.shutdown;
  in.fault_abort = last_fault_abort;
  in.fell = r.robot_fell;
  in.overload_abort = r.overload_triggered && r.leg_at_stance;
  in.obstacle_at_start = obstacle_at_start;
  in.obstacle_at_end = obstacle_at_end;
  in.manipulated = manipulated;
  in.detected = r.detected;
  r.outcome = Score(in);
  r.success = r.outcome == r.expected_outcome;
  if (r.first_attempt_outcome.empty()) r.first_attempt_outcome = r.outcome;
  r.first_attempt_success = r.first_attempt_outcome == r.expected_outcome;
  if (r.overload_triggered && !r.leg_at_stance) r.note = "overload, but the leg did not get back to stance";
  if (!r.fault_aborts.empty() && !r.leg_at_stance) {
    r.note = "motion abandoned (" + r.fault_aborts.back().joint + ": " +
             r.fault_aborts.back().reason + "); the leg did not get back to stance";
  }
  if (!r.detected && obstacle_at_start) r.note = "perception: " + r.perception_failure;
  if (video) video->Finish();
  r.warnings = sim.Warnings();
  r.sim_time_s = sim.time();
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace legi::experiment
