#include "legi/control/manipulation.h"

#include <algorithm>

namespace legi::control {

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kShift: return "shift";
    case Phase::kMotion: return "motion";
    case Phase::kReturn: return "return";
    case Phase::kUnshift: return "unshift";
    case Phase::kDone: return "done";
  }
  return "?";
}

BusReadings BusReadings::Healthy(const JointArray& positions, const JointArray& efforts) {
  BusReadings b;
  b.positions = positions;
  b.efforts = efforts;
  b.fresh.fill(true);
  return b;
}

ManipulationController::ManipulationController(const StanceController& stance,
                                               const scenario::BehaviourSpec& behaviour,
                                               const std::vector<int>& legs,
                                               const legipulation::ObstacleView& obstacle,
                                               const ManipulationParams& params)
    : stance_(stance), behaviour_(behaviour), params_(params), legs_(legs),
      monitor_(params.overload_threshold), support_monitor_(params.supporting_threshold),
      filter_(params) {
  // torso shift that keeps the remaining legs' support (one lifted leg, or the centroid of
  // what is left when both front legs work)
  bool all_support = true;
  for (bool b : params_.not_supporting) all_support = all_support && !b;
  if (legs_.size() == 1 && all_support) {
    shift_ = stance_.SupportShift(legs_[0]);
  } else {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    int n = 0;
    for (int l = 0; l < kLegs; ++l) {
      if (std::find(legs_.begin(), legs_.end(), l) != legs_.end()) continue;
      if (params_.not_supporting[l]) continue;
      c += stance_.stance_tips()[l].head<2>();
      ++n;
    }
    shift_ = c / std::max(n, 1);
  }
  // plans in the body frame after the shift: the obstacle and the tips move by -shift
  obstacle_ = obstacle;
  Eigen::Vector3d s3(shift_.x(), shift_.y(), 0);
  for (auto& k : obstacle_.key_points_m) k -= s3;
  obstacle_.center_m -= s3;
  std::vector<Eigen::Vector3d> starts;
  for (int leg : legs_) starts.push_back(stance_.stance_tips()[leg] - s3);
  BuildPlans(starts);
  filter_.Start(stance_.stance_q());
  // the legs the supporting monitor watches, and the servo figures the load cap uses
  for (int l = 0; l < kLegs; ++l) {
    if (std::find(legs_.begin(), legs_.end(), l) == legs_.end()) non_manipulating_.push_back(l);
  }
  if (params_.watch_supporting) supporting_ = non_manipulating_;
  for (int j = 0; j < kJointsPerLeg; ++j) joint_servo_[j] = params_.servo.ForJoint(j);
  unshift_target_ = SupportOver(params_.not_supporting);
  // the legs out of support stay out of it after the motion
  if (std::none_of(params_.not_supporting.begin(), params_.not_supporting.end(),
                   [](bool b) { return b; })) {
    unshift_target_ = Eigen::Vector2d::Zero();
  }
}

Eigen::Vector2d ManipulationController::SupportOver(const PerLeg<bool>& out) const {
  int n_out = 0, one = -1;
  for (int l = 0; l < kLegs; ++l) {
    if (out[l]) {
      ++n_out;
      one = l;
    }
  }
  if (n_out == 0) return Eigen::Vector2d::Zero();
  if (n_out == 1) return stance_.SupportShift(one);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  int n = 0;
  for (int l = 0; l < kLegs; ++l) {
    if (out[l]) continue;
    c += stance_.stance_tips()[l].head<2>();
    ++n;
  }
  return c / std::max(n, 1);
}

