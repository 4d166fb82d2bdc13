// Legipulation in the simulation: a front leg follows a push_aside trajectory with no object in
// the world and tracks it within 10 mm (5 mm RMS); pushing against a fixed wall trips the
// overload detector, the leg gets back to stance with no servo shut down and the robot standing;
// the overload thresholds are honoured per joint.
//
// Run through the trial's own loop (experiment::ControlLoop): the 100 Hz controller on the bus's
// readings, the servos' bus cycle every 10 physics steps, the physics between; the tracking error
// as the desired tip against the true tip site, both in the current torso frame. The obstacle view is the ground truth key
// points of a virtual box (the paper's Object 2, 300 x 224 x 115 mm at (0.36, -0.03)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "legi/control/manipulation.h"
#include "legi/control/stance.h"
#include "legi/experiment/control_loop.h"
#include "legi/kinematics/leg_chain.h"
#include "legi/legipulation/sequence.h"
#include "legi/scenario/behaviour_spec.h"
#include "legi/sim/world.h"
#include "paper_box.h"
#include "test_util.h"

namespace legi {
namespace {

// the paper's Object 2 (scenarios/paper/object2_carpet.yaml): 300 mm along body y, 224 mm
// along x, 115 mm high, centred at (0.36, -0.03) on the floor, yaw 0
constexpr double kBoxX = 0.36, kBoxY = -0.03;
constexpr double kBoxDepth = 0.224, kBoxWidth = 0.300, kBoxHeight = 0.115;

// the key points as a perfect perception reports them (tests/paper_box.h)
legipulation::ObstacleView BoxView(double ground_z) {
  return test::PaperBoxView(ground_z, kBoxX, kBoxY);
}

// what one manipulation did
struct Outcome {
  int leg = -1;
  // tracking over the motion phase: desired (this cycle's) against the true tip site
  double motion_max_m = 0, motion_rms_m = 0;
  int motion_cycles = 0;
  // the same against the previous cycle's desired tip (the goal the servos were given): the
  // one cycle of transport the measurement above includes, taken out (diagnosis only)
  double motion_max_prev_m = 0;
  double max_ik_error_m = 0;
  std::optional<legipulation::OverloadEvent> overload;
  JointArray peak_motion_reading{};  // |reading| seen in the motion phase
  std::vector<std::pair<double, JointArray>> motion_readings;  // (t, readings)
  double leg_to_stance_encoders_m = 0;  // URDF tip from the encoders vs the stance tip
  double leg_to_stance_site_m = 0;      // true tip site (torso frame) vs the stance tip
  bool any_shutdown = false;
  std::vector<int> shutdown_joints;
  double peak_abs_effort_leg = 0;       // true effort, the manipulating leg, noise free
  double max_tilt_deg = 0;
  double torso_z_start = 0, torso_z_end = 0;
  bool fell = false;
  double t_motion_start = -1, t_motion_end = -1;
};

class Legipulation : public ::testing::Test {
 protected:
  void SetUp() override {
    files_ = sim::ModelFiles::Default();
    servo_ = scenario::LoadServoConfig(files_.servos);
    kin_ = kinematics::RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
    auto behaviours = scenario::LoadBehaviours(test::Source("models/behaviours.yaml"));
    ASSERT_TRUE(behaviours.count("push_aside"));
    push_aside_ = behaviours.at("push_aside");
  }

  // A world with no objects (carpet); `extra_geoms` are appended to its worldbody (static).
  std::unique_ptr<sim::Simulation> MakeSim(const std::string& extra_geoms = "") {
    scenario::Scenario s;
    s.file = "(test)";
    s.name = "legipulation";
    s.surface = "carpet";
    Rng rng(7);
    sim::WorldSpec w = sim::BuildWorld(s, files_, rng);
    if (!extra_geoms.empty()) {
      size_t at = w.xml.rfind("</worldbody>");
      EXPECT_NE(at, std::string::npos);
      w.xml.insert(at, extra_geoms);
    }
    auto sim = std::make_unique<sim::Simulation>(w, servo_);
    sim->Reset(7);
    return sim;
  }

