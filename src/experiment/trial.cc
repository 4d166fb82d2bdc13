#include "legi/experiment/trial.h"

#include <chrono>
#include <cmath>

#include "legi/common/cpu_clock.h"
#include "legi/common/error.h"
#include "legi/control/stance.h"
#include "legi/control/manipulation.h"
#include "legi/control/walk.h"
#include "legi/experiment/control_loop.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/media/trial_video.h"
#include "legi/mission/mission.h"
#include "legi/mission/walk_path.h"
#include "legi/perception/obstacle_detector.h"
#include "legi/sensor/depth_camera.h"
#include "observers/fault_schedule.h"
#include "observers/perception.h"
#include "observers/time_series.h"
#include "observers/tip_tracking.h"
#include "observers/video.h"
#include "observers/walk_watch.h"
#include "record_json.h"
#include "rules.h"
#include "scoring.h"
#include "trial_run.h"
#include "trial_setup.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

namespace legi::experiment {
namespace internal {
namespace {

double Horizontal(const Eigen::Vector3d& d) { return std::hypot(d.x(), d.y()); }

// the record's name for the legs that act: "both", or the one leg's ("AL")
std::string LegsName(const std::vector<int>& legs) {
  return legs.size() == 2 ? "both" : kLegNames[legs[0]];
}

}  // namespace

// --- the trial, in phases --------------------------------------------------------------------


TrialRun::TrialRun(const scenario::Scenario& s, const TrialOptions& o)
    : s_(s),
      o_(o),
      seeds_(SeedsOf(s, o)),
      behaviour_(TrialBehaviour(s, o)),
      at_feet_(s.walk.enabled && s.walk.around
                   ? TrialBehaviour(s, o, s.walk.at_feet_behaviour, "walk.at_feet_behaviour")
                   : scenario::BehaviourSpec()),
      servo_(scenario::LoadServoConfig(o.files.servos, s.model)),
      controller_(scenario::LoadControllerConfig(o.files.controller, s.model)),
      walk_look_(WalkLookParams(s)),
      world_(TrialWorld(s, seeds_, o.files)),
      sim_(world_, servo_),
      kin_(kinematics::RobotKinematics::FromUrdf(UrdfOf(o.files))),
      stance_(kin_, AtStance(s, seeds_, sim_)),
      mission_(kin_, s, behaviour_),
      camera_(sim_, s.camera, seeds_.camera()),
      loop_(sim_, servo_.bus_period_s),
      perception_(camera_, s.perception, walk_look_),
      faults_(s.faults.servos, r_) {
  r_.scenario = s.name;
  r_.file = s.file;
  r_.provenance = Provenance(s, o);
  r_.trial = o.trial;
  r_.seed = seeds_.trial;
  r_.expected_outcome = s.expect.outcome;
  for (const auto& placed : world_.objects) {
    r_.object_names.push_back(placed.spec.name);
    if (!s.walk.enabled) continue;
    TrialRecord::Obstacle o;
    o.name = placed.spec.name;
    r_.obstacles.push_back(o);
  }
  camera_.SetFaults(s.faults.camera);
  sim_.servos().SetBusFaults(s.faults.servos.effort_noise_counts, s.faults.servos.dropout_fraction);
  r_.faults_injected = s.faults.any();
  r_.gl_renderer = camera_.gl_info().renderer;
  // the robot as built, and what the controller believes of it (the datasheet and its gains)
  r_.plant = sim_.plant().ToJson(std::vector<double>(kJoints, servo_.kp_nm_per_rad));
  r_.plant["spread"] = internal::PlantSpreadJson(s.randomize.plant);
  r_.controller_belief = internal::BeliefJson(servo_);
  r_.model = nlohmann::json::object();
  for (const auto& [key, text] : s.model.values) r_.model[key] = internal::ScalarJson(text);
  loop_.Observe(&perception_);
  if (!o.video.empty()) {
    video_ = std::make_unique<Video>(sim_, o.video);
    loop_.Observe(video_.get());
  }
  loop_.Observe(&faults_);
  loop_.Observe(&tracking_);
  if (s.walk.enabled) CheckWalk(s, stance_);
  // the bag last: bad input above leaves no file
  if (!o.bag.empty()) {
    bag_ = std::make_unique<Bag>(sim_, o.bag, UrdfOf(o.files));
    loop_.Observe(bag_.get());
    perception_.on_frame = [this](const DepthImage& frame) { bag_->OnFrame(frame); };
  }
}

int TrialRun::ObstaclesIn(const Corridor& c, std::vector<std::array<double, 3>>* poses) const {
  int nearest = -1;
  poses->clear();
  for (size_t i = 0; i < world_.objects.size(); ++i) {
    poses->push_back(ToBody(sim_.ObjectPose(static_cast<int>(i)), start_));
    const auto& spec = world_.objects[i].spec;
    if (spec.Height() >= kStepOverHeight && InCorridor(spec, poses->back(), c) &&
        (nearest < 0 || poses->back()[0] < (*poses)[nearest][0])) {
      nearest = static_cast<int>(i);
    }
  }
  return nearest;
}

// does perception see an obstacle in the path? (the controller's own judgement, on its box)
// settle from the stance keyframe; the body frame "at start" is the settled torso
void TrialRun::Settle() {
  loop_.Stand(o_.settle_s);
  start_ = sim_.Torso();
  const Eigen::Vector3d half = sim_.TorsoHalfExtents();
  r_.corridor = scenario::PathCorridor(half.x(), half.y());
  // an obstacle beyond the front legs' workspace is not one to manipulate (docs/outcomes.md
  // no_obstacle)
  reachable_ = r_.corridor;
  reachable_.x_max_m = std::min(r_.corridor.x_max_m, s_.perception.workspace.x_max_m);
  nearest_ = ObstaclesIn(reachable_, &r_.object_start_m);
}

// a look: standing with the camera on; its last frame is the one acted on
void TrialRun::StandLooking(bool leave_out_legs) {
  perception_.Forget();
  // the legs where the encoders say they are, for a look that must not see the robot itself as
  // an obstacle (the walk's, which looks wider than the box in front); the manipulation's
  // looks run the paper's pipeline as it is
  perception_.SetSelf(leave_out_legs ? RobotLegs(kin_, ReadBus(sim_).positions)
                                     : std::vector<perception::Capsule>());
  perception_.walk_look = leave_out_legs;
  perception_.looking = true;
  const int steps = loop_.StandSteps(o_.perceive_s);
  perception_.look_last_step_s = sim_.time() + (steps - 1) * sim_.timestep();
  if (bag_) bag_->Event(sim_.time(), {{"event", "look"}});
  loop_.Stand(o_.perceive_s);
  perception_.looking = false;
}

// the first look, once settled
void TrialRun::Look() {
  StandLooking();
  const auto& latest = perception_.Latest();
  r_.perception_hz = perception_.Hz();
  r_.detected = latest && latest->detected;
  if (latest && !latest->detected) {
    r_.perception_failure = latest->failed_stage + ": " + latest->failure;
  }
  if (latest && latest->ground_found) {
    r_.ground_tilt_deg =
        std::acos(std::clamp(latest->ground.normal_up.z(), -1.0, 1.0)) * 180 / M_PI;
  }
}

bool TrialRun::Attempt(int attempt, bool for_walk, const scenario::BehaviourSpec* behaviour) {
  if (attempt > 0 && !for_walk) {  // a fresh look while the obstacle is still in the path
    StandLooking();
  }
  const auto& latest = perception_.Latest();
  // the decision: the look's detection and the bus as the controller last read it
  const mission::Act act = mission_.Decide(latest, ReadBus(sim_), for_walk, behaviour);
  const scenario::BehaviourSpec& b = behaviour ? *behaviour : behaviour_;
  if (!act.act) {
    if (!act.why_not.empty()) r_.note = act.why_not;
    return false;
  }
  const perception::Detection& det = *latest;
  const std::vector<int>& legs = act.legs;
  const int seen = r_.obstacles.empty() ? -1 : ObjectSeen(det);  // the scorer's match
  control::ManipulationParams mp;
  mp.overload_threshold = s_.overload_threshold;
  mp.not_supporting = act.not_supporting;
  mp.servo = servo_;  // the configuration (datasheet and gains), never the plant's draw
  control::ManipulationController ctl(stance_, b, legs, act.obstacle, mp);
  if (video_) {
    video_->attempt = attempt + 1;
    video_->ShowPlan(sim_, det, ctl, b.key_point - 1);
  }
  if (bag_) {
    bag_->attempt = attempt + 1;
    bag_->StartAttempt(sim_, det, ctl);
  }
  if (attempt == 0) RecordFirstAttempt(ctl, b, legs);
  EnsureLog();
  if (log_) log_->attempt = attempt + 1;

  manipulated_ = true;
  ++r_.attempts;
  const double t0 = sim_.time();
  loop_.Manipulate(ctl, o_.max_motion_s);
  if (bag_) bag_->EndAttempt(sim_);
  RecordAttemptEnd(ctl, legs, t0);
  if (seen >= 0) {
    const std::string end =
        ctl.overload() ? "overload_abort" : ctl.fault() ? "fault_abort" : "completed";
    ObstacleAction(seen, b.name + " (" + LegsName(legs) + "): " + end);
    TrialRecord::Obstacle& o = r_.obstacles[seen];
    if (!o.manipulated()) {
      o.first_attempt = end;
      o.first_attempt_in_corridor = InCorridor(world_.objects[seen].spec,
                                               ToBody(sim_.ObjectPose(seen), start_), r_.corridor);
    }
  }
  if (attempt == 0) {
    std::vector<std::array<double, 3>> poses;
    r_.first_attempt_outcome = ScoreNow(false, &poses);
  }
  // another attempt? (the mission: not after an overload, nor after a fault whose servo still
  // reports a hardware error)
  mission::AttemptEnd end;
  end.overload = ctl.overload().has_value();
  end.fault_joint = ctl.fault() ? ctl.fault()->joint : -1;
  const control::BusReadings bus = ReadBus(sim_);
  may_retry_ = mission_.Retry(attempt, end, bus);
  may_act_ = mission_.MayActAgain(end, bus);
  return may_retry_;
}

// the leg and the key point of the first attempt, and the true key point it stands for
void TrialRun::RecordFirstAttempt(const control::ManipulationController& ctl,
                                  const scenario::BehaviourSpec& b, const std::vector<int>& legs) {
  r_.leg = LegsName(legs);
  const Eigen::Vector3d kp_body =
      ctl.plans()[0].key_point_m + Eigen::Vector3d(ctl.shift().x(), ctl.shift().y(), 0);
  r_.has_key_point = true;
  r_.key_point_m = {kp_body.x(), kp_body.y(), kp_body.z()};
  if (nearest_ < 0) return;
  const double floor_z = -start_.position.z();  // the floor in the body frame at start
  legipulation::ObstacleView truth;
  truth.key_points_m =
      TrueKeyPoints(world_.objects[nearest_].spec, r_.object_start_m[nearest_], floor_z);
  // the true counterpart of the key point the controller used (mirrored for a right leg)
  const Eigen::Vector3d t = legipulation::KeyPointFor(b, legs[0], truth);
  r_.key_point_truth_m = {t.x(), t.y(), t.z()};
  r_.key_point_error_m = (t - kp_body).norm();
}

void TrialRun::RecordAttemptEnd(const control::ManipulationController& ctl,
                                const std::vector<int>& legs, double t0) {
  r_.ik_max_error_m = std::max(r_.ik_max_error_m, ctl.max_ik_error_m());
  if (ctl.overload()) {
    r_.overload_triggered = true;
    r_.overload_time_s = t0 + ctl.overload()->time_s;
    r_.overload_joint = JointName(ctl.overload()->joint);
    r_.overload_effort = ctl.overload()->effort;
  }
  for (const control::GuardEvent& g : ctl.guard_events()) {
    r_.guard_events.push_back({control::PhaseName(g.phase), t0 + g.time_s, JointName(g.joint),
                               g.effort});
  }
  if (ctl.fault()) {
    const control::FaultEvent& f = *ctl.fault();
    r_.fault_aborts.push_back({r_.attempts, t0 + f.time_s, JointName(f.joint), f.reason});
  }
  // back at stance: every manipulating tip within 2 cm of its stance tip (a leg with a dead
  // joint may not get back: leg_at_stance says so)
  const JointArray q = sim_.JointPositions();
  r_.leg_at_stance = true;
  for (int leg : legs) {
    const Eigen::Vector3d tip = kin_.leg(leg).TipPose(kinematics::LegSlice(q, leg)).translation();
    if ((tip - stance_.stance_tips()[leg]).norm() > 0.02) r_.leg_at_stance = false;
  }
  last_fault_abort_ = ctl.fault().has_value();
}

// the fall rule (docs/outcomes.md): the torso tilted past kTiltFellDeg at some step, or it is
// now below half its height at the start
bool TrialRun::Fell() const {
  return loop_.max_tilt_deg() > kTiltFellDeg || sim_.Torso().position.z() < 0.5 * start_.position.z();
}

scenario::Outcome TrialRun::ScoreNow(bool final, std::vector<std::array<double, 3>>* poses) {
  ScoreInput in;
  in.any_shutdown = sim_.servos().any_overload_shutdown();
  in.fault_abort = last_fault_abort_;
  in.fell = Fell();
  in.overload_abort = r_.overload_triggered && r_.leg_at_stance;
  in.obstacle_at_start = nearest_ >= 0;
  const int in_path = ObstaclesIn(r_.corridor, poses);
  if (final) in_path_at_end_ = in_path;
  in.obstacle_at_end = in_path >= 0;
  in.manipulated = !final || manipulated_;
  in.detected = !final || r_.detected;
  in.walked = final && (r_.walk.walked || walk_refused_);
  in.walk_contact = r_.walk.obstacle_contact;
  in.walk_complete =
      r_.walk.stopped_reason == "completed" && r_.walk.reached_goal && r_.walk.in_lane;
  return Score(in);
}

// stand a while after the last manipulation, as the paper's robot does before it walks on
void TrialRun::Observe() {
  loop_.Stand(o_.observe_s);
}

void TrialRun::EnsureLog() {
  if (o_.log_dir.empty() || log_) return;
  log_ = std::make_unique<TimeSeries>(o_.log_dir, tracking_);
  loop_.Observe(log_.get());
}




// the final score and what the record says besides it
void TrialRun::Finish() {
  r_.outcome = ScoreNow(true, &r_.object_final_m);
  ObstaclesAtTheEnd();
  r_.paper_path_clear = in_path_at_end_ < 0;
  r_.success = s_.expect.Met(r_.outcome);
  if (!r_.first_attempt_outcome) r_.first_attempt_outcome = r_.outcome;
  r_.first_attempt_success = s_.expect.Met(*r_.first_attempt_outcome);
  r_.max_tilt_deg = loop_.max_tilt_deg();
  r_.robot_fell = Fell();
  r_.torso_drift_m = drift_;
  r_.has_tip_error = tracking_.n > 0;
  r_.tip_rms_error_m = tracking_.n ? std::sqrt(tracking_.sum_sq / tracking_.n) : 0;
  r_.tip_max_error_m = tracking_.max_m;
  r_.perception_frames = perception_.detections;
  r_.camera_frames = perception_.captures;
  for (int k = 0; k < kJoints; ++k) {
    r_.peak_abs_effort[JointName(k)] = sim_.servos().peak_abs_effort(k);
    r_.peak_abs_reading[JointName(k)] = sim_.servos().peak_abs_reading(k);
    if (sim_.servos().overload_shutdown(k)) r_.shutdown_joints.push_back(JointName(k));
  }
  // the protective shutdown only: a servo the scenario shut down is a fault, not an overload
  r_.shutdown = sim_.servos().any_overload_shutdown();
  r_.frames_dropped = camera_.frames_dropped();
  r_.frames_stale = camera_.frames_stale();
  r_.status_dropouts = sim_.servos().dropouts();
  if (r_.overload_triggered && !r_.leg_at_stance) {
    r_.note = "overload, but the leg did not get back to stance";
  }
  if (!r_.fault_aborts.empty() && !r_.leg_at_stance) {
    r_.note = "motion abandoned (" + r_.fault_aborts.back().joint + ": " +
              r_.fault_aborts.back().reason + "); the leg did not get back to stance";
  }
  if (!r_.detected && nearest_ >= 0) r_.note = "perception: " + r_.perception_failure;
  if (r_.outcome == scenario::Outcome::kBlocked && r_.note.empty()) {
    r_.note = BlockedWhy(r_, in_path_at_end_,
                         in_path_at_end_ >= 0 ? world_.objects[in_path_at_end_].spec.name : "");
  }
  for (const auto& e : loop_.stand_events()) {
    r_.guard_events.push_back({"stand", e.time_s, JointName(e.joint), e.effort});
  }
  std::stable_sort(r_.guard_events.begin(), r_.guard_events.end(),
                   [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
  r_.warnings = sim_.Warnings();
  r_.sim_time_s = sim_.time();
  r_.bus_cycles = loop_.bus_cycles();
}

TrialRecord TrialRun::Run() {
  const double setup_ms = ThreadCpuMs() - cpu0_;  // the world, its compilation, GL, the URDF
  Settle();
  Look();
  for (int attempt = 0; mission_.LookBefore(attempt) && Attempt(attempt); ++attempt) {
  }
  Observe();
  drift_ = Horizontal(sim_.Torso().position - start_.position);  // before any walk
  Walk();
  Finish();
  if (bag_) {
    bag_->Event(sim_.time(), {{"event", "outcome"},
                              {"outcome", scenario::OutcomeName(r_.outcome)},
                              {"success", r_.success}, {"note", r_.note}});
    bag_->Finish();
  }
  if (video_) {
    video_->Finish();
    const media::VideoStats& v = video_->stats();
    r_.video = {{"frames", v.frames_written}, {"renders", v.frames_rendered},
                {"render_wall_ms", v.render_ms}, {"render_cpu_ms", v.render_cpu_ms},
                {"waiting_for_encoder_ms", v.write_ms}, {"encoder_cpu_s", v.encoder_cpu_s}};
  }
  r_.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  // where the trial's CPU went (this thread; ffmpeg, a process of its own, is not in it)
  auto& cpu = r_.cpu_ms;
  cpu["setup"] = setup_ms;
  cpu["physics"] = loop_.physics_cpu_ms();
  cpu["control"] = loop_.control_cpu_ms();
  // the camera: its render and read back, its noise, and what is left of its capture (faults)
  cpu["camera_render"] = camera_.render_cpu_ms();
  cpu["camera_noise"] = camera_.noise_cpu_ms();
  cpu["camera_other"] = perception_.camera_cpu_ms - camera_.render_cpu_ms() - camera_.noise_cpu_ms();
  cpu["perception"] = perception_.perception_cpu_ms;
  cpu["recording"] = (video_ ? video_->cpu_ms : 0.0) + (log_ ? log_->cpu_ms : 0.0);
  cpu["bag"] = bag_ ? bag_->cpu_ms : 0.0;  // run --bag: its messages, the cloud, the file
  double parts = 0;
  for (const auto& kv : cpu) parts += kv.second;
  cpu["total"] = ThreadCpuMs() - cpu0_;
  cpu["other"] = cpu["total"] - parts;
  return r_;
}

}  // namespace internal

TrialRecord RunTrial(const scenario::Scenario& s, const TrialOptions& o) {
  return internal::TrialRun(s, o).Run();
}

}  // namespace legi::experiment
