#include "legi/control/walk.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace legi::control {

const char* GaitName(Gait gait) { return gait == Gait::kTripod ? "tripod" : "wave"; }

Gait GaitFromName(const std::string& name) {
  if (name == "tripod") return Gait::kTripod;
  if (name == "wave") return Gait::kWave;
  throw std::invalid_argument("'" + name + "' is not a gait (tripod, wave)");
}

namespace {

constexpr double kStillM = 1e-6;  // metre: a step shorter than this is not taken
const std::vector<int> kAllLegs = {0, 1, 2, 3, 4, 5};  // the walk watches every leg

// the share of a gait cycle a leg is on the ground
double DutyFactor(Gait g) { return g == Gait::kTripod ? 0.5 : 5.0 / 6.0; }

// where each leg's swing starts in the cycle (its phase offset)
PerLeg<double> Offsets(Gait g) {
  PerLeg<double> o{};
  if (g == Gait::kTripod) {
    for (int leg : {0, 2, 4}) o[leg] = 0.0;  // AR, CR, BL
    for (int leg : {1, 3, 5}) o[leg] = 0.5;  // BR, CL, AL
  } else {
    // one leg at a time, back to front on the right, then on the left: CR BR AR CL BL AL
    const int order[kLegs] = {2, 1, 0, 3, 4, 5};
    for (int i = 0; i < kLegs; ++i) o[order[i]] = i / 6.0;
  }
  return o;
}

// integral of SmoothStep over [0, u]
double SmoothStepIntegral(double u) { return 0.5 * u - std::sin(M_PI * u) / (2 * M_PI); }

}  // namespace

WalkController::WalkController(const StanceController& stance, const WalkParams& params)
    : stance_ctl_(stance),
      params_(params),
      offset_(Offsets(GaitFromName(params.gait))),
      direction_(params.direction.normalized()),
      monitor_(params.threshold),
      filter_(params) {
  if (!(params.direction.norm() > 1e-9) || !direction_.allFinite()) {
    throw std::invalid_argument("direction must be a non-zero vector in the ground plane");
  }
  auto positive = [](double v, const char* key) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string(key) + " must be above zero");
    }
  };
  positive(params.distance_m, "distance_m");
  positive(params.speed_m_s, "speed_m_s");
  positive(params.stride_m, "stride_m");
  positive(params.step_height_m, "step_height_m");
  positive(params.ramp_cycles, "ramp_cycles");
  stance_ = params.stride_m / params.speed_m_s;
  period_ = stance_ / DutyFactor(GaitFromName(params.gait));
  ramp_ = params.ramp_cycles * period_;
  speed_ = params.speed_m_s;
  double cruise = params.distance_m / speed_ - ramp_;
  if (cruise < 0) {
    // too short to reach the cruise: the two ramps at the speed that covers the distance. Not
    // shorter ramps: the legs of the first swing would then have nothing to step (the body at
    // rest before their touch-down) and stay put in the body frame while the body moves,
    // dragged along the floor (a 3 cm walk read 3209 mA on a coxa so)
    speed_ = params.distance_m / ramp_;
    cruise = 0;
  }
  SetCruise(cruise);

  // every leg reaches both ends of its stance circle and the swing's apex
  const JointArray& q0 = stance.stance_q();
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector2d half = params.stride_m / 2 * direction_;
    for (const Eigen::Vector3d& d : {Eigen::Vector3d(half.x(), half.y(), 0),
                                    Eigen::Vector3d(-half.x(), -half.y(), 0),
                                    Eigen::Vector3d(0, 0, params.step_height_m)}) {
      PerLeg<Eigen::Vector3d> tips = stance.stance_tips();
      tips[leg] += d;
      double err = 0;
      JointArray seed = q0;
      for (int i = 0; i < 20; ++i) seed = stance.Goals(Eigen::Vector2d::Zero(), tips, seed, &err);
      if (err > 0.002) {
        std::ostringstream why;
        why << "stride_m " << params.stride_m << " and step_height_m " << params.step_height_m
            << ": leg " << kLegNames[leg] << " cannot reach its stance circle (misses by "
            << err * 1000 << " mm)";
        throw std::invalid_argument(why.str());
      }
    }
  }
}

Eigen::Vector3d WalkController::Along(double s, double z) const {
  return {direction_.x() * s, direction_.y() * s, z};
}