  // what the test looks at in each control cycle
  class Recorder : public experiment::LoopObserver {
   public:
    Recorder(Outcome& r, control::Phase initial) : r_(r), phase_(initial) {}
    void OnCycle(sim::Simulation& sim, const experiment::Cycle& c) override {
      const JointArray& eff = c.bus.efforts;
      // the cycles the monitor checks: those that start in the motion phase
      if (phase_ == control::Phase::kMotion) r_.motion_readings.emplace_back(c.t_s, eff);
      phase_ = c.ctl.phase();
      if (c.out.phase != control::Phase::kMotion) {
        has_prev_ = false;
        return;
      }
      if (r_.t_motion_start < 0) r_.t_motion_start = c.t_s;
      r_.t_motion_end = c.t_s;
      for (int k = 0; k < kJoints; ++k) {
        r_.peak_motion_reading[k] = std::max(r_.peak_motion_reading[k], std::abs(eff[k]));
      }
      for (const auto& [leg, desired] : c.out.desired_tips) {
        const Eigen::Vector3d actual = sim.TipInTorso(leg);
        const double e = (desired - actual).norm();
        sum_sq += e * e;
        ++r_.motion_cycles;
        r_.motion_max_m = std::max(r_.motion_max_m, e);
        if (has_prev_) {
          r_.motion_max_prev_m = std::max(r_.motion_max_prev_m, (prev_desired_ - actual).norm());
        }
        prev_desired_ = desired;
        has_prev_ = true;
      }
    }
    double sum_sq = 0;

   private:
    Outcome& r_;
    control::Phase phase_;
    // the previous cycle's desired tip (has_prev_ false: none); not a std::optional, which gcc
    // 12 flags as maybe uninitialised around Eigen's vectorised difference
    Eigen::Vector3d prev_desired_ = Eigen::Vector3d::Zero();
    bool has_prev_ = false;
  };

  // settle, then one manipulation of `leg` ("auto" chooses from the box's side) with `params`;
  // a diverging simulation, a MuJoCo warning or a motion past 40 s throws (legi::RunError)
  Outcome Manipulate(sim::Simulation& sim, scenario::LegChoice leg_option,
                     const control::ManipulationParams& params) {
    Outcome r;
    JointArray stance_q;
    for (int k = 0; k < kJoints; ++k) stance_q[k] = sim.stance()[k];
    control::StanceController stance(kin_, stance_q);
    experiment::ControlLoop loop(sim, servo_.bus_period_s);
    loop.Stand(1.0);  // settle from the keyframe; the body frame is the settled torso
    const sim::TorsoPose start = sim.Torso();
    r.torso_z_start = start.position.z();
    legipulation::ObstacleView view = BoxView(-start.position.z());
    std::vector<int> legs = legipulation::ChooseLegs(leg_option, push_aside_, view);
    EXPECT_EQ(legs.size(), 1u);
    r.leg = legs[0];
    control::ManipulationController ctl(stance, push_aside_, legs, view, params);
    Recorder recorder(r, ctl.phase());
    loop.Observe(&recorder);
    loop.Manipulate(ctl, 40.0);
    r.motion_rms_m = r.motion_cycles ? std::sqrt(recorder.sum_sq / r.motion_cycles) : 0;
    r.max_ik_error_m = ctl.max_ik_error_m();
    r.overload = ctl.overload();
    // back at stance: the tip from the encoders (as RunTrial scores it) and the true tip site
    const Eigen::Vector3d stance_tip = stance.stance_tips()[r.leg];
    const JointArray q = sim.JointPositions();
    r.leg_to_stance_encoders_m =
        (kin_.leg(r.leg).TipPose(kinematics::LegSlice(q, r.leg)).translation() - stance_tip).norm();
    r.leg_to_stance_site_m = (sim.TipInTorso(r.leg) - stance_tip).norm();
    loop.Stand(1.0);  // stand a while after, as a trial does before scoring
    const sim::TorsoPose end = sim.Torso();
    r.torso_z_end = end.position.z();
    r.max_tilt_deg = loop.max_tilt_deg();
    r.fell = r.max_tilt_deg > 30.0 || end.position.z() < 0.5 * start.position.z();
    r.any_shutdown = sim.servos().any_shutdown();
    for (int k = 0; k < kJoints; ++k) {
      if (sim.servos().shutdown(k)) r.shutdown_joints.push_back(k);
      if (LegOf(k) == r.leg) r.peak_abs_effort_leg = std::max(r.peak_abs_effort_leg,
                                                              sim.servos().peak_abs_effort(k));
    }
    return r;
  }