void ManipulationController::BuildPlans(const std::vector<Eigen::Vector3d>& starts) {
  plans_.clear();
  for (size_t i = 0; i < legs_.size(); ++i) {
    const int leg = legs_[i];
    // the closest point the leg reaches, with a margin from the joint limits beyond the one
    // the tracking IK keeps; a point within a millimetre of the workspace is left where it is
    // (the tracking IK then points the tip down there when it can)
    const kinematics::LegChain& chain = stance_.kinematics().leg(leg);
    auto reach = [&chain](const Eigen::Vector3d& p) {
      kinematics::ReachOptions options;
      options.limit_margin_rad = 0.06;
      options.tolerance_m = 1e-3;
      return kinematics::NearestReachable(chain, p, nullptr, options).point;
    };
    trajectory::MotionLimits limits = params_.limits;
    limits.v_max_mps = behaviour_.tip_speed_m_s;  // the behaviour's push speed
    plans_.push_back(legipulation::BuildLegPlan(behaviour_, leg, obstacle_, starts[i], limits, reach));
  }
}

JointArray ManipulationController::Solve(const Eigen::Vector2d& shift,
                                         const PerLeg<Eigen::Vector3d>& tips, double* err) {
  return stance_.Goals(shift, tips, filter_.last(), err);
}

void ManipulationController::Abandon(double t, const JointArray& positions) {
  // hold where the legs are: goals at the measured positions, nothing fed forward, so the load
  // falls this cycle; the return starts from there, first backing off along the push's reverse
  for (int leg : legs_) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      filter_.Stop(JointIndex(leg, j), positions[JointIndex(leg, j)]);
      trim_[JointIndex(leg, j)] = 0;
    }
  }
  Eigen::Vector3d back_off = Eigen::Vector3d::Zero();
  if (!plans_.empty() && params_.back_off_m > 0) {
    Eigen::Vector3d v = plans_[0].trajectory.Sample(clock_).velocity;
    v.z() = 0;
    if (v.norm() > 1e-3) back_off = -params_.back_off_m * v.normalized();
  }
  StartReturn(t, positions, back_off);
}

double ManipulationController::ReturnDuration() const {
  double m = 0;
  for (size_t i = 0; i < legs_.size(); ++i) {
    if (!given_up_[legs_[i]]) m = std::max(m, returns_[i].duration());
  }
  return m;
}

void ManipulationController::StartReturn(double t, const JointArray& positions,
                                         const Eigen::Vector3d& back_off) {
  returns_.clear();
  Eigen::Vector3d s3(shift_.x(), shift_.y(), 0);
  for (int leg : legs_) {
    // from where the tip really is (encoders through the URDF), back to its stance
    kinematics::LegVector q;
    for (int j = 0; j < kJointsPerLeg; ++j) q[j] = positions[JointIndex(leg, j)];
    Eigen::Vector3d from = stance_.kinematics().leg(leg).TipPose(q).translation();
    Eigen::Vector3d mount = stance_.kinematics().leg(leg).mount().translation();
    returns_.push_back(legipulation::ReturnToStance(from, stance_.stance_tips()[leg] - s3,
                                                    params_.limits, params_.return_lift_m,
                                                    &mount, 0.08, back_off));
  }
  phase_ = Phase::kReturn;
  phase_start_ = t;
  clock_ = 0;
}

void ControlOutput::Clear() {
  goals = {};
  goal_velocity = {};
  phase = Phase::kShift;
  desired_tips.clear();
  ik_error_m = 0;
  segment.clear();
}

const ControlOutput& ManipulationController::Tick(double t, const JointArray& positions,
                                                  const JointArray& efforts) {
  return Tick(t, BusReadings::Healthy(positions, efforts));
}

const ControlOutput& ManipulationController::Tick(double t, const BusReadings& bus) {
  // the bus: cycles without a status packet, per servo
  for (int k = 0; k < kJoints; ++k) silent_cycles_[k] = bus.fresh[k] ? 0 : silent_cycles_[k] + 1;
  if (last_t_ < 0) known_errors_ = bus.hardware_error;
  const double dt = last_t_ >= 0 ? t - last_t_ : 0;
  UpdateTrim(bus, dt);
  bool aborted = CheckOverload(t, bus);
  Guard(t, bus);
  const double feed = Feed(bus.efforts);
  aborted = CheckFault(t, bus) || aborted;
  AdvancePhase(t, bus);

  // advance the legs' clock by dt, or less when a goal would move too fast
  ControlOutput& out = out_;
  out.Clear();
  double err = 0;
  const double step = filter_.Pace(
      dt, dt * feed, bus.hardware_error,
      [&](double s) { return GoalsAt(clock_ + s, &out, &err); }, &out.goals);
  clock_ += step;
  LimitGoals(bus, dt, aborted, &out);
  out.ik_error_m = err;
  max_ik_error_m_ = std::max(max_ik_error_m_, err);
  FeedForward(bus, dt, aborted, &out);
  CapLoad(bus, &out);
  filter_.Commit(out.goals);  // the IK's goals: the next cycle's seed, untrimmed
  ApplyTrim(clock_, &out);
  last_t_ = t;
  out.phase = phase_;
  return out;
}