double WalkController::Travel(double t) const {
  const double v = speed_;
  if (t <= 0) return 0;
  if (t < ramp_) return v * ramp_ * SmoothStepIntegral(t / ramp_);
  const double up = v * ramp_ / 2;
  if (t < ramp_ + cruise_) return up + v * (t - ramp_);
  const double u = std::min((t - ramp_ - cruise_) / ramp_, 1.0);
  // integral of 1 - SmoothStep over [0, u]
  return up + v * cruise_ + v * ramp_ * (u - SmoothStepIntegral(u));
}

Eigen::Vector3d WalkController::LegOffset(int leg, double t, bool* swing) const {
  const double tw = swing_s();
  const double tau = t / period_ - offset_[leg];
  const double ts = (std::floor(tau) + offset_[leg]) * period_;  // this cycle's swing start
  auto travel = [&](double a, double b) { return Travel(b) - Travel(a); };
  // a stance that began at or before the start is the standing one: from the stance tip
  auto stance_x = [&](double te, double at) {
    return te <= 0 ? -travel(0, at) : travel(te, te + stance_) / 2 - travel(te, at);
  };
  if (t - ts < tw) {
    // lift-off where the last stance ended; touch-down ahead by half the coming stance's travel
    const double lift = stance_x(ts - stance_, ts);
    const double touch = travel(ts + tw, ts + tw + stance_) / 2;
    // along the curve with zero speed at lift-off and at touch-down (the goals' rate is fed
    // forward: a jump in it is a jump in the servos' current)
    if (std::abs(touch - lift) < kStillM) {  // nothing to step (after the stop): the leg stays
      *swing = false;
      return Along(lift, 0);
    }
    const double s = SmoothStep((t - ts) / tw);
    *swing = true;
    const double up = 4.0 / 3.0 * params_.step_height_m;  // the cubic peaks at 3/4 of it
    const trajectory::Bezier curve({{lift, 0, 0}, {lift, 0, up}, {touch, 0, up}, {touch, 0, 0}});
    const Eigen::Vector3d c = curve.Evaluate(s);  // along the walk's direction, and up
    return Along(c.x(), c.z());
  }
  *swing = false;
  return Along(stance_x(ts + tw, t), 0);  // since the touch-down at ts + tw
}

PerLeg<Eigen::Vector3d> WalkController::TipsAt(double t, PerLeg<bool>* swing) const {
  PerLeg<Eigen::Vector3d> tips = stance_ctl_.stance_tips();
  for (int leg = 0; leg < kLegs; ++leg) {
    bool in_air = false;
    tips[leg] += LegOffset(leg, t, &in_air);
    if (swing) (*swing)[leg] = in_air;
  }
  return tips;
}

void WalkController::Odometry(const PerLeg<Eigen::Vector3d>& measured,
                              const PerLeg<bool>& swing) {
  // the legs on the ground in both cycles: the body moved opposite to their tips
  double sum = 0;
  int n = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    if (swing[leg] || last_swing_[leg]) continue;
    sum += (measured[leg] - last_measured_[leg]).head<2>().dot(direction_);
    ++n;
  }
  if (n > 0) odometry_m_ -= params_.odometry_scale * sum / n;
}

void WalkController::Replan(double t) {
  const double planned = Travel(t);
  if (t < ramp_ + period_ || planned < 0.05 || odometry_m_ <= 0) return;
  const double found = std::clamp(odometry_m_ / planned, 0.5, 1.5);
  const double cruise =
      std::max(0.0, params_.distance_m / found / speed_ - ramp_);
  // every step in flight, and every stance under way, plans with the travel up to a period
  // ahead: the ramp down may move only while both the old and the new one start later
  const double horizon = t + period_;
  if (ramp_ + cruise_ <= horizon || ramp_ + cruise <= horizon) return;
  SetCruise(cruise);
}

void WalkController::SetCruise(double cruise_s) {
  cruise_ = cruise_s;
  stop_ = 2 * ramp_ + cruise_;
  end_ = stop_ + period_ + swing_s();  // one more step of each leg, onto its stance tip
}