  static void Report(const char* what, const Outcome& r) {
    std::printf("[%s] leg %s: motion %.2f..%.2f s, %d cycles: tip error max %.2f mm, rms %.2f mm "
                "(vs previous cycle's goal: max %.2f mm); IK max %.2f mm; leg peak |effort| %.0f; "
                "back at stance %.1f mm (encoders) %.1f mm (site); tilt max %.2f deg; torso z "
                "%.4f -> %.4f m; shutdown %s\n",
                what, kLegNames[r.leg], r.t_motion_start, r.t_motion_end,
                r.motion_cycles, 1e3 * r.motion_max_m, 1e3 * r.motion_rms_m,
                1e3 * r.motion_max_prev_m, 1e3 * r.max_ik_error_m, r.peak_abs_effort_leg,
                1e3 * r.leg_to_stance_encoders_m, 1e3 * r.leg_to_stance_site_m, r.max_tilt_deg,
                r.torso_z_start, r.torso_z_end, r.any_shutdown ? "YES" : "no");
    std::printf("[%s] peak |reading| in motion, %s coxa..tarsus:", what,
                kLegNames[r.leg]);
    for (int j = 0; j < kJointsPerLeg; ++j) std::printf(" %.0f", r.peak_motion_reading[JointIndex(r.leg, j)]);
    std::printf("\n");
    if (r.overload) {
      std::printf("[%s] overload: joint %s, effort %.1f >= threshold %.0f at t = %.3f s\n", what,
                  JointName(r.overload->joint).c_str(), r.overload->effort, r.overload->threshold,
                  r.overload->time_s);
    }
    std::fflush(stdout);
  }