// the manipulating legs' trim: what the encoders read short of last cycle's goal (which is where
// the joints should be now), integrated while the legs follow their trajectories, but not while
// the joint's load is in the caution band (it would wind up against an obstacle)
void ManipulationController::UpdateTrim(const BusReadings& bus, double dt) {
  if ((phase_ != Phase::kMotion && phase_ != Phase::kReturn) || dt <= 0 ||
      params_.trim_time_constant_s <= 0) {
    return;
  }
  for (int leg : legs_) {
    if (given_up_[leg]) continue;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const int k = JointIndex(leg, j);
      if (std::abs(bus.efforts[k]) >= params_.caution_frac * params_.overload_threshold[j]) continue;
      trim_[k] = std::clamp(trim_[k] + dt / params_.trim_time_constant_s *
                                           (filter_.last()[k] - bus.positions[k]),
                            -params_.trim_max_rad, params_.trim_max_rad);
    }
  }
}

// overload: abandon the motion at once, before a servo reaches its shutdown; the supporting legs
// are watched too
bool ManipulationController::CheckOverload(double t, const BusReadings& bus) {
  if (phase_ != Phase::kMotion || overload_) return false;
  overload_ = monitor_.Check(t, bus.efforts, legs_);
  if (!overload_) overload_ = support_monitor_.Check(t, bus.efforts, supporting_);
  if (!overload_) return false;
  Abandon(t, bus.positions);
  return true;
}

// near the threshold the phase's clock slows: the load rises slowly where it would otherwise
// overshoot the threshold by what a late reading lets through. Outside the motion every servo
// of the robot is watched (the supporting legs' threshold on the legs that do not manipulate).
double ManipulationController::Feed(const JointArray& efforts) const {
  if (phase_ == Phase::kDone) return 1.0;
  double ratio = std::max(monitor_.LoadRatio(efforts, legs_),
                          support_monitor_.LoadRatio(efforts, supporting_));
  if (phase_ != Phase::kMotion) ratio = std::max(ratio, support_monitor_.LoadRatio(efforts, non_manipulating_));
  return ClockFeed(ratio, params_);
}

// outside the motion there is no push to abandon: a reading at or over its threshold there is
// recorded (the phase's first), and the feed above has slowed the phase down to its floor
void ManipulationController::Guard(double t, const BusReadings& bus) {
  if (phase_ == Phase::kMotion || phase_ == Phase::kDone) return;
  for (const auto& e : guard_events_) {
    if (e.phase == phase_) return;
  }
  std::optional<legipulation::OverloadEvent> over = monitor_.Check(t, bus.efforts, legs_);
  if (!over) over = support_monitor_.Check(t, bus.efforts, non_manipulating_);
  if (over) guard_events_.push_back({phase_, t, over->joint, over->effort});
}

