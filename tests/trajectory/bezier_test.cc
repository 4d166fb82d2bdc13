// Tests of Bezier evaluation, derivatives and the pass-through control points.
#include "legi/trajectory/bezier.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <stdexcept>

namespace legi::trajectory {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-0.5, 0.5);  // metre
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < count; ++i) p.emplace_back(d(rng), d(rng), d(rng));
  return p;
}

TEST(BezierTest, BinomialAndBernsteinPartitionOfUnity) {
  EXPECT_EQ(Binomial(6, 0), 1);
  EXPECT_EQ(Binomial(6, 2), 15);
  EXPECT_EQ(Binomial(6, 3), 20);
  EXPECT_EQ(Binomial(6, 7), 0);
  for (int n = 0; n <= 8; ++n) {
    for (double t : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      double sum = 0;
      for (int i = 0; i <= n; ++i) sum += Bernstein(n, i, t);
      EXPECT_NEAR(sum, 1.0, 1e-14) << "n " << n << " t " << t;
    }
  }
}

TEST(BezierTest, BernsteinMatchesDeCasteljauForOrdersOneToSix) {
  std::mt19937 rng(1);
  for (int order = 1; order <= 6; ++order) {
    for (int trial = 0; trial < 20; ++trial) {
      Bezier c(RandomPoints(order + 1, rng));
      ASSERT_EQ(c.order(), order);
      for (int k = 0; k <= 100; ++k) {
        double t = k / 100.0;
        EXPECT_LT((c.Evaluate(t) - c.DeCasteljau(t)).norm(), 1e-12) << "order " << order;
      }
    }
  }
}

TEST(BezierTest, EndpointsAreTheFirstAndLastControlPoints) {
  std::mt19937 rng(2);
  for (int order = 0; order <= 6; ++order) {
    Bezier c(RandomPoints(order + 1, rng));
    EXPECT_LT((c.Evaluate(0) - c.start()).norm(), 1e-15);
    EXPECT_LT((c.Evaluate(1) - c.end()).norm(), 1e-15);
  }
}

TEST(BezierTest, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  const double h = 1e-4;
  for (int order = 1; order <= 6; ++order) {
    Bezier c(RandomPoints(order + 1, rng));
    for (double t : {0.1, 0.35, 0.5, 0.8}) {
      // first and second derivatives by central differences of the curve
      Eigen::Vector3d d1 = (c.Evaluate(t + h) - c.Evaluate(t - h)) / (2 * h);
      Eigen::Vector3d d2 = (c.Evaluate(t + h) - 2 * c.Evaluate(t) + c.Evaluate(t - h)) / (h * h);
      EXPECT_LT((c.Derivative(t, 1) - d1).norm(), 1e-6) << "order " << order;
      EXPECT_LT((c.Derivative(t, 2) - d2).norm(), 1e-4) << "order " << order;
      // higher orders: the derivative of the (k - 1)-th
      for (int k = 2; k <= order + 1; ++k) {
        Eigen::Vector3d dk = (c.Derivative(t + h, k - 1) - c.Derivative(t - h, k - 1)) / (2 * h);
        EXPECT_LT((c.Derivative(t, k) - dk).norm(), 1e-5 * (1 + dk.norm()))
            << "order " << order << " k " << k;
      }
    }
  }
}

TEST(BezierTest, HodographIsTheDerivativeAndHighOrdersVanish) {
  std::mt19937 rng(4);
  for (int order = 1; order <= 6; ++order) {
    Bezier c(RandomPoints(order + 1, rng));
    Bezier h = c.Hodograph();
    EXPECT_EQ(h.order(), order - 1);
    Bezier hh = h.Hodograph();
    for (double t : {0.0, 0.3, 1.0}) {
      EXPECT_LT((h.Evaluate(t) - c.Derivative(t, 1)).norm(), 1e-12);
      if (order >= 2) {
        EXPECT_LT((hh.Evaluate(t) - c.Derivative(t, 2)).norm(), 1e-11);
      }
      EXPECT_EQ(c.Derivative(t, order + 1), Eigen::Vector3d::Zero());
      EXPECT_EQ(c.Derivative(t, 0), c.Evaluate(t));
    }
  }
  EXPECT_THROW(Bezier(std::vector<Eigen::Vector3d>{}), std::invalid_argument);
}

