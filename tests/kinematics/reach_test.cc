// Tests of NearestReachable: the closest point of a leg's workspace, within joint margins.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "legi/kinematics/leg_chain.h"
#include "test_util.h"

namespace legi::kinematics {
namespace {

const RobotKinematics& Weaver() {
  static const RobotKinematics kin =
      RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
  return kin;
}

// a random configuration at least margin inside the limits
LegVector RandomConfig(const LegChain& chain, double margin, std::mt19937& rng) {
  LegVector q;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    q[i] = std::uniform_real_distribution<double>(chain.joints()[i].lower + margin,
                                                  chain.joints()[i].upper - margin)(rng);
  }
  return q;
}

bool WithinMargin(const LegChain& chain, const LegVector& q, double margin) {
  return (q.array() >= chain.Lower().array() + margin - 1e-12).all() &&
         (q.array() <= chain.Upper().array() - margin + 1e-12).all();
}

// the coxat joint: the leg turns about it, targets are spread around it
Eigen::Vector3d Hip(const LegChain& chain) {
  return chain.Frames(LegVector::Zero()).joint[1].translation();
}

TEST(NearestReachableTest, ReachablePointsAreTheirOwnAnswer) {
  const ReachOptions options;
  std::mt19937 rng(21);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = Weaver().leg(l);
    for (int k = 0; k < 50; ++k) {
      Eigen::Vector3d target =
          chain.TipPose(RandomConfig(chain, options.limit_margin_rad, rng)).translation();
      ReachResult r = NearestReachable(chain, target, nullptr, options);
      EXPECT_TRUE(r.reachable) << chain.leg() << " k " << k;
      EXPECT_LT((r.point - target).norm(), 1e-3);
      EXPECT_LT(r.distance_m, options.tolerance_m);
      EXPECT_LT((chain.TipPose(r.q).translation() - target).norm(), options.tolerance_m);
      EXPECT_TRUE(WithinMargin(chain, r.q, options.limit_margin_rad)) << r.q.transpose();
    }
  }
}

TEST(NearestReachableTest, PointsTheTipDownWhereItCan) {
  // a few centimetres below and around each leg's mount, where a standing leg's tip goes
  const Eigen::Vector3d down(0, 0, -1);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = Weaver().leg(l);
    Eigen::Vector3d out = chain.mount().linear().col(0);
    for (double z : {-0.20, -0.15, -0.10}) {
      Eigen::Vector3d target = chain.mount().translation() + 0.25 * out;
      target.z() = z;
      ReachResult r = NearestReachable(chain, target, &down);
      ASSERT_TRUE(r.reachable) << chain.leg() << " z " << z;
      EXPECT_TRUE(r.direction_reached) << chain.leg() << " z " << z;
      Eigen::Isometry3d tip = chain.TipPose(r.q);
      EXPECT_LT((tip.translation() - target).norm(), 1e-4);
      EXPECT_GT(tip.linear().col(0).dot(down), std::cos(1e-3));
    }
  }
}

TEST(NearestReachableTest, UnreachablePointsLandOnTheClosestPointOfTheBoundary) {
  const ReachOptions options;
  std::mt19937 rng(22);
  int unreachable = 0;
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = Weaver().leg(l);
    // many random configurations within the margins: none may get closer than the answer
    std::vector<Eigen::Vector3d> tips;
    for (int k = 0; k < 20000; ++k) {
      tips.push_back(chain.TipPose(RandomConfig(chain, options.limit_margin_rad, rng)).translation());
    }
    // targets in a ball around the hip, most of them out of reach
    for (int k = 0; k < kJoints; ++k) {
      Eigen::Vector3d u;
      do {
        for (int i = 0; i < 3; ++i) u[i] = std::uniform_real_distribution<double>(-1, 1)(rng);
      } while (u.norm() > 1);
      const Eigen::Vector3d target = Hip(chain) + 0.7 * u;
      ReachResult r = NearestReachable(chain, target, nullptr, options);
      if (r.reachable) continue;
      ++unreachable;
      double sampled_best = HUGE_VAL;
      for (const Eigen::Vector3d& t : tips) sampled_best = std::min(sampled_best, (t - target).norm());
      EXPECT_LE(r.distance_m, sampled_best + 1e-9) << chain.leg() << " k " << k;
      EXPECT_NEAR(r.distance_m, (r.point - target).norm(), 1e-9);
      EXPECT_LT((chain.TipPose(r.q).translation() - r.point).norm(), 1e-12);
      EXPECT_TRUE(WithinMargin(chain, r.q, options.limit_margin_rad)) << r.q.transpose();

      // on the boundary: the point is reachable, and every point between it and the target
      // has it as its closest point too (5 mm out: 5 mm away)
      EXPECT_TRUE(NearestReachable(chain, r.point, nullptr, options).reachable);
      const Eigen::Vector3d out = r.point + 0.005 * (target - r.point) / r.distance_m;
      ReachResult o = NearestReachable(chain, out, nullptr, options);
      EXPECT_FALSE(o.reachable);
      EXPECT_NEAR(o.distance_m, 0.005, 1e-5) << chain.leg() << " k " << k;
      EXPECT_LT((o.point - r.point).norm(), 1e-3) << chain.leg() << " k " << k;
    }
  }
  EXPECT_GT(unreachable, 60);  // the ball reaches well outside the workspace
}

TEST(NearestReachableTest, DeterministicAndFarTargetsStretchTheLegTowardsThem) {
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = Weaver().leg(l);
    const Eigen::Vector3d hip = Hip(chain);
    const Eigen::Vector3d towards = (chain.mount().linear().col(0) - 0.3 * Eigen::Vector3d::UnitZ())
                                        .normalized();
    const Eigen::Vector3d target = hip + 2.0 * towards;
    ReachResult a = NearestReachable(chain, target, nullptr);
    ReachResult b = NearestReachable(chain, target, nullptr);
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.point, b.point);
    EXPECT_FALSE(a.reachable);
    ASSERT_TRUE(a.q.allFinite());
    // close to the full length of the leg out from the hip, along the target's direction
    const Eigen::Vector3d reach = a.point - hip;
    EXPECT_LT(std::acos(std::clamp(reach.normalized().dot(towards), -1.0, 1.0)), 0.05)
        << chain.leg();
    EXPECT_GT(reach.norm(), 0.4) << chain.leg();
  }
}

}  // namespace
}  // namespace legi::kinematics