// a servo fault while a leg is in the air: abandon the motion and go back, as on overload
bool ManipulationController::CheckFault(double t, const BusReadings& bus) {
  if (phase_ != Phase::kMotion || overload_ || fault_) return false;
  auto manipulating = [&](int k) {
    return std::find(legs_.begin(), legs_.end(), LegOf(k)) != legs_.end();
  };
  for (int k = 0; k < kJoints && !fault_; ++k) {
    if (bus.hardware_error[k] && !known_errors_[k]) {
      fault_ = FaultEvent{t, k, "hardware error (torque off)"};
      // a manipulating leg with a servo off is given up: its other servos hold where they are,
      // for its way back would lean on the joint that no longer answers; the torso stays over
      // the legs that still carry it (the unshift's target)
      if (manipulating(k)) {
        given_up_[LegOf(k)] = true;
        for (int j = 0; j < kJointsPerLeg; ++j) {
          held_[JointIndex(LegOf(k), j)] = bus.positions[JointIndex(LegOf(k), j)];
        }
      }
    } else if (manipulating(k) && silent_cycles_[k] > params_.max_silent_cycles) {
      fault_ = FaultEvent{t, k, "no status packet for " + std::to_string(silent_cycles_[k]) +
                                    " bus cycles"};
    }
  }
  if (!fault_) return false;
  Abandon(t, bus.positions);
  return true;
}

// phase transitions: the shifts by wall time, the legs' motions by their own clock
void ManipulationController::AdvancePhase(double t, const BusReadings& bus) {
  const JointArray& positions = bus.positions;
  auto enter = [&](Phase p) {
    phase_ = p;
    phase_start_ = t;
    clock_ = 0;
  };
  auto longest = [](const auto& trajectories, auto duration) {
    double m = 0;
    for (const auto& x : trajectories) m = std::max(m, duration(x));
    return m;
  };
  // the shifts run on the phase's clock as the legs do (the guard slows it near a threshold)
  if (phase_ == Phase::kShift && clock_ >= params_.shift_s) {
    enter(Phase::kMotion);
    // the sequence starts from the tip's current pose (the paper's initial control point), as
    // the encoders put it: a loaded stance leg sits a few millimetres off its goal
    std::vector<Eigen::Vector3d> starts;
    for (int leg : legs_) {
      starts.push_back(stance_.kinematics().leg(leg).TipPose(kinematics::LegSlice(positions, leg))
                           .translation());
    }
    BuildPlans(starts);
  } else if (phase_ == Phase::kMotion &&
             clock_ >= longest(plans_, [](const auto& p) { return p.trajectory.duration(); })) {
    StartReturn(t, positions);
  } else if (phase_ == Phase::kReturn &&
             clock_ >= ReturnDuration()) {
    enter(Phase::kUnshift);
    // a leg whose servo reports a hardware error does not carry the torso back: the unshift
    // takes it over the legs that still do
    PerLeg<bool> out = params_.not_supporting;
    for (int k = 0; k < kJoints; ++k) out[LegOf(k)] = out[LegOf(k)] || bus.hardware_error[k];
    if (out != params_.not_supporting) unshift_target_ = SupportOver(out);
  } else if (phase_ == Phase::kUnshift && clock_ >= params_.unshift_s) {
    enter(Phase::kDone);
  }
}

// the goals for the phase's clock at `c` (with the torso shift of this cycle); out gets the
// desired tips and the first leg's segment
JointArray ManipulationController::GoalsAt(double c, ControlOutput* out,
                                           double* err) {
  const Eigen::Vector3d s3(shift_.x(), shift_.y(), 0);
  out->segment.clear();
  out->desired_tips.clear();
  PerLeg<Eigen::Vector3d> tips = stance_.stance_tips();
  Eigen::Vector2d shift = shift_;
  auto follow = [&](int leg, const trajectory::Trajectory& trajectory) {
    const trajectory::TipSample ts = trajectory.Sample(c);
    if (out->desired_tips.empty()) out->segment = trajectory.segments()[ts.segment].name;
    out->desired_tips.emplace_back(leg, ts.position);
    tips[leg] = ts.position + s3;
  };
  switch (phase_) {
    case Phase::kShift: shift = SmoothStep(c / params_.shift_s) * shift_; break;
    case Phase::kMotion:
      for (const auto& p : plans_) follow(p.leg, p.trajectory);
      break;
    case Phase::kReturn:
      for (size_t i = 0; i < legs_.size(); ++i) {
        if (!given_up_[legs_[i]]) follow(legs_[i], returns_[i]);
      }
      break;
    case Phase::kUnshift:
      shift = shift_ + SmoothStep(c / params_.unshift_s) * (unshift_target_ - shift_);
      break;
    case Phase::kDone: shift = unshift_target_; break;
  }
  JointArray goals = Solve(shift, tips, err);
  // a leg given up holds where it was
  for (int leg : legs_) {
    if (!given_up_[leg]) continue;
    for (int j = 0; j < kJointsPerLeg; ++j) goals[JointIndex(leg, j)] = held_[JointIndex(leg, j)];
  }
  return goals;
}

