// Walking (control/walk.h): the gait on its own (which legs swing when, the feet on the ground
// moving together, the end at stance), then 1 m walks in the simulation through the trial's own
// loop (experiment::ControlLoop) on each surface, tripod and wave: how far and how straight the
// robot went, how it tilted, the servos' peak currents, how closely the swinging tips followed
// their curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "legi/control/stance.h"
#include "legi/control/walk.h"
#include "legi/experiment/control_loop.h"
#include "legi/experiment/trial.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/sim/world.h"
#include "test_util.h"

namespace legi {
namespace {

class Walk : public ::testing::Test {
 protected:
  void SetUp() override {
    files_ = sim::ModelFiles::Default();
    servo_ = scenario::LoadServoConfig(files_.servos);
    kin_ = kinematics::RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
    auto sim = MakeSim("carpet");
    JointArray q;
    for (int k = 0; k < kJoints; ++k) q[k] = sim->stance()[k];
    stance_ = std::make_unique<control::StanceController>(kin_, q);
  }

  std::unique_ptr<sim::Simulation> MakeSim(const std::string& surface) {
    scenario::Scenario s;
    s.file = "(test)";
    s.name = "walk";
    s.surface = surface;
    Rng rng(7);
    auto sim = std::make_unique<sim::Simulation>(sim::BuildWorld(s, files_, rng), servo_);
    sim->Reset(7);
    return sim;
  }

  void ExpectStraightOnEverySurface(const control::WalkParams& p);

