// Tests of timed tip trajectories: limits, rest at the ends, pass-through, orientation.
#include "legi/trajectory/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "legi/trajectory/orientation.h"

namespace legi::trajectory {
namespace {

// the tarsus x axis pointing down: the tip normal to the ground
Eigen::Quaterniond Down() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
}

const Eigen::Vector3d kStart(0.28, -0.30, -0.20);  // metre: front right tip at stance

// a paper-like push: quadratic to the safe pose, cubic down beside the object and through it,
// then a quadratic back to the start (metre)
std::vector<Segment> PushSequence(bool paper_formula = false) {
  Segment to_safe;
  to_safe.name = "to_safe";
  to_safe.order = 2;
  to_safe.end = Eigen::Vector3d(0.30, -0.22, -0.06);
  to_safe.desired_points = {Eigen::Vector3d(0.30, -0.28, -0.10)};
  to_safe.desired_t = {0.5};
  to_safe.end_orientation = Down();
  to_safe.paper_formula = paper_formula;
  Segment push;
  push.name = "push";
  push.order = 3;
  push.end = Eigen::Vector3d(0.34, 0.12, -0.12);
  push.desired_points = {Eigen::Vector3d(0.38, -0.24, -0.17), Eigen::Vector3d(0.38, 0.0, -0.17)};
  push.desired_t = {1.0 / 3, 2.0 / 3};
  push.end_orientation = Down();
  push.paper_formula = paper_formula;
  Segment back;
  back.name = "back";
  back.order = 2;
  back.end = kStart;
  back.desired_points = {Eigen::Vector3d(0.30, -0.10, -0.08)};
  back.desired_t = {0.5};
  back.end_orientation = Down();
  return {to_safe, push, back};
}

struct Extremes {
  double speed = 0, accel = 0, fd_speed = 0, fd_accel = 0, velocity_mismatch = 0;
  double angular_speed = 0, angular_accel = 0;
};

// samples every dt: analytic values and finite differences of the positions and orientations
Extremes Scan(const Trajectory& traj, double dt) {
  Extremes e;
  const int n = static_cast<int>(traj.duration() / dt);
  std::vector<TipSample> s;
  for (int k = 0; k <= n; ++k) s.push_back(traj.Sample(k * dt));
  for (int k = 0; k <= n; ++k) {
    e.speed = std::max(e.speed, s[k].velocity.norm());
    e.accel = std::max(e.accel, s[k].acceleration.norm());
    e.angular_speed = std::max(e.angular_speed, s[k].angular_velocity.norm());
    EXPECT_NEAR(s[k].orientation.norm(), 1.0, 1e-12);
    if (k == 0 || k == n) continue;
    Eigen::Vector3d v = (s[k + 1].position - s[k - 1].position) / (2 * dt);
    Eigen::Vector3d a = (s[k + 1].position - 2 * s[k].position + s[k - 1].position) / (dt * dt);
    e.fd_speed = std::max(e.fd_speed, v.norm());
    e.fd_accel = std::max(e.fd_accel, a.norm());
    e.velocity_mismatch = std::max(e.velocity_mismatch, (v - s[k].velocity).norm());
    Eigen::Vector3d dw = (s[k + 1].angular_velocity - s[k - 1].angular_velocity) / (2 * dt);
    e.angular_accel = std::max(e.angular_accel, dw.norm());
  }
  return e;
}

class TrajectoryLimitsTest : public testing::TestWithParam<MotionLimits> {};

TEST_P(TrajectoryLimitsTest, SpeedAndAccelerationStayWithinBounds) {
  const MotionLimits lim = GetParam();
  Trajectory traj = Trajectory::Build(kStart, Down(), PushSequence(), lim);
  ASSERT_TRUE(std::isfinite(traj.duration()));
  ASSERT_GT(traj.duration(), 0.0);
  Extremes e = Scan(traj, 1e-3);
  std::printf("v_max %.2f a_max %.2f: duration %.3f s, speed %.4f (fd %.4f) m/s, accel %.4f "
              "(fd %.4f) m/s^2, velocity mismatch %.2e m/s\n",
              lim.v_max_mps, lim.a_max_mps2, traj.duration(), e.speed, e.fd_speed, e.accel,
              e.fd_accel, e.velocity_mismatch);
  EXPECT_LE(e.speed, lim.v_max_mps * (1 + 1e-9));
  EXPECT_LE(e.fd_speed, lim.v_max_mps * (1 + 1e-3));
  EXPECT_LE(e.accel, lim.a_max_mps2 * 1.01);
  EXPECT_LE(e.fd_accel, lim.a_max_mps2 * 1.02);
  // the reported velocity is the derivative of the reported position
  EXPECT_LT(e.velocity_mismatch, 0.01 * lim.v_max_mps + lim.a_max_mps2 * 1e-3);
  // not needlessly slow: the cruise reaches a good part of v_max on this ~0.8 m path
  EXPECT_GT(e.speed, 0.5 * std::min(lim.v_max_mps, std::sqrt(lim.a_max_mps2 * 0.1)));
}

INSTANTIATE_TEST_SUITE_P(Limits, TrajectoryLimitsTest,
                         testing::Values(MotionLimits{0.2, 1.0, 1.5, 6.0},
                                         MotionLimits{0.05, 0.2, 1.5, 6.0},
                                         MotionLimits{0.5, 4.0, 1.5, 6.0},
                                         MotionLimits{1.0, 0.5, 1.5, 6.0}),
                         [](const testing::TestParamInfo<MotionLimits>& info) {
                           const MotionLimits& l = info.param;
                           return "v" + std::to_string(int(l.v_max_mps * 100)) + "cmps_a" +
                                  std::to_string(int(l.a_max_mps2 * 100)) + "cmps2";
                         });

TEST(TrajectoryTest, StartsAndEndsAtRestAndMeetsEverySegmentEnd) {
  Trajectory traj = Trajectory::Build(kStart, Down(), PushSequence());
  ASSERT_EQ(traj.segments().size(), 3u);
  TipSample first = traj.Sample(0), last = traj.Sample(traj.duration());
  EXPECT_LT((first.position - kStart).norm(), 1e-12);
  EXPECT_LT((last.position - kStart).norm(), 1e-12);
  EXPECT_LT(first.velocity.norm(), 1e-12);
  EXPECT_LT(last.velocity.norm(), 1e-12);
  EXPECT_EQ(first.segment, 0);
  EXPECT_EQ(last.segment, 2);
  // at rest at every segment end (and just after it starts), which is where it should be
  std::vector<Segment> seq = PushSequence();
  double clock = 0;
  for (size_t i = 0; i < seq.size(); ++i) {
    const PlannedSegment& p = traj.segments()[i];
    EXPECT_NEAR(p.start_s, clock, 1e-12);
    clock += p.duration_s;
    EXPECT_GT(p.duration_s, 0.0);
    EXPECT_GT(p.length_m, 0.0);
    TipSample end = traj.Sample(clock);
    EXPECT_LT((end.position - seq[i].end).norm(), 1e-9) << p.name;
    EXPECT_LT(end.velocity.norm(), 1e-9) << p.name;
    TipSample near_end = traj.Sample(clock - 1e-4);
    EXPECT_LT(near_end.velocity.norm(), 1e-3) << p.name;
  }
  EXPECT_NEAR(clock, traj.duration(), 1e-12);
  // out of range times clamp to the ends
  EXPECT_LT((traj.Sample(-1).position - kStart).norm(), 1e-12);
  EXPECT_LT((traj.Sample(traj.duration() + 1).position - kStart).norm(), 1e-12);
}

TEST(TrajectoryTest, PassesThroughEveryDesiredPoint) {
  Trajectory traj = Trajectory::Build(kStart, Down(), PushSequence());
  EXPECT_LT(traj.max_residual_m(), 1e-12);
  // the sampled tip comes within 1 mm of each desired point (samples every millisecond)
  for (const Segment& seg : PushSequence()) {
    for (const Eigen::Vector3d& d : seg.desired_points) {
      double nearest = 1e9;
      for (double t = 0; t <= traj.duration(); t += 1e-3) {
        nearest = std::min(nearest, (traj.Sample(t).position - d).norm());
      }
      EXPECT_LT(nearest, 1e-3) << seg.name;
    }
  }
}

TEST(TrajectoryTest, PaperFormulaSegmentsReportTheirResidual) {
  Trajectory paper = Trajectory::Build(kStart, Down(), PushSequence(true));
  const PlannedSegment& push = paper.segments()[1];
  std::printf("paper formula: push segment residual %.4f m (general fit %.1e m)\n",
              push.residual_m, Trajectory::Build(kStart, Down(), PushSequence()).max_residual_m());
  EXPECT_LT(paper.segments()[0].residual_m, 1e-12);  // eq. 3 is exact
  EXPECT_GT(push.residual_m, 1e-4);                   // eqs. 4, 5 are not
  EXPECT_EQ(paper.max_residual_m(), push.residual_m);
  Segment bad = PushSequence(true)[1];
  bad.desired_points.pop_back();
  bad.desired_t.pop_back();
  EXPECT_THROW(Trajectory::Build(kStart, Down(), {bad}), std::invalid_argument);
}

TEST(TrajectoryTest, TipStaysNormalToTheGroundThroughout) {
  Trajectory traj = Trajectory::Build(kStart, Down(), PushSequence());
  for (double t = 0; t <= traj.duration(); t += 5e-3) {
    TipSample s = traj.Sample(t);
    EXPECT_LT(s.orientation.angularDistance(Down()), 1e-9);
    EXPECT_LT((s.orientation * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitZ()).norm(), 1e-9);
    EXPECT_EQ(s.angular_velocity.norm(), 0.0);
  }
}

TEST(TrajectoryTest, OrientationSlerpsToEachSegmentsEndWithinItsLimits) {
  MotionLimits lim;
  lim.w_max_radps = 0.5;
  lim.alpha_max_radps2 = 1.0;
  std::vector<Segment> seq = PushSequence();
  const Eigen::Quaterniond turned =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ())) * Down();
  seq[1].end_orientation = turned;
  Trajectory traj = Trajectory::Build(kStart, Down(), seq, lim);
  const PlannedSegment& push = traj.segments()[1];
  EXPECT_LT(traj.Sample(push.start_s).orientation.angularDistance(Down()), 1e-9);
  EXPECT_LT(traj.Sample(push.start_s + push.duration_s).orientation.angularDistance(turned),
            1e-9);
  EXPECT_LT(traj.Sample(traj.duration()).orientation.angularDistance(Down()), 1e-9);
  Extremes e = Scan(traj, 1e-3);
  EXPECT_LE(e.angular_speed, lim.w_max_radps * (1 + 1e-9));
  EXPECT_LE(e.angular_accel, lim.alpha_max_radps2 * 1.02);
  EXPECT_GT(e.angular_speed, 0.0);
  // the angular velocity is the derivative of the orientation
  for (double t = push.start_s + 0.1; t < push.start_s + push.duration_s - 0.1; t += 0.1) {
    const double h = 1e-5;
    Eigen::Quaterniond q0 = traj.Sample(t - h).orientation, q1 = traj.Sample(t + h).orientation;
    Eigen::AngleAxisd d(q1 * q0.conjugate());
    Eigen::Vector3d w = d.axis() * d.angle() / (2 * h);
    EXPECT_LT((w - traj.Sample(t).angular_velocity).norm(), 1e-4);
  }
}

