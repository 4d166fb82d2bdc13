// Tests of the URDF leg chains: loading, Jacobians, and IK over the workspace.
#include "legi/kinematics/leg_chain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ik_seed.h"
#include "legi/common/error.h"
#include "test_util.h"

namespace legi::kinematics {
namespace {

const RobotKinematics& Weaver() {
  static const RobotKinematics kin =
      RobotKinematics::FromUrdf(test::Source("models/weaver/weaver.urdf"));
  return kin;
}

// the stance configuration of leg i (models/weaver/weaver.xml keyframe "stance")
LegVector StanceSeed(int leg) {
  const double coxat[6] = {-0.636508, 0, 0.636508, -0.636508, 0, 0.636508};
  LegVector q;
  if (leg == 1 || leg == 4) {
    q << 0, 0, 0.75182, -1.91942, -0.403196;
  } else {
    q << 0, coxat[leg], 0.778886, -1.99955, -0.350128;
  }
  return q;
}

// uniform within the limits, `margin` (radian, per joint) inside them
LegVector RandomConfig(const LegChain& chain, std::mt19937& rng,
                       const LegVector& margin = LegVector::Zero()) {
  LegVector q;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    q[i] = std::uniform_real_distribution<double>(chain.joints()[i].lower + margin[i],
                                                  chain.joints()[i].upper - margin[i])(rng);
  }
  return q;
}

bool WithinLimits(const LegChain& chain, const LegVector& q) {
  return (q.array() >= chain.Lower().array()).all() && (q.array() <= chain.Upper().array()).all();
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(LegChainTest, LoadsSixLegsOfFiveJointsInOrder) {
  const RobotKinematics& kin = Weaver();
  const char* legs[6] = {"AR", "BR", "CR", "CL", "BL", "AL"};
  const char* joints[5] = {"coxa", "coxat", "femur", "tibia", "tarsus"};
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    EXPECT_EQ(chain.leg(), legs[l]);
    EXPECT_EQ(LegIndex(legs[l]), l);
    ASSERT_EQ(chain.joints().size(), 5u);
    for (int j = 0; j < kJointsPerLeg; ++j) {
      EXPECT_EQ(chain.joints()[j].name, std::string(legs[l]) + "_" + joints[j] + "_joint");
      EXPECT_EQ(chain.joints()[j].name, JointName(JointIndex(l, j)));
      EXPECT_EQ(JointTypeIndex(joints[j]), j);
      EXPECT_LT(chain.joints()[j].lower, chain.joints()[j].upper);
      EXPECT_NEAR(chain.joints()[j].axis.norm(), 1.0, 1e-12);
    }
  }
  EXPECT_EQ(LegIndex("XX"), -1);
  EXPECT_EQ(JointTypeIndex("knee"), -1);
  EXPECT_GT(kin.total_mass_kg(), 0.0);
}

TEST(LegChainTest, MissingUrdfThrowsInputErrorNamingTheFile) {
  try {
    RobotKinematics::FromUrdf("/nonexistent/robot.urdf");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

TEST(LegChainTest, StanceTipsAreBelowTheBodyAndMirrored) {
  const RobotKinematics& kin = Weaver();
  // right legs (AR BR CR) mirror left legs (AL BL CL) in y
  for (int r = 0; r < 3; ++r) {
    int l = 5 - r;
    Eigen::Vector3d tr = kin.leg(r).TipPose(StanceSeed(r)).translation();
    Eigen::Vector3d tl = kin.leg(l).TipPose(StanceSeed(l)).translation();
    EXPECT_LT(tr.z(), -0.1) << kin.leg(r).leg();
    EXPECT_NEAR(tr.x(), tl.x(), 1e-6);
    EXPECT_NEAR(tr.y(), -tl.y(), 1e-6);
    EXPECT_NEAR(tr.z(), tl.z(), 1e-6);
  }
}

TEST(LegChainTest, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(7);
  const double h = 1e-6;  // radian
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    for (int sample = 0; sample < 50; ++sample) {
      LegVector q = RandomConfig(chain, rng);
      Eigen::Matrix<double, 6, kJointsPerLeg> jac = chain.Jacobian(q);
      for (int i = 0; i < kJointsPerLeg; ++i) {
        LegVector qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        Eigen::Isometry3d tp = chain.TipPose(qp), tm = chain.TipPose(qm);
        Eigen::Vector3d dp = (tp.translation() - tm.translation()) / (2 * h);
        // angular velocity from the rotation difference
        Eigen::AngleAxisd aa(tp.linear() * tm.linear().transpose());
        Eigen::Vector3d w = aa.axis() * aa.angle() / (2 * h);
        EXPECT_LT((jac.block<3, 1>(0, i) - dp).norm(), 1e-7) << chain.leg() << " joint " << i;
        EXPECT_LT((jac.block<3, 1>(3, i) - w).norm(), 1e-7) << chain.leg() << " joint " << i;
      }
    }
  }
}

TEST(LegIkTest, ClosedFormSolutionsReachThePoseAndIncludeTheOneItCameFrom) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(13);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    for (int sample = 0; sample < 200; ++sample) {
      LegVector q = RandomConfig(chain, rng);
      Eigen::Isometry3d tip = chain.TipPose(q);
      const Eigen::Vector3d dir = tip.linear().col(0);
      std::array<LegVector, 8> solutions;
      int n = internal::AnalyticIkSolutions(chain, tip.translation(), dir, &solutions);
      ASSERT_GE(n, 1) << chain.leg() << " " << q.transpose();
      double nearest = HUGE_VAL;
      for (int k = 0; k < n; ++k) {
        Eigen::Isometry3d got = chain.TipPose(solutions[k]);
        EXPECT_LT((got.translation() - tip.translation()).norm(), 1e-9);
        EXPECT_LT(AngleBetween(got.linear().col(0), dir), 1e-7);
        EXPECT_LE(solutions[k].cwiseAbs().maxCoeff(), M_PI);
        nearest = std::min(nearest, (solutions[k] - q).cwiseAbs().maxCoeff());
      }
      EXPECT_LT(nearest, 1e-6) << chain.leg() << " " << q.transpose();
    }
  }
}