TEST(PaperControlPointsTest, QuadraticPassesExactlyThroughItsDesiredPoint) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Eigen::Vector3d> p = RandomPoints(3, rng);
    double t = std::uniform_real_distribution<double>(0.1, 0.9)(rng);
    FittedCurve f = PaperQuadratic(p[0], p[1], t, p[2]);
    EXPECT_LT((f.curve.Evaluate(t) - p[1]).norm(), 1e-12);
    EXPECT_LT(f.residual_m, 1e-12);
    EXPECT_EQ(f.curve.start(), p[0]);
    EXPECT_EQ(f.curve.end(), p[2]);
    // eq. 3 alone gives the same P1
    EXPECT_LT((f.curve.control_points()[1] - PaperQuadraticP1(p[0], p[2], p[1], t)).norm(), 1e-15);
  }
}

TEST(PaperControlPointsTest, CubicEquationFourAloneIsExactForOnePoint) {
  // eq. 4 with the other points fixed puts the curve through the desired point
  std::mt19937 rng(6);
  std::vector<Eigen::Vector3d> p = RandomPoints(5, rng);
  double t = 0.4;
  Eigen::Vector3d p1 = PaperCubicP1(p[0], p[2], p[3], p[4], t);
  Bezier c({p[0], p1, p[2], p[3]});
  EXPECT_LT((c.Evaluate(t) - p[4]).norm(), 1e-12);
  // eq. 5 after eq. 4 at the same t and point leaves P2 where it was
  Eigen::Vector3d p2 = PaperCubicP2(p[0], p1, p[3], p[4], t);
  EXPECT_LT((p2 - p[2]).norm(), 1e-12);
}

TEST(PaperControlPointsTest, SequentialCubicIsApproximateAndReportsItsResidual) {
  // a paper-like push: from a safe pose, down beside the object, through it, to the final pose
  const Eigen::Vector3d p0(0.30, -0.25, -0.05), d1(0.36, -0.10, -0.17), d2(0.36, 0.10, -0.17),
      p3(0.30, 0.25, -0.10);  // metre
  const double t1 = 1.0 / 3, t2 = 2.0 / 3;
  FittedCurve paper = PaperCubic(p0, d1, t1, d2, t2, p3);
  FittedCurve exact = FitThrough(3, p0, p3, {d1, d2}, {t1, t2});
  const double miss1 = (paper.curve.Evaluate(t1) - d1).norm();
  const double miss2 = (paper.curve.Evaluate(t2) - d2).norm();
  std::printf("paper sequential cubic: miss d1 %.6f m, d2 %.2e m, residual %.6f m; "
              "general fit residual %.2e m\n",
              miss1, miss2, paper.residual_m, exact.residual_m);
  testing::Test::RecordProperty("paper_cubic_residual_m", std::to_string(paper.residual_m));
  // the last point is met exactly (P2 is computed last, from the final P1); the first is not
  EXPECT_LT(miss2, 1e-12);
  EXPECT_NEAR(paper.residual_m, std::max(miss1, miss2), 1e-15);
  EXPECT_GT(paper.residual_m, 1e-3);
  // the general fit is exact for the square system
  EXPECT_LT(exact.residual_m, 1e-12);
  EXPECT_LT((exact.curve.Evaluate(t1) - d1).norm(), 1e-12);
  EXPECT_LT((exact.curve.Evaluate(t2) - d2).norm(), 1e-12);
}

TEST(PaperControlPointsTest, SequentialCubicResidualOverRandomCases) {
  std::mt19937 rng(7);
  double worst = 0, sum = 0;
  const int kCases = 200;
  for (int trial = 0; trial < kCases; ++trial) {
    std::vector<Eigen::Vector3d> p = RandomPoints(4, rng);
    FittedCurve f = PaperCubic(p[0], p[1], 1.0 / 3, p[2], 2.0 / 3, p[3]);
    EXPECT_NEAR(f.residual_m, PassThroughResidual(f.curve, {p[1], p[2]}, {1.0 / 3, 2.0 / 3}),
                1e-15);
    EXPECT_LT((f.curve.Evaluate(2.0 / 3) - p[2]).norm(), 1e-12);
    worst = std::max(worst, f.residual_m);
    sum += f.residual_m;
    FittedCurve g = FitThrough(3, p[0], p[3], {p[1], p[2]}, {1.0 / 3, 2.0 / 3});
    EXPECT_LT(g.residual_m, 1e-12);
  }
  std::printf("paper sequential cubic over %d random cases (points in a 1 m cube): mean "
              "residual %.4f m, worst %.4f m\n", kCases, sum / kCases, worst);
  EXPECT_GT(worst, 0.0);
}