  sim::ModelFiles files_;
  scenario::ServoConfig servo_;
  kinematics::RobotKinematics kin_;
  std::unique_ptr<control::StanceController> stance_;
};

TEST_F(Walk, TripodsSwingInTurnAndWaveOneLegAtATime) {
  for (control::Gait gait : {control::Gait::kTripod, control::Gait::kWave}) {
    SCOPED_TRACE(control::GaitName(gait));
    control::WalkParams p;
    p.gait = control::GaitName(gait);
    p.speed_m_s = gait == control::Gait::kTripod ? 0.08 : 0.03;
    control::WalkController w(*stance_, p);
    int most_in_air = 0;
    for (double t = 0; t < w.duration_s(); t += 0.005) {
      PerLeg<bool> swing;
      w.TipsAt(t, &swing);
      int in_air = 0;
      for (int leg = 0; leg < kLegs; ++leg) in_air += swing[leg];
      most_in_air = std::max(most_in_air, in_air);
      if (gait == control::Gait::kTripod) {
        // AR CR BL (0, 2, 4) and BR CL AL (1, 3, 5): never one of each
        const bool first = swing[0] || swing[2] || swing[4];
        const bool second = swing[1] || swing[3] || swing[5];
        ASSERT_FALSE(first && second) << "t=" << t;
      } else {
        ASSERT_LE(in_air, 1) << "t=" << t;
      }
    }
    EXPECT_EQ(most_in_air, gait == control::Gait::kTripod ? 3 : 1);
  }
}

// and so do they in a walk too short to reach the cruise speed (its ramps are as long, to a
// lower speed): no leg stays put in the body frame while the others carry the body
TEST_F(Walk, FeetOnTheGroundMoveTogetherAndTheWalkEndsAtStance) {
  for (double distance : {1.0, 0.12, 0.03}) {
  SCOPED_TRACE(distance);
  control::WalkParams p;  // tripod at 0.08 m/s
  p.distance_m = distance;
  control::WalkController w(*stance_, p);
  const double dt = 0.01;
  double travelled = 0, apex = 0;
  for (double t = 0; t + dt < w.duration_s(); t += dt) {
    PerLeg<bool> s0, s1;
    const PerLeg<Eigen::Vector3d> a = w.TipsAt(t, &s0), b = w.TipsAt(t + dt, &s1);
    // every foot on the ground at both instants moves by the same step, backwards
    double step = NAN;
    for (int leg = 0; leg < kLegs; ++leg) {
      apex = std::max(apex, a[leg].z() - stance_->stance_tips()[leg].z());
      if (s0[leg] || s1[leg]) continue;
      const Eigen::Vector3d d = b[leg] - a[leg];
      EXPECT_NEAR(d.y(), 0, 1e-12);
      EXPECT_NEAR(d.z(), 0, 1e-12);
      if (std::isnan(step)) step = d.x();
      ASSERT_NEAR(d.x(), step, 1e-9) << "t=" << t << " leg " << kLegNames[leg];
    }
    if (std::isnan(step)) {  // no foot on the ground at both instants (tripods changing over)
      travelled += w.Travel(t + dt) - w.Travel(t);
      continue;
    }
    EXPECT_NEAR(-step, w.Travel(t + dt) - w.Travel(t), 1e-9);
    travelled += -step;
  }
  EXPECT_NEAR(travelled, distance, 1e-6);
  EXPECT_NEAR(w.Travel(w.duration_s()), distance, 1e-12);
  EXPECT_NEAR(apex, p.step_height_m, 1e-3);
  const PerLeg<Eigen::Vector3d> end = w.TipsAt(w.duration_s());
  for (int leg = 0; leg < kLegs; ++leg) {
    EXPECT_LT((end[leg] - stance_->stance_tips()[leg]).norm(), 1e-9) << kLegNames[leg];
  }
  }
}

// The walk is guarded as the manipulation is (control/goal_filter.h, the same GuardParams): near
// a threshold the gait's clock slows by the manipulation's rule, so that a load that builds
// while walking rises slowly rather than running past the threshold while its reading is a bus
// cycle late; at the threshold the walk stops
TEST_F(Walk, TheGaitsClockSlowsNearAThresholdByTheManipulationsRule) {
  control::WalkParams p;
  // the rule: real time below caution_frac (0.8) of the threshold, then the square of the
  // share of the band left, never below min_feed (0.05)
  EXPECT_DOUBLE_EQ(control::ClockFeed(0.5, p), 1.0);
  EXPECT_NEAR(control::ClockFeed(0.9, p), 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(control::ClockFeed(0.99, p), p.min_feed);
  control::WalkController w(*stance_, p);
  control::BusReadings bus = control::BusReadings::Healthy(stance_->stance_q(), JointArray{});
  const double dt = 0.01;
  double t = 0;
  w.Tick(t, bus);
  w.Tick(t += dt, bus);
  EXPECT_NEAR(w.clock_s(), dt, 1e-12);  // no load: the gait runs in real time
  const int femur = JointIndex(2, 2);    // CR's femur, a stance leg at the start
  for (double frac : {0.5, 0.9, 0.99}) {
    const double before = w.clock_s();
    bus.efforts[femur] = frac * p.threshold[2];
    w.Tick(t += dt, bus);
    EXPECT_NEAR((w.clock_s() - before) / dt, control::ClockFeed(frac, p), 1e-12) << frac;
  }
  EXPECT_TRUE(w.stopped_reason().empty());
  bus.efforts[femur] = p.threshold[2];
  w.Tick(t += dt, bus);
  EXPECT_NE(w.stopped_reason().find("overload CR_femur"), std::string::npos) << w.stopped_reason();
}

TEST_F(Walk, AStrideBeyondTheLegsIsRefused) {
  control::WalkParams p;
  p.stride_m = 1.0;
  EXPECT_THROW(control::WalkController(*stance_, p), std::invalid_argument);
  p.stride_m = 0.08;
  p.speed_m_s = 0;
  EXPECT_THROW(control::WalkController(*stance_, p), std::invalid_argument);
}

// what a walk in the simulation did
struct WalkResult {
  double forward_m = 0, lateral_m = 0, heading_deg = 0, max_tilt_deg = 0;
  double peak_reading = 0;          // largest |current| the bus delivered, any servo, mA
  double swing_max_error_m = 0;     // desired against true tip, torso frame, legs in the air
  double swing_rms_error_m = 0;
  std::string stopped;
  bool any_shutdown = false;
};

class SwingTracking : public experiment::LoopObserver {
 public:
  explicit SwingTracking(WalkResult& r) : r_(r) {}
  void OnWalkCycle(sim::Simulation& sim, const experiment::WalkCycle& c) override {
    for (int k = 0; k < kJoints; ++k) {
      r_.peak_reading = std::max(r_.peak_reading, std::abs(c.bus.efforts[k]));
    }
    // the previous cycle's desired tips are what the servos have been following since
    if (have_prev_) {
      for (int leg = 0; leg < kLegs; ++leg) {
        if (!prev_swing_[leg] || !c.out.swing[leg]) continue;
        const double e = (sim.TipInTorso(leg) - prev_[leg]).norm();
        r_.swing_max_error_m = std::max(r_.swing_max_error_m, e);
        sum_sq_ += e * e;
        ++n_;
      }
    }
    prev_ = c.out.tips;
    prev_swing_ = c.out.swing;
    have_prev_ = true;
    r_.swing_rms_error_m = n_ ? std::sqrt(sum_sq_ / n_) : 0;
  }

 private:
  WalkResult& r_;
  PerLeg<Eigen::Vector3d> prev_;
  PerLeg<bool> prev_swing_{};
  bool have_prev_ = false;
  double sum_sq_ = 0;
  int n_ = 0;
};

WalkResult WalkOn(sim::Simulation& sim, const control::StanceController& stance,
                  const control::WalkParams& p, double bus_period_s) {
  experiment::ControlLoop loop(sim, bus_period_s);
  loop.Stand(1.0);  // settle
  const sim::TorsoPose start = sim.Torso();
  WalkResult r;
  SwingTracking tracking(r);
  loop.Observe(&tracking);
  control::WalkController w(stance, p);
  // the guard may slow the gait's clock (near a threshold, and to keep every goal within the
  // servos' profile speed): a walk is allowed twice its planned time
  const double t0 = sim.time();
  loop.Walk(w, 2 * w.duration_s() + 5);
  std::printf("walk %.1f s, %.1f s planned\n", sim.time() - t0, w.duration_s());
  loop.Stand(0.5);
  const sim::TorsoPose end = sim.Torso();
  const Eigen::Vector3d d = end.position - start.position;
  const double c = std::cos(start.yaw_rad), s = std::sin(start.yaw_rad);
  r.forward_m = c * d.x() + s * d.y();
  r.lateral_m = -s * d.x() + c * d.y();
  r.heading_deg = std::remainder(end.yaw_rad - start.yaw_rad, 2 * M_PI) * 180 / M_PI;
  r.max_tilt_deg = loop.max_tilt_deg();
  r.stopped = w.stopped_reason();
  r.any_shutdown = sim.servos().any_overload_shutdown();
  return r;
}

// holds the torso where it is, high above the floor: the legs move in free air
class HeldInTheAir : public experiment::LoopObserver {
 public:
  explicit HeldInTheAir(sim::Simulation& sim) {
    const mjtNum* q = sim.data()->qpos + sim.robot().root_qpos;
    std::copy(q, q + 7, pose_);
    pose_[2] += 0.3;
  }
  void BeforeStep(sim::Simulation& sim) override {
    mjData* d = sim.mutable_data();
    std::copy(pose_, pose_ + 7, d->qpos + sim.robot().root_qpos);
    std::fill(d->qvel + sim.robot().root_dof, d->qvel + sim.robot().root_dof + 6, 0.0);
  }

 private:
  mjtNum pose_[7];
};

TEST_F(Walk, SwingingTipsFollowTheirCurvesInFreeAir) {
  for (control::Gait gait : {control::Gait::kTripod, control::Gait::kWave}) {
    SCOPED_TRACE(control::GaitName(gait));
    auto sim = MakeSim("carpet");
    experiment::ControlLoop loop(*sim, servo_.bus_period_s);
    HeldInTheAir held(*sim);
    loop.Observe(&held);
    loop.Stand(0.5);
    WalkResult r;
    SwingTracking tracking(r);
    loop.Observe(&tracking);
    control::WalkParams p;
    p.gait = control::GaitName(gait);
    p.speed_m_s = gait == control::Gait::kTripod ? 0.08 : 0.03;
    p.distance_m = 0.4;
    control::WalkController w(*stance_, p);
    loop.Walk(w, 2 * w.duration_s() + 5);  // the guard may slow the gait's clock (WalkOn)
    std::printf("%s in free air: swing tips max %.1f mm rms %.1f mm\n", control::GaitName(gait),
                r.swing_max_error_m * 1000, r.swing_rms_error_m * 1000);
    EXPECT_EQ(w.stopped_reason(), "completed");
    EXPECT_LT(r.swing_max_error_m, 0.005);
    EXPECT_GT(r.swing_rms_error_m, 0.0) << "no swing measured";
  }
}

void ExpectStraightWalk(const WalkResult& r) {
  EXPECT_EQ(r.stopped, "completed");
  EXPECT_FALSE(r.any_shutdown);
  EXPECT_GT(r.forward_m, 0.95) << "1 m commanded";
  EXPECT_LT(r.forward_m, 1.05);
  EXPECT_LT(std::abs(r.lateral_m), 0.03);
  EXPECT_LT(std::abs(r.heading_deg), 3.0);
  EXPECT_LT(r.max_tilt_deg, 5.0);
  EXPECT_LT(r.peak_reading, 3000.0);
  // on the ground a swing starts where its loaded stance left the tip, a few mm off its goal
  EXPECT_LT(r.swing_max_error_m, 0.015);
}

// 1 m of the gait on each surface, straight and within the servos' currents
void Walk::ExpectStraightOnEverySurface(const control::WalkParams& p) {
  for (const char* surface : {"carpet", "concrete", "marble"}) {
    SCOPED_TRACE(surface);
    auto sim = MakeSim(surface);
    const WalkResult r = WalkOn(*sim, *stance_, p, servo_.bus_period_s);
    std::printf("%s %s: forward %.3f m, lateral %.3f m, heading %.2f deg, tilt %.2f deg, "
                "peak reading %.0f, swing tips max %.1f mm rms %.1f mm\n",
                surface, p.gait.c_str(), r.forward_m, r.lateral_m, r.heading_deg,
                r.max_tilt_deg, r.peak_reading, r.swing_max_error_m * 1000,
                r.swing_rms_error_m * 1000);
    ExpectStraightWalk(r);
  }
}

// The walk takes a direction (OpenSHC's linear velocity command): sideways, every foot on the
// ground moves together the opposite way, steps are placed along it, and the robot in the
// simulation goes that way without turning
TEST_F(Walk, ASidewaysWalkMovesTheFeetAcrossAndTheRobotSideways) {
  control::WalkParams p;
  p.distance_m = 0.1;
  p.direction = Eigen::Vector2d(0, 1);  // left
  control::WalkController w(*stance_, p);
  const double dt = 0.01;
  for (double t = 0; t + dt < w.duration_s(); t += dt) {
    PerLeg<bool> s0, s1;
    const PerLeg<Eigen::Vector3d> a = w.TipsAt(t, &s0), b = w.TipsAt(t + dt, &s1);
    for (int leg = 0; leg < kLegs; ++leg) {
      const Eigen::Vector3d d = b[leg] - a[leg];
      ASSERT_NEAR(d.x(), 0, 1e-12) << "t=" << t << " leg " << kLegNames[leg];
      if (s0[leg] || s1[leg]) continue;
      EXPECT_NEAR(-d.y(), w.Travel(t + dt) - w.Travel(t), 1e-9) << "t=" << t;
    }
  }
  auto sim = MakeSim("carpet");
  const WalkResult r = WalkOn(*sim, *stance_, p, servo_.bus_period_s);
  EXPECT_EQ(r.stopped, "completed");
  EXPECT_NEAR(r.lateral_m, 0.1, 0.02) << "0.1 m to the left commanded";
  EXPECT_NEAR(r.forward_m, 0, 0.02);
  EXPECT_LT(std::abs(r.heading_deg), 3.0);
  control::WalkParams zero = p;
  zero.direction = Eigen::Vector2d::Zero();
  EXPECT_THROW(control::WalkController(*stance_, zero), std::invalid_argument);
}

TEST_F(Walk, OneMetreOfTripodOnEverySurface) {
  ExpectStraightOnEverySurface(control::WalkParams());  // tripod, 0.08 m/s
}

TEST_F(Walk, OneMetreOfWaveOnEverySurface) {
  control::WalkParams p;
  p.gait = control::GaitName(control::Gait::kWave);
  p.speed_m_s = 0.03;
  ExpectStraightOnEverySurface(p);
}

// whole trials that walk (scenarios/walk/): the outcome needs the walk. These are of the straight
// walk, unseen (walk.around off; walk_around_test.cc has the planned one)
experiment::TrialRecord WalkTrial(const std::string& file, int trial) {
  scenario::Scenario s = scenario::LoadScenario(test::Source(file));
  s.walk.around = false;
  experiment::TrialOptions o;
  o.trial = trial;
  return experiment::RunTrial(s, o);
}

TEST(WalkTrial, AnObstacleTooHeavyToMoveAndTooTallToStraddleIsWalkedIntoAndBlocked) {
  const experiment::TrialRecord r = WalkTrial("scenarios/walk/walk_tall_heavy_box.yaml", 0);
  EXPECT_TRUE(r.overload_triggered) << "the leg could not move it";
  ASSERT_TRUE(r.walk.walked);
  EXPECT_TRUE(r.walk.obstacle_contact);
  EXPECT_EQ(r.walk.contact_object, "box");
  EXPECT_EQ(r.outcome, scenario::Outcome::kBlocked) << r.note;
  EXPECT_LT(r.walk.distance_m, 0.5);
  EXPECT_FALSE(r.shutdown);
}

TEST(WalkTrial, NothingInFrontNeedsTheWalkAndGetsIt) {
  const experiment::TrialRecord r = WalkTrial("scenarios/walk/walk_nothing_carpet.yaml", 0);
  ASSERT_TRUE(r.walk.walked);
  EXPECT_EQ(r.walk.stopped_reason, "completed");
  EXPECT_GE(r.walk.distance_m, 0.95);
  EXPECT_FALSE(r.walk.obstacle_contact);
  EXPECT_GT(r.walk.positive_work_j, 0.0);
  EXPECT_GT(r.walk.cost_of_transport, 0.0);
  EXPECT_EQ(r.outcome, scenario::Outcome::kNoObstacle);
  // the feet's path: at the goal and within the lane
  EXPECT_TRUE(r.walk.reached_goal) << r.walk.goal_error_m;
  EXPECT_LE(r.walk.goal_error_m, 0.05);
  EXPECT_TRUE(r.walk.in_lane) << r.walk.max_lane_offset_m;
  EXPECT_GT(r.walk.max_lane_offset_m, 0.0) << "the torso sways as it walks";
  const nlohmann::json j = r.ToJson();
  for (const char* key : {"distance_m", "lateral_drift_m", "heading_drift_deg", "max_tilt_deg",
                          "obstacle_contact", "peak_abs_effort_max", "stopped_reason",
                          "goal_error_m", "max_lane_offset_m", "in_lane", "reached_goal"}) {
    EXPECT_TRUE(j["walk"].contains(key)) << key;
  }
}

// A walk that leaves its lane did not walk the path, whatever else it did: the same walk with a
// lane narrower than the torso's sway is `blocked`, and its note says why
TEST(WalkTrial, AWalkThatLeavesItsLaneIsBlocked) {
  scenario::Scenario s = scenario::LoadScenario(test::Source("scenarios/walk/walk_nothing_carpet.yaml"));
  s.walk.around = false;
  experiment::TrialOptions o;
  const experiment::TrialRecord wide = experiment::RunTrial(s, o);
  ASSERT_TRUE(wide.walk.in_lane);
  s.walk.lane_m = wide.walk.max_lane_offset_m / 2;
  const experiment::TrialRecord narrow = experiment::RunTrial(s, o);
  EXPECT_DOUBLE_EQ(narrow.walk.max_lane_offset_m, wide.walk.max_lane_offset_m)
      << "the lane only judges the walk";
  EXPECT_FALSE(narrow.walk.in_lane);
  EXPECT_EQ(narrow.outcome, scenario::Outcome::kBlocked);
  EXPECT_NE(narrow.note.find("left its lane"), std::string::npos) << narrow.note;
}

}  // namespace
}  // namespace legi