TEST(LegIkTest, NearbyTargetsGetTheSolutionNearTheSeed) {
  // as the controller asks: tip down, a centimetre from where the stance leg's tip is
  const RobotKinematics& kin = Weaver();
  const Eigen::Vector3d down(0, 0, -1);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    const Eigen::Vector3d tip = chain.TipPose(StanceSeed(l)).translation();
    for (int k = 0; k < 6; ++k) {
      Eigen::Vector3d offset = Eigen::Vector3d::Zero();
      offset[k / 2] = k % 2 ? -0.01 : 0.01;
      IkResult r = SolveIk(chain, tip + offset, &down, StanceSeed(l));
      EXPECT_TRUE(r.converged) << chain.leg() << " k " << k;
      EXPECT_LT((r.q - StanceSeed(l)).cwiseAbs().maxCoeff(), 0.15) << chain.leg() << " k " << k;
    }
  }
}

// random configurations within limits -> FK -> targets, solved from the stance seed
void CheckReachable(bool with_direction, const IkOptions& options = IkOptions()) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(with_direction ? 11 : 12);
  const int kSamples = 2000;
  int good = 0, converged = 0;
  double worst = 0;
  for (int sample = 0; sample < kSamples; ++sample) {
    int l = sample % 6;
    const LegChain& chain = kin.leg(l);
    LegVector q = RandomConfig(chain, rng);
    Eigen::Isometry3d tip = chain.TipPose(q);
    Eigen::Vector3d pos = tip.translation();
    Eigen::Vector3d dir = tip.linear().col(0);
    IkResult r = SolveIk(chain, pos, with_direction ? &dir : nullptr, StanceSeed(l), options);
    // always within limits, finite, and the reported error is the achieved error
    ASSERT_TRUE(WithinLimits(chain, r.q)) << r.q.transpose();
    ASSERT_TRUE(r.q.allFinite());
    Eigen::Isometry3d got = chain.TipPose(r.q);
    EXPECT_NEAR(r.position_error_m, (got.translation() - pos).norm(), 1e-9);
    if (with_direction) {
      EXPECT_NEAR(r.direction_error_rad, AngleBetween(got.linear().col(0), dir), 1e-6);
    }
    if (r.position_error_m < 1e-3) ++good;
    if (r.converged) ++converged;
    worst = std::max(worst, r.position_error_m);
  }
  double rate = double(good) / kSamples;
  testing::Test::RecordProperty("under_1mm_rate", std::to_string(rate));
  std::printf("%s%s: under 1 mm %d/%d (%.2f%%), converged %d, worst %.4f m\n",
              with_direction ? "position+direction" : "position",
              options.analytic_seed ? "" : " (no closed form)", good, kSamples, 100 * rate,
              converged, worst);
  EXPECT_GE(rate, 0.99);
}

TEST(LegIkTest, ConvergesToReachablePositionsAcrossTheWorkspace) { CheckReachable(false); }

TEST(LegIkTest, ConvergesToReachablePosesWithTarsusDirection) { CheckReachable(true); }