void ManipulationController::LimitGoals(const BusReadings& bus, double dt, bool aborted,
                                        ControlOutput* out) {
  // the cycle of an abort holds the manipulating legs where they are (the return's first IK
  // answer may sit elsewhere on the leg's self-motion: a step there, against a loaded leg, is a
  // load spike); the return's goals leave from there, limited in speed and acceleration
  if (aborted) {
    for (int leg : legs_) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        out->goals[JointIndex(leg, j)] = bus.positions[JointIndex(leg, j)];
      }
    }
  }
  // a servo with torque off follows nothing: its goal (and the next cycle's IK seed) is where
  // it is, so that the IK works with the joint as it hangs
  for (int k = 0; k < kJoints; ++k) {
    if (bus.hardware_error[k]) {
      out->goals[k] = bus.positions[k];
      filter_.Hold(k, bus.positions[k]);
    }
  }
  // what the slower clock could not bring within the limit (an IK still converging) is rate
  // limited, as a servo's profile velocity would, and its change of speed too, as a servo's
  // profile acceleration would: a goal that is rate limited on one cycle and not on the next
  // steps and stops on alternate cycles, and the efforts chatter
  if (!aborted) filter_.Limit(dt, &out->goals);
}

// the goals' velocity, low passed so that an IK that hesitates between ticks does not turn into
// torque spikes through the servos' feedforward
void ManipulationController::FeedForward(const BusReadings& bus, double dt, bool aborted,
                                         ControlOutput* out) {
  filter_.FeedForward(dt, aborted, bus.hardware_error, out->goals, &out->goal_velocity);
}

// the load cap, at stall: position error (with the trim) first, then the fed-forward velocity
void ManipulationController::CapLoad(const BusReadings& bus, ControlOutput* out) const {
  if (params_.servo.stall_torque_nm <= 0 || params_.servo.kp_nm_per_rad <= 0 ||
      (phase_ != Phase::kMotion && phase_ != Phase::kReturn)) {
    return;
  }
  for (int leg : legs_) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const scenario::ServoConfig& sv = joint_servo_[j];
      const double nm_per_radps =
          sv.stall_torque_nm * sv.velocity_feedforward / sv.no_load_speed_rad_s;
      const int k = JointIndex(leg, j);
      if (bus.hardware_error[k]) continue;
      const double cap = params_.stall_cap_frac * sv.TorqueFromEffort(params_.overload_threshold[j]);
      const double reach = cap / sv.kp_nm_per_rad;
      const double q = bus.positions[k];
      out->goals[k] = std::clamp(out->goals[k], q - reach - trim_[k], q + reach - trim_[k]);
      const double p = sv.kp_nm_per_rad * (out->goals[k] + trim_[k] - q);
      if (nm_per_radps > 0) {
        out->goal_velocity[k] = std::clamp(out->goal_velocity[k], (-cap - p) / nm_per_radps,
                                           (cap - p) / nm_per_radps);
      }
    }
  }
}

// the trim on the goals sent; it fades out over the torso's unshift (the leg is back on the
// ground)
void ManipulationController::ApplyTrim(double clock, ControlOutput* out) const {
  if (phase_ == Phase::kUnshift || phase_ == Phase::kDone) {
    const double fade = phase_ == Phase::kDone ? 0.0 : 1.0 - SmoothStep(clock / params_.unshift_s);
    for (int leg : legs_) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        out->goals[JointIndex(leg, j)] += fade * trim_[JointIndex(leg, j)];
      }
    }
  } else {
    for (int k = 0; k < kJoints; ++k) out->goals[k] += trim_[k];
  }
}

}  // namespace legi::control