TEST(TrajectoryTest, SegmentThatOnlyTurnsTheTip) {
  MotionLimits lim;
  Segment turn;
  turn.name = "turn";
  turn.order = 1;
  turn.end = kStart;
  turn.end_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  Trajectory traj = Trajectory::Build(kStart, Eigen::Quaterniond::Identity(), {turn}, lim);
  // a trapezoid in angle: at least angle / w_max, and within the angular limits
  EXPECT_GE(traj.duration(), 1.0 / lim.w_max_radps);
  Extremes e = Scan(traj, 1e-3);
  EXPECT_LE(e.angular_speed, lim.w_max_radps * (1 + 1e-9));
  EXPECT_LE(e.angular_accel, lim.alpha_max_radps2 * 1.02);
  for (double t = 0; t <= traj.duration(); t += 0.05) {
    EXPECT_LT((traj.Sample(t).position - kStart).norm(), 1e-15);
  }
  EXPECT_LT(traj.Sample(traj.duration()).orientation.angularDistance(turn.end_orientation), 1e-9);
  // nothing to do at all: zero duration
  turn.end_orientation = Eigen::Quaterniond::Identity();
  Trajectory still = Trajectory::Build(kStart, Eigen::Quaterniond::Identity(), {turn}, lim);
  EXPECT_EQ(still.duration(), 0.0);
  EXPECT_LT((still.Sample(0).position - kStart).norm(), 1e-15);
}

TEST(TrajectoryTest, DeterministicAndRejectsBadInput) {
  Trajectory a = Trajectory::Build(kStart, Down(), PushSequence());
  Trajectory b = Trajectory::Build(kStart, Down(), PushSequence());
  EXPECT_EQ(a.duration(), b.duration());
  for (double t = 0; t < a.duration(); t += 0.037) {
    EXPECT_EQ(a.Sample(t).position, b.Sample(t).position);
  }
  MotionLimits bad;
  bad.a_max_mps2 = 0;
  EXPECT_THROW(Trajectory::Build(kStart, Down(), PushSequence(), bad), std::invalid_argument);
  std::vector<Segment> seq = PushSequence();
  seq[0].order = 0;
  EXPECT_THROW(Trajectory::Build(kStart, Down(), seq), std::invalid_argument);
  // an empty trajectory stays where it is
  Trajectory empty = Trajectory::Build(kStart, Down(), {});
  EXPECT_EQ(empty.duration(), 0.0);
}

}  // namespace
}  // namespace legi::trajectory