// the descents alone (what SolveIk falls back on when no closed-form solution converges)
IkOptions WithoutClosedForm() {
  IkOptions o;
  o.analytic_seed = false;
  return o;
}

TEST(LegIkTest, DescentsAloneConvergeToReachablePositions) {
  CheckReachable(false, WithoutClosedForm());
}

TEST(LegIkTest, DescentsAloneConvergeToReachablePosesWithTarsusDirection) {
  CheckReachable(true, WithoutClosedForm());
}

TEST(LegIkTest, TargetAtTheSeedIsSolvedImmediately) {
  const RobotKinematics& kin = Weaver();
  for (int l = 0; l < kLegs; ++l) {
    Eigen::Vector3d pos = kin.leg(l).TipPose(StanceSeed(l)).translation();
    IkResult r = SolveIk(kin.leg(l), pos, nullptr, StanceSeed(l));
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_LT((r.q - StanceSeed(l)).norm(), 1e-12);
  }
}

TEST(LegIkTest, SeedOutsideTheLimitsStillEndsWithinThem) {
  const RobotKinematics& kin = Weaver();
  const LegChain& chain = kin.leg(0);
  LegVector seed = LegVector::Constant(10.0);
  Eigen::Vector3d pos = chain.TipPose(StanceSeed(0)).translation();
  IkResult r = SolveIk(chain, pos, nullptr, seed);
  EXPECT_TRUE(WithinLimits(chain, r.q));
  EXPECT_LT(r.position_error_m, 1e-3);
}

TEST(LegIkTest, UnreachableTargetsDegradeGracefully) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(5);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    // an upper bound on the reach from the first joint: the sum of the link offsets
    Eigen::Vector3d base = chain.Frames(LegVector::Zero()).joint[0].translation();
    double reach = 0;
    LegFrames f0 = chain.Frames(LegVector::Zero());
    for (int i = 1; i < kJointsPerLeg; ++i) {
      reach += (f0.joint[i].translation() - f0.joint[i - 1].translation()).norm();
    }
    reach += (f0.tip.translation() - f0.joint[kJointsPerLeg - 1].translation()).norm();
    // many random configurations: the best of them is a bound on the closest approach
    std::vector<Eigen::Vector3d> tips;
    for (int k = 0; k < 20000; ++k) {
      tips.push_back(chain.TipPose(RandomConfig(chain, rng)).translation());
    }
    // targets 2 m away, around the leg's outward direction (the stance tip's direction)
    Eigen::Vector3d out = chain.TipPose(StanceSeed(l)).translation() - base;
    out.z() = 0;
    out.normalize();
    for (int k = 0; k < 20; ++k) {
      double yaw = std::uniform_real_distribution<double>(-0.7, 0.7)(rng);
      double pitch = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
      Eigen::Vector3d d = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * out;
      d = (d + std::tan(pitch) * Eigen::Vector3d::UnitZ()).normalized();
      Eigen::Vector3d target = base + 2.0 * d;
      double sampled_best = 1e9;
      for (const Eigen::Vector3d& t : tips) {
        sampled_best = std::min(sampled_best, (t - target).norm());
      }
      const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d* dirs[2] = {nullptr, &down};
      for (const Eigen::Vector3d* dir : dirs) {
        IkResult r;
        EXPECT_NO_THROW(r = SolveIk(chain, target, dir, StanceSeed(l)));
        EXPECT_TRUE(r.q.allFinite());
        EXPECT_TRUE(WithinLimits(chain, r.q));
        EXPECT_FALSE(r.converged);
        Eigen::Vector3d tip = chain.TipPose(r.q).translation();
        EXPECT_NEAR(r.position_error_m, (tip - target).norm(), 1e-9);
        // no closer than the reach allows, and at least as close as random search gets
        EXPECT_GE(r.position_error_m, 2.0 - reach - 1e-9);
        EXPECT_LE(r.position_error_m, sampled_best + 1e-4) << chain.leg() << " k " << k;
        // the leg stretches towards the target
        EXPECT_LT(AngleBetween(tip - base, target - base), 0.15) << chain.leg() << " k " << k;
      }
    }
  }
}

TEST(LegIkTest, DeterministicForTheSameInput) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(3);
  const LegChain& chain = kin.leg(5);
  Eigen::Vector3d pos = chain.TipPose(RandomConfig(chain, rng)).translation();
  IkResult a = SolveIk(chain, pos, nullptr, StanceSeed(5));
  IkResult b = SolveIk(chain, pos, nullptr, StanceSeed(5));
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.iterations, b.iterations);
}