TEST(FitThroughTest, SquareSystemsAreExactForOrdersTwoToSix) {
  std::mt19937 rng(8);
  for (int order = 2; order <= 6; ++order) {
    std::vector<Eigen::Vector3d> p = RandomPoints(order + 1, rng);
    std::vector<Eigen::Vector3d> desired(p.begin() + 1, p.end() - 1);
    std::vector<double> t;
    for (int k = 1; k < order; ++k) t.push_back(double(k) / order);
    FittedCurve f = FitThrough(order, p.front(), p.back(), desired, t);
    EXPECT_EQ(f.curve.order(), order);
    EXPECT_LT(f.residual_m, 1e-10) << "order " << order;
    EXPECT_EQ(f.curve.start(), p.front());
    EXPECT_EQ(f.curve.end(), p.back());
  }
}

TEST(FitThroughTest, UnderdeterminedStaysExactAndNoPointsGivesTheChord) {
  std::mt19937 rng(9);
  std::vector<Eigen::Vector3d> p = RandomPoints(3, rng);
  // a quartic through one point: exact, the rest as near the chord as possible
  FittedCurve f = FitThrough(4, p[0], p[2], {p[1]}, {0.5});
  EXPECT_LT(f.residual_m, 1e-12);
  // no desired points: the straight segment, evenly parameterised
  FittedCurve line = FitThrough(3, p[0], p[2], {}, {});
  for (double t : {0.0, 0.25, 0.5, 1.0}) {
    EXPECT_LT((line.curve.Evaluate(t) - (p[0] + t * (p[2] - p[0]))).norm(), 1e-12);
  }
  EXPECT_EQ(line.residual_m, 0.0);
}

TEST(FitThroughTest, OverdeterminedIsTheLeastSquaresFit) {
  // a quadratic through three points: one unknown, three conditions
  std::mt19937 rng(10);
  std::vector<Eigen::Vector3d> p = RandomPoints(5, rng);
  std::vector<Eigen::Vector3d> desired = {p[1], p[2], p[3]};
  std::vector<double> t = {0.25, 0.5, 0.75};
  FittedCurve f = FitThrough(2, p[0], p[4], desired, t);
  EXPECT_GT(f.residual_m, 0.0);
  // the sum of squared misses grows when P1 moves in any direction
  auto sse = [&](const Eigen::Vector3d& p1) {
    Bezier c({p[0], p1, p[4]});
    double s = 0;
    for (int k = 0; k < 3; ++k) s += (c.Evaluate(t[k]) - desired[k]).squaredNorm();
    return s;
  };
  const Eigen::Vector3d p1 = f.curve.control_points()[1];
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d e = Eigen::Vector3d::Unit(axis) * 1e-4;
    EXPECT_GT(sse(p1 + e), sse(p1));
    EXPECT_GT(sse(p1 - e), sse(p1));
  }
}

TEST(FitThroughTest, RejectsBadRequests) {
  Eigen::Vector3d a(0, 0, 0), b(1, 0, 0);
  EXPECT_THROW(FitThrough(0, a, b, {}, {}), std::invalid_argument);
  EXPECT_THROW(FitThrough(2, a, b, {a}, {}), std::invalid_argument);
  EXPECT_THROW(FitThrough(2, a, b, {a}, {1.5}), std::invalid_argument);
  EXPECT_THROW(PaperQuadratic(a, a, 0.0, b), std::invalid_argument);
  EXPECT_THROW(PaperCubic(a, a, 0.5, b, 1.0, b), std::invalid_argument);
}

}  // namespace
}  // namespace legi::trajectory