  sim::ModelFiles files_;
  scenario::ServoConfig servo_;
  kinematics::RobotKinematics kin_;
  scenario::BehaviourSpec push_aside_;
};

// 1. push_aside in free air, for the leg "auto" chooses (the box leans right, so AL sweeps it)
// and for the mirrored one. The requirements: the tip within 10 mm of its trajectory at every
// cycle, half the paper's 20 mm on the real robot in contact, so that the other half is left to
// the contact; and within 5 mm RMS, half the 1 cm voxel the perception finds the key point on,
// so that tracking adds less than the perception's own resolution.
TEST_F(Legipulation, PushAsideWithNoObjectTracksWithinHalfThePapersError) {
  for (scenario::LegChoice leg : {scenario::LegChoice::kAuto, scenario::LegChoice::kAR}) {
    SCOPED_TRACE(scenario::LegChoiceName(leg));
    auto sim = MakeSim();
    Outcome r = Manipulate(*sim, leg, control::ManipulationParams());
    Report(scenario::LegChoiceName(leg), r);
    if (leg == scenario::LegChoice::kAuto) {
      EXPECT_EQ(r.leg, kLegAL);
    }
    EXPECT_GT(r.motion_cycles, 100) << "the motion phase ran";
    EXPECT_LT(r.motion_max_m, 0.010) << "max tip error over the motion phase (m)";
    EXPECT_LT(r.motion_rms_m, 0.005) << "RMS tip error over the motion phase (m)";
    // nothing in the way: no overload at the paper's 3200, no shutdown, standing, at stance
    EXPECT_FALSE(r.overload.has_value());
    EXPECT_FALSE(r.any_shutdown);
    EXPECT_FALSE(r.fell);
    EXPECT_LT(r.leg_to_stance_encoders_m, 0.02);
  }
}

// 2. A fixed wall where the sweep goes: the box welded in place (a static geom of the box's
// size, colliding with the legs as objects do). The detector trips, the leg is back at stance,
// no servo shut down, the robot did not fall.
TEST_F(Legipulation, PushingAFixedWallTripsOverloadAndReturnsToStance) {
  char wall[512];
  std::snprintf(wall, sizeof wall,
                "<geom name=\"wall\" type=\"box\" pos=\"%.4f %.4f %.4f\" size=\"%.4f %.4f %.4f\" "
                "contype=\"1\" conaffinity=\"3\" friction=\"0.5 0.005 0.0001\"/>",
                kBoxX, kBoxY, kBoxHeight / 2, kBoxDepth / 2, kBoxWidth / 2, kBoxHeight / 2);
  auto sim = MakeSim(wall);
  ASSERT_GE(mj_name2id(sim->model(), mjOBJ_GEOM, "wall"), 0);
  control::ManipulationParams params;
  Outcome r = Manipulate(*sim, scenario::LegChoice::kAuto, params);
  Report("wall", r);
  ASSERT_TRUE(r.overload.has_value()) << "pushing a fixed wall did not trip the detector";
  EXPECT_EQ(LegOf(r.overload->joint), r.leg) << "tripped on the manipulating leg";
  EXPECT_GE(std::abs(r.overload->effort), r.overload->threshold);
  EXPECT_EQ(r.overload->threshold, params.overload_threshold[JointType(r.overload->joint)]);
  EXPECT_GT(r.overload->time_s, r.t_motion_start) << "during the motion";
  EXPECT_FALSE(r.any_shutdown) << "shut down: " << (r.shutdown_joints.empty()
                                                         ? std::string()
                                                         : JointName(r.shutdown_joints[0]));
  EXPECT_LT(r.peak_abs_effort_leg, servo_.shutdown_effort);
  EXPECT_LT(r.leg_to_stance_encoders_m, 0.02) << "leg back at its stance tip (encoders, m)";
  EXPECT_LT(r.leg_to_stance_site_m, 0.02) << "leg back at its stance tip (true site, m)";
  EXPECT_FALSE(r.fell) << "tilt " << r.max_tilt_deg << " deg";
}

// 3. Per-joint thresholds: in free air, one joint's threshold set below what that joint reads
// during the motion (the others at the paper's 3200) trips on that joint, at the first cycle
// its reading crosses.
TEST_F(Legipulation, OverloadThresholdPerJointIsHonoured) {
  auto free_sim = MakeSim();
  Outcome free = Manipulate(*free_sim, scenario::LegChoice::kAuto, control::ManipulationParams());
  ASSERT_FALSE(free.overload.has_value());
  const int leg = free.leg;
  int tested = 0;
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const double peak = free.peak_motion_reading[JointIndex(leg, j)];
    if (peak < 200) continue;  // a joint that hardly works in this motion
    SCOPED_TRACE(JointName(JointIndex(leg, j)));
    control::ManipulationParams params;
    params.overload_threshold[j] = std::round(0.6 * peak);
    // the monitor alone: no caution band and no load cap, which keep a joint's load under its
    // threshold by slowing the motion and bounding what the goals ask (against so low a
    // threshold the free-air motion would then finish slowly without an overload)
    params.caution_frac = 1.0;
    params.servo.stall_torque_nm = 0;
    auto sim = MakeSim();
    Outcome r = Manipulate(*sim, scenario::LegChoice::kAuto, params);
    ASSERT_TRUE(r.overload.has_value()) << "threshold " << params.overload_threshold[j]
                                        << " under the free-air peak " << peak;
    std::printf("[threshold %s = %.0f (free-air peak %.0f)] overload on %s, effort %.1f at "
                "t = %.3f s; back at stance %.1f mm\n",
                JointName(JointIndex(leg, j)).c_str(), params.overload_threshold[j], peak,
                JointName(r.overload->joint).c_str(), r.overload->effort, r.overload->time_s,
                1e3 * r.leg_to_stance_encoders_m);
    EXPECT_EQ(r.overload->joint, JointIndex(leg, j));
    EXPECT_EQ(r.overload->threshold, params.overload_threshold[j]);
    EXPECT_GE(std::abs(r.overload->effort), params.overload_threshold[j]);
    // the first motion cycle with any watched reading at or over its threshold is the event
    double first = -1;
    for (const auto& [t, e] : r.motion_readings) {
      for (int jj = 0; jj < kJointsPerLeg && first < 0; ++jj) {
        if (std::abs(e[JointIndex(leg, jj)]) >= params.overload_threshold[jj]) first = t;
      }
      if (first >= 0) break;
    }
    EXPECT_NEAR(r.overload->time_s, first, 1e-9);
    EXPECT_FALSE(r.any_shutdown);
    EXPECT_LT(r.leg_to_stance_encoders_m, 0.02);
    ++tested;
  }
  EXPECT_GE(tested, 2) << "joints that work enough in the motion to test";
}

// The monitor alone: absolute readings, a threshold per joint of a leg, only the watched legs.
TEST(ChooseLegs, TheObstaclesSideThenTheOtherFrontLegWhenOneIsOut) {
  auto behaviours = scenario::LoadBehaviours(test::Source("models/behaviours.yaml"));
  const auto& push = behaviours.at("push_aside");
  const int al = kLegAL, ar = kLegAR;
  legipulation::ObstacleView right = BoxView(-0.2), left = BoxView(-0.2);
  left.center_m.y() = 0.03;  // the box's centre left of the middle
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, push, right), std::vector<int>{al});
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, push, left), std::vector<int>{ar});
  PerLeg<bool> al_out{};
  al_out[al] = true;
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, push, right, al_out), std::vector<int>{ar});
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, push, left, al_out), std::vector<int>{ar});
  EXPECT_TRUE(legipulation::ChooseLegs(scenario::LegChoice::kAL, push, right, al_out).empty());
  EXPECT_TRUE(legipulation::ChooseLegs(scenario::LegChoice::kBoth, push, right, al_out).empty());
  PerLeg<bool> both_out = al_out;
  both_out[ar] = true;
  EXPECT_TRUE(legipulation::ChooseLegs(scenario::LegChoice::kAuto, push, right, both_out).empty());
  // legs: own_side (the walk's nudge_ahead) acts from the obstacle's own side, the other leg
  // when that one is out
  const auto& nudge = behaviours.at("nudge_ahead");
  ASSERT_TRUE(nudge.own_side);
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, nudge, right), std::vector<int>{ar});
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, nudge, left), std::vector<int>{al});
  EXPECT_EQ(legipulation::ChooseLegs(scenario::LegChoice::kAuto, nudge, left, al_out), std::vector<int>{ar});
}