// A configuration inside the tracking IK's margins (0.01 rad, the tibia 0.05 rad), so that its
// tip is a target the tracker may hold exactly.
LegVector RandomTrackableConfig(const LegChain& chain, std::mt19937& rng) {
  LegVector margin = LegVector::Constant(0.02);
  margin[3] = 0.06;  // tibia
  return RandomConfig(chain, rng, margin);
}

// The tracking IK (no direct test before): from a configuration near a pose it reaches that
// pose, tip and tarsus direction, within its iterations.
TEST(TrackIkTest, ReachesANearbyPoseTipAndTarsus) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(12);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    for (int k = 0; k < 100; ++k) {
      // two configurations close to each other: the tracker goes from one pose to the other's
      LegVector a = RandomTrackableConfig(chain, rng);
      LegVector b = a;
      for (int i = 0; i < kJointsPerLeg; ++i) {
        b[i] += std::uniform_real_distribution<double>(-0.02, 0.02)(rng);
      }
      b = chain.Clamp(b);
      Eigen::Isometry3d pose = chain.TipPose(b);
      Eigen::Vector3d dir = pose.linear().col(0);
      IkResult r = TrackIk(chain, pose.translation(), &dir, a, 20);
      EXPECT_LT(r.position_error_m, 1e-3) << "leg " << l << ", sample " << k;
      EXPECT_LT(r.direction_error_rad, 0.02) << "leg " << l << ", sample " << k;
    }
  }
}

// The position task has strict priority: asked for a tarsus direction it cannot also have at
// the target, from a configuration already on the target, the tracker keeps the tip there
// (within its 0.2 mm slack) and turns the tarsus only as far as that allows. The tracker
// before the backtracked direction step moved the tip off by up to 0.24 m here.
TEST(TrackIkTest, AnUnreachableDirectionNeverPullsTheTipOffItsTarget) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(31);
  int improved = 0, samples = 0;
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    for (int k = 0; k < 100; ++k) {
      LegVector a = RandomTrackableConfig(chain, rng);
      const Eigen::Isometry3d pose = chain.TipPose(a);
      // a direction far from the tarsus's present one (up to the opposite)
      Eigen::Vector3d dir = Eigen::Vector3d::Random().normalized();
      LegVector q = a;
      double first_direction_error = -1;
      // a second of tracking at 100 Hz towards the same target
      for (int tick = 0; tick < 100; ++tick) {
        IkResult r = TrackIk(chain, pose.translation(), &dir, q);
        ASSERT_LT(r.position_error_m, 3e-4) << "leg " << l << ", sample " << k << ", tick " << tick;
        if (first_direction_error < 0) first_direction_error = r.direction_error_rad;
        q = r.q;
      }
      IkResult last = TrackIk(chain, pose.translation(), &dir, q);
      ++samples;
      if (last.direction_error_rad < first_direction_error - 0.01) ++improved;
    }
  }
  // the direction task still works where the self-motion allows it
  EXPECT_GT(improved, samples / 4) << improved << " of " << samples;
}

// The posture task pulls the leg along what the tip leaves free (here no direction is asked
// for: a two-dimensional self-motion) towards the reference, and the tip stays on its target.
TEST(TrackIkTest, ThePostureMovesTheLegTowardsItsReferenceAndKeepsTheTip) {
  const RobotKinematics& kin = Weaver();
  std::mt19937 rng(32);
  for (int l = 0; l < kLegs; ++l) {
    const LegChain& chain = kin.leg(l);
    for (int k = 0; k < 20; ++k) {
      LegVector a = RandomTrackableConfig(chain, rng);
      LegVector ref = a;
      for (int i = 0; i < kJointsPerLeg; ++i) {
        ref[i] += std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
      }
      ref = chain.Clamp(ref);
      const Eigen::Vector3d target = chain.TipPose(a).translation();
      Posture posture;
      posture.q = ref;
      LegVector q = a, free = a;
      for (int tick = 0; tick < 200; ++tick) {
        IkResult r = TrackIk(chain, target, nullptr, q, 8, 0.02, &posture);
        ASSERT_LT(r.position_error_m, 3e-4) << "leg " << l << ", sample " << k;
        q = r.q;
        free = TrackIk(chain, target, nullptr, free).q;
      }
      EXPECT_LT((q - ref).norm(), (a - ref).norm() - 1e-3) << "leg " << l << ", sample " << k;
      EXPECT_LT((free - a).norm(), 1e-6) << "without the posture nothing moves the leg";
    }
  }
}

}  // namespace
}  // namespace legi::kinematics