WalkOutput WalkController::Tick(double t, const BusReadings& bus) {
  if (!started_) {
    filter_.Start(stance_ctl_.stance_q());
    last_t_ = t;
    started_ = true;
  }
  const double dt = t - last_t_;
  if (stopped_at_ < 0 && !done_) {
    for (int k = 0; k < kJoints; ++k) {
      if (bus.fresh[k] && std::abs(bus.efforts[k]) >= params_.threshold[JointType(k)]) {
        std::ostringstream why;
        why << "overload " << JointName(k) << " (" << std::lround(std::abs(bus.efforts[k])) << ")";
        stopped_ = why.str();
        return Stop(t, bus);
      }
    }
  }
  WalkOutput out;
  if (stopped_at_ >= 0) {
    Settle(t, &out);
  } else {
    Step(dt, bus, &out);
  }
  // within the servos' profile speed and acceleration, and the goals' rate fed forward so that
  // the servos do not lag the gait
  filter_.Limit(dt, &out.goals);
  filter_.FeedForward(dt, false, bus.hardware_error, out.goals, &out.goal_velocity);
  filter_.Commit(out.goals);
  last_t_ = t;
  return out;
}

// the gait's goals at its clock, which advances by dt, or less: the load guard slows it as any
// servo's reading nears its threshold, and it slows further so that no goal moves faster than
// the servos' profile speed (as the manipulation's clock does)
void WalkController::Step(double dt, const BusReadings& bus, WalkOutput* out) {
  const double ratio = monitor_.LoadRatio(bus.efforts, kAllLegs);
  const double step = filter_.Pace(dt, dt * ClockFeed(ratio, params_), bus.hardware_error,
                                   [&](double s) {
                                     out->tips = TipsAt(clock_ + s, &out->swing);
                                     return stance_ctl_.Goals(Eigen::Vector2d::Zero(), out->tips,
                                                              filter_.last(), &out->ik_error_m);
                                   },
                                   &out->goals);
  clock_ += step;
  // where the tips are (encoders, URDF), for the odometry
  const PerLeg<Eigen::Vector3d> measured = stance_ctl_.kinematics().Tips(bus.positions);
  if (have_measured_) Odometry(measured, out->swing);
  // Replan moves only what lies beyond a period ahead: the tips now are the same either side
  Replan(clock_);
  last_measured_ = measured;
  have_measured_ = true;
  last_swing_ = out->swing;
  if (clock_ >= end_) {
    done_ = true;
    stopped_ = "completed";
  }
}

// stopped: the legs that were swinging go down onto the ground from where they were; the others
// hold where the stop found them
void WalkController::Settle(double t, WalkOutput* out) {
  const double s = SmoothStep((t - stopped_at_) / params_.settle_s);
  out->tips = frozen_;
  for (int leg = 0; leg < kLegs; ++leg) {
    if (!stop_swing_[leg]) continue;
    const double ground = stance_ctl_.stance_tips()[leg].z();
    out->tips[leg].z() = frozen_[leg].z() + s * (ground - frozen_[leg].z());
    out->swing[leg] = out->tips[leg].z() > ground + 1e-4;
  }
  done_ = t - stopped_at_ >= params_.settle_s;
  out->goals =
      stance_ctl_.Goals(Eigen::Vector2d::Zero(), out->tips, filter_.last(), &out->ik_error_m);
  for (int leg = 0; leg < kLegs; ++leg) {
    if (stop_swing_[leg]) continue;
    for (int j = 0; j < kJointsPerLeg; ++j) out->goals[JointIndex(leg, j)] = held_[JointIndex(leg, j)];
  }
}

// The overload reaction, the manipulation's: hold where the legs are (goals at the encoders'
// positions, nothing fed forward), so that the load that crossed the threshold falls this
// cycle instead of the gait pressing on; then only the legs that were in the air go down
WalkOutput WalkController::Stop(double t, const BusReadings& bus) {
  WalkOutput out;
  stopped_at_ = t;
  held_ = bus.positions;
  TipsAt(clock_, &stop_swing_);
  frozen_ = stance_ctl_.kinematics().Tips(bus.positions);
  out.tips = frozen_;
  out.swing = stop_swing_;
  out.goals = bus.positions;
  for (int k = 0; k < kJoints; ++k) filter_.Stop(k, bus.positions[k]);
  filter_.FeedForward(t - last_t_, true, bus.hardware_error, out.goals, &out.goal_velocity);
  filter_.Commit(out.goals);
  last_t_ = t;
  return out;
}

}  // namespace legi::control