TEST(OverloadMonitor, PerJointThresholdsOnWatchedLegsOnly) {
  legipulation::OverloadMonitor m({3200, 1000, 3200, 3200, 3200});
  JointArray e{};
  EXPECT_FALSE(m.Check(0.1, e, {kLegAL}));
  e[JointIndex(kLegAL, 1)] = -999;  // AL coxat, under its own threshold
  e[JointIndex(kLegAL, 0)] = 3199;  // AL coxa, under 3200
  EXPECT_FALSE(m.Check(0.2, e, {kLegAL}));
  e[JointIndex(kLegAL, 1)] = -1000;  // at the threshold counts
  auto ev = m.Check(0.3, e, {kLegAL});
  ASSERT_TRUE(ev);
  EXPECT_EQ(ev->joint, JointIndex(kLegAL, 1));
  EXPECT_EQ(ev->effort, -1000);
  EXPECT_EQ(ev->threshold, 1000);
  EXPECT_EQ(ev->time_s, 0.3);
  // the same reading on a leg that is not watched is ignored
  JointArray other{};
  other[JointIndex(kLegAR, 1)] = 5000;
  EXPECT_FALSE(m.Check(0.4, other, {kLegAL}));
  EXPECT_TRUE(m.Check(0.4, other, {kLegAR}));
}

}  // namespace
}  // namespace legi
