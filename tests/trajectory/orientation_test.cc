// Tests of Slerp between tip orientations.
#include "legi/trajectory/orientation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace legi::trajectory {
namespace {

Eigen::Quaterniond RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

// the same rotation (q and -q)
double RotationDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(SlerpTest, UnitNormAndEndpoints) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Quaterniond a = RandomRotation(rng), b = RandomRotation(rng);
    for (int k = 0; k <= 20; ++k) {
      EXPECT_NEAR(Slerp(a, b, k / 20.0).norm(), 1.0, 1e-14);
    }
    EXPECT_LT(RotationDistance(Slerp(a, b, 0), a), 1e-7);
    EXPECT_LT(RotationDistance(Slerp(a, b, 1), b), 1e-7);
  }
}

TEST(SlerpTest, TakesTheShortArcWhicheverSignTheTargetHas) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Quaterniond a = RandomRotation(rng), b = RandomRotation(rng);
    Eigen::Quaterniond neg_b(-b.w(), -b.x(), -b.y(), -b.z());
    const double theta = ShortArcAngle(a, b);
    EXPECT_LE(theta, M_PI + 1e-12);
    EXPECT_NEAR(theta, ShortArcAngle(a, neg_b), 1e-12);
    for (int k = 0; k <= 10; ++k) {
      double u = k / 10.0;
      // q and -q give the same path, at a constant rate along the short arc
      EXPECT_LT(RotationDistance(Slerp(a, b, u), Slerp(a, neg_b, u)), 1e-7);
      EXPECT_NEAR(RotationDistance(a, Slerp(a, b, u)), u * theta, 1e-7);
      EXPECT_NEAR(RotationDistance(Slerp(a, b, u), b), (1 - u) * theta, 1e-7);
    }
  }
}

TEST(SlerpTest, AxisIsTheShortArcRotationAxis) {
  Eigen::Quaterniond a(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  Eigen::Quaterniond b = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())) * a;
  EXPECT_NEAR(ShortArcAngle(a, b), 0.5, 1e-12);
  EXPECT_LT((ShortArcAxis(a, b) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  // the long way round in quaternion sign still turns by 0.5 about +z
  Eigen::Quaterniond nb(-b.w(), -b.x(), -b.y(), -b.z());
  EXPECT_LT((ShortArcAxis(a, nb) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_EQ(ShortArcAxis(a, a), Eigen::Vector3d::Zero());
}

TEST(SlerpTest, EqualOrientationsStayPut) {
  Eigen::Quaterniond a(Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized()));
  for (double u : {0.0, 0.5, 1.0}) {
    EXPECT_LT(RotationDistance(Slerp(a, a, u), a), 1e-12);
  }
  // unnormalised inputs still give a unit quaternion; u is clamped
  Eigen::Quaterniond big(2 * a.w(), 2 * a.x(), 2 * a.y(), 2 * a.z());
  EXPECT_NEAR(Slerp(big, a, 0.5).norm(), 1.0, 1e-14);
  EXPECT_LT(RotationDistance(Slerp(a, big, 2.0), a), 1e-12);
}

}  // namespace
}  // namespace legi::trajectory
