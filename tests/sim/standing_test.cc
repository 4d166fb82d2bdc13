// Standing: on six legs, and on five with a front leg lifted and the torso shifted away from it.
#include <gtest/gtest.h>

#include <cmath>

#include "legi/control/stance.h"
#include "legi/sim/world.h"
#include "test_util.h"

namespace legi::sim {
namespace {

struct Torso {
  double x, y, z, tilt_deg;
};

Torso TorsoOf(const Simulation& sim) {
  const mjtNum* p = sim.data()->qpos + sim.robot().root_qpos;
  double zz = 1 - 2 * (p[4] * p[4] + p[5] * p[5]);
  return {p[0], p[1], p[2], std::acos(std::min(1.0, zz)) * 180 / M_PI};
}

class Standing : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    scenario::Scenario s;
    s.file = "(test)";
    s.name = "stand";
    s.surface = GetParam();
    Rng rng(1);
    ModelFiles files = ModelFiles::Default();
    sim_ = std::make_unique<Simulation>(BuildWorld(s, files, rng),
                                        scenario::LoadServoConfig(files.servos));
    sim_->Reset(1);
    kin_ = kinematics::RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
    for (int k = 0; k < kJoints; ++k) stance_[k] = sim_->stance()[k];
  }

  // run for `seconds` with a 100 Hz controller that calls goals(t) -> joint goals
  template <typename F>
  void Run(double seconds, F goals) {
    int steps = static_cast<int>(std::lround(seconds / sim_->timestep()));
    for (int i = 0; i < steps; ++i) {
      if (i % 10 == 0) {
        sim_->servos().BusCycle();
        legi::JointArray g = goals(sim_->time());
        for (int k = 0; k < kJoints; ++k) sim_->servos().SetGoal(k, g[k]);
        for (int k = 0; k < kJoints; ++k) max_reading_[k] = std::max(max_reading_[k],
                                                                 std::abs(sim_->servos().reading(k)));
      }
      sim_->Step();
      ASSERT_FALSE(sim_->Diverged());
    }
  }

  std::unique_ptr<Simulation> sim_;
  kinematics::RobotKinematics kin_;
  legi::JointArray stance_{};
  JointArray max_reading_{};
};

TEST_P(Standing, SixLegsTenSeconds) {
  auto hold = [&](double) { return stance_; };
  Run(1.0, hold);  // settle from the keyframe
  Torso a = TorsoOf(*sim_);
  double max_tilt = 0;
  for (int s = 0; s < 10; ++s) {
    Run(1.0, hold);
    max_tilt = std::max(max_tilt, TorsoOf(*sim_).tilt_deg);
  }
  Torso b = TorsoOf(*sim_);
  EXPECT_LT(std::hypot(b.x - a.x, b.y - a.y), 0.005) << "torso drift (m)";
  EXPECT_LT(std::abs(b.z - a.z), 0.005) << "torso sinking (m)";
  EXPECT_LT(max_tilt, 1.0) << "tilt (deg)";
  EXPECT_FALSE(sim_->servos().any_shutdown());
  EXPECT_EQ(sim_->Warnings(), "");
  // the robot stands on its feet: every foot touches the floor, the torso does not
  int floor = mj_name2id(sim_->model(), mjOBJ_GEOM, "floor");
  int torso = mj_name2id(sim_->model(), mjOBJ_GEOM, "torso");
  int feet = 0;
  for (int c = 0; c < sim_->data()->ncon; ++c) {
    const mjContact& con = sim_->data()->contact[c];
    if (con.geom1 == torso || con.geom2 == torso) ADD_FAILURE() << "torso touches the floor";
    if (con.geom1 == floor || con.geom2 == floor) ++feet;
  }
  EXPECT_EQ(feet, 6);
}

TEST_P(Standing, FiveLegsWithAFrontLegLifted) {
  for (int lifted : {kLegAL, kLegAR}) {
    SCOPED_TRACE(lifted == kLegAL ? "AL lifted" : "AR lifted");
    SetUp();
    control::StanceController ctl(kin_, stance_);
    const auto tips = ctl.stance_tips();
    const Eigen::Vector2d shift = ctl.SupportShift(lifted);
    // the torso moves away from the lifted leg: behind it and to the other side
    EXPECT_LT(shift.x(), 0);
    EXPECT_LT(shift.y() * tips[lifted].y(), 0);
    // the lifted tip: 10 cm up and 3 cm towards its mount
    const Eigen::Vector3d mount = kin_.leg(lifted).mount().translation();
    Eigen::Vector3d lift(0, 0, 0.10);
    lift.head<2>() = 0.03 * (mount.head<2>() - tips[lifted].head<2>()).normalized();
    legi::JointArray last = stance_;
    auto goals = [&](double t) {
      double a = control::SmoothStep((t - 1.0) / 1.0);  // shift over 1 s
      double b = control::SmoothStep((t - 2.0) / 1.0);  // then lift over 1 s
      auto target = tips;
      target[lifted] = tips[lifted] + b * lift;
      last = ctl.Goals(a * shift, target, last);
      return last;
    };
    Run(4.0, goals);
    // the lifted tip is off the floor
    const mjtNum* tip = sim_->data()->site_xpos + 3 * sim_->robot().tip_site[lifted];
    EXPECT_GT(tip[2], 0.06);
    // hold: the drift over the second half is no larger than over the first (it does not grow)
    max_reading_.fill(0);
    Torso t0 = TorsoOf(*sim_);
    Run(5.0, goals);
    Torso t1 = TorsoOf(*sim_);
    Run(5.0, goals);
    Torso t2 = TorsoOf(*sim_);
    double d1 = std::hypot(t1.x - t0.x, t1.y - t0.y), d2 = std::hypot(t2.x - t1.x, t2.y - t1.y);
    EXPECT_LT(d1, 0.001) << "drift in the first 5 s (m)";
    EXPECT_LT(d2, 0.001) << "drift in the next 5 s (m)";
    EXPECT_LE(d2, d1 + 2e-4) << "drift grows with time";
    EXPECT_LT(t2.tilt_deg, 2.0);
    for (int k = 0; k < kJoints; ++k) {
      if (LegOf(k) == lifted) continue;
      EXPECT_LT(max_reading_[k], 2500) << "stance servo " << k;
    }
    EXPECT_FALSE(sim_->servos().any_shutdown());
  }
}

INSTANTIATE_TEST_SUITE_P(Surfaces, Standing, ::testing::Values("carpet", "concrete", "marble"));

}  // namespace
}  // namespace legi::sim
