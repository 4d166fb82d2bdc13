// The Firth logistic fit of a sweep on data with known answers, checked against likelihoods
// written out here (not the library's).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "legi/batch/sweep_stats.h"

namespace {
using legi::batch::BinomialPoint;
using legi::batch::FirthLogistic;
using legi::batch::Separation;

constexpr double kChi2 = 3.841458820694124;

// log L of logit p = b0 + b1 x (binomial coefficients left out)
double LogLik(const std::vector<BinomialPoint>& d, double b0, double b1) {
  double l = 0;
  for (const auto& p : d) {
    double eta = b0 + b1 * p.x;
    double pr = 1 / (1 + std::exp(-eta));
    l += p.events * std::log(pr) + (p.trials - p.events) * std::log(1 - pr);
  }
  return l;
}

// log L + 1/2 log det (X' W X), the 2x2 determinant written out
double Penalised(const std::vector<BinomialPoint>& d, double b0, double b1) {
  double s0 = 0, s1 = 0, s2 = 0;
  for (const auto& p : d) {
    double pr = 1 / (1 + std::exp(-(b0 + b1 * p.x)));
    double w = p.trials * pr * (1 - pr);
    s0 += w;
    s1 += w * p.x;
    s2 += w * p.x * p.x;
  }
  return LogLik(d, b0, b1) + 0.5 * std::log(s0 * s2 - s1 * s1);
}

// the plain maximum likelihood fit by another route: gradient and Hessian of log L written out,
// Newton from zero
void MaximumLikelihood(const std::vector<BinomialPoint>& d, double* b0, double* b1) {
  *b0 = 0;
  *b1 = 0;
  for (int it = 0; it < 100; ++it) {
    double g0 = 0, g1 = 0, h00 = 0, h01 = 0, h11 = 0;
    for (const auto& p : d) {
      double pr = 1 / (1 + std::exp(-(*b0 + *b1 * p.x)));
      g0 += p.events - p.trials * pr;
      g1 += (p.events - p.trials * pr) * p.x;
      double w = p.trials * pr * (1 - pr);
      h00 += w;
      h01 += w * p.x;
      h11 += w * p.x * p.x;
    }
    double det = h00 * h11 - h01 * h01;
    *b0 += (h11 * g0 - h01 * g1) / det;
    *b1 += (-h01 * g0 + h00 * g1) / det;
  }
}

// the profile of x50 by brute force: the best penalised likelihood on b0 = -slope * theta over
// a fine grid of slopes, then golden section around the best
double ProfileByGrid(const std::vector<BinomialPoint>& d, double theta, double reach) {
  double best = -INFINITY, at = 0;
  for (double s = -reach; s <= reach; s += reach / 20000) {
    double v = Penalised(d, -s * theta, s);
    if (v > best) best = v, at = s;
  }
  double lo = at - reach / 20000, hi = at + reach / 20000;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (Penalised(d, -a * theta, a) > Penalised(d, -b * theta, b)) hi = b; else lo = a;
  }
  double s = 0.5 * (lo + hi);
  return std::max(best, Penalised(d, -s * theta, s));
}

std::vector<BinomialPoint> FromLogistic(double x50, double slope, int n) {
  // expected counts of a known logistic, rounded: many trials per value
  std::vector<BinomialPoint> d;
  for (int i = 0; i <= 10; ++i) {
    double x = 1.0 + 0.1 * i;
    double p = 1 / (1 + std::exp(-slope * (x - x50)));
    d.push_back({x, n, static_cast<int>(std::lround(n * p))});
  }
  return d;
}

TEST(Firth, SmoothDataFromAKnownLogistic) {
  auto d = FromLogistic(1.46, 8.0, 4000);
  auto f = FirthLogistic(d);
  ASSERT_TRUE(f.fitted);
  ASSERT_TRUE(f.converged);
  EXPECT_EQ(f.separation, Separation::kNone);
  ASSERT_TRUE(f.x50.has_value()) << f.reason;
  EXPECT_NEAR(*f.x50, 1.46, 2e-3);
  EXPECT_NEAR(f.slope, 8.0, 0.15);
  // the plain maximum likelihood fit, done here: with 4000 trials a value Firth's penalty moves
  // the estimate by far less than its standard error
  double b0 = 0, b1 = 0;
  MaximumLikelihood(d, &b0, &b1);
  EXPECT_NEAR(*f.x50, -b0 / b1, 5e-4);
  EXPECT_NEAR(f.slope, b1, 0.02 * b1);
  EXPECT_LT(std::abs(f.slope), std::abs(b1));  // the penalty shrinks the slope
  // the interval: narrow, around x50, and the profile falls by the chi-square quantile at its ends
  ASSERT_TRUE(f.ci_lo && f.ci_hi);
  EXPECT_LT(*f.ci_lo, *f.x50);
  EXPECT_GT(*f.ci_hi, *f.x50);
  EXPECT_LT(*f.ci_hi - *f.ci_lo, 0.02);
  double top = Penalised(d, f.intercept, f.slope);
  for (double end : {*f.ci_lo, *f.ci_hi}) {
    EXPECT_NEAR(2 * (top - ProfileByGrid(d, end, 40.0)), kChi2, 2e-3) << end;
  }
}

TEST(Firth, EstimateIsTheMaximumOfThePenalisedLikelihood) {
  // few trials: here the penalty matters
  std::vector<BinomialPoint> d = {{0, 10, 1}, {1, 10, 3}, {2, 10, 6}, {3, 10, 9}};
  auto f = FirthLogistic(d);
  ASSERT_TRUE(f.converged);
  const double h = 1e-5;
  double g0 = (Penalised(d, f.intercept + h, f.slope) - Penalised(d, f.intercept - h, f.slope)) /
              (2 * h);
  double g1 = (Penalised(d, f.intercept, f.slope + h) - Penalised(d, f.intercept, f.slope - h)) /
              (2 * h);
  EXPECT_NEAR(g0, 0, 1e-6);
  EXPECT_NEAR(g1, 0, 1e-6);
  double top = Penalised(d, f.intercept, f.slope);
  for (double a : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0}) {
    double db0 = 0.05 * std::cos(a), db1 = 0.05 * std::sin(a);
    EXPECT_LT(Penalised(d, f.intercept + db0, f.slope + db1), top);
  }
  // not the plain maximum likelihood estimate: the penalty pulls the slope towards zero
  double b0 = 0, b1 = 0;
  MaximumLikelihood(d, &b0, &b1);
  EXPECT_LT(f.slope, b1 - 0.02);
  // x50 and its interval: the profile, done here by brute force, at its ends
  ASSERT_TRUE(f.x50 && f.ci_lo && f.ci_hi);
  EXPECT_NEAR(*f.x50, -f.intercept / f.slope, 1e-9);
  EXPECT_LT(*f.ci_lo, *f.x50);
  EXPECT_GT(*f.ci_hi, *f.x50);
  for (double end : {*f.ci_lo, *f.ci_hi}) {
    EXPECT_NEAR(2 * (top - ProfileByGrid(d, end, 20.0)), kChi2, 2e-3) << end;
  }
  EXPECT_EQ(f.ci_lo, f.profile_lo);
  EXPECT_EQ(f.ci_hi, f.profile_hi);
}

TEST(Firth, CompletelySeparatedDataHaveAFiniteX50InsideTheStep) {
  // none of 20 trip at 0.2 and 0.4, all 20 at 0.6 and 0.8: ordinary maximum likelihood has no
  // estimate (the slope runs away); by symmetry x50 is 0.5
  std::vector<BinomialPoint> d = {{0.2, 20, 0}, {0.4, 20, 0}, {0.6, 20, 20}, {0.8, 20, 20}};
  auto f = FirthLogistic(d);
  ASSERT_TRUE(f.converged);
  EXPECT_EQ(f.separation, Separation::kComplete);
  ASSERT_TRUE(f.x50.has_value()) << f.reason;
  EXPECT_NEAR(*f.x50, 0.5, 1e-6);
  EXPECT_TRUE(std::isfinite(f.slope));
  EXPECT_GT(f.slope, 0);
  ASSERT_TRUE(f.bracket_lo && f.bracket_hi);
  EXPECT_DOUBLE_EQ(*f.bracket_lo, 0.4);
  EXPECT_DOUBLE_EQ(*f.bracket_hi, 0.6);
  // the interval is finite and holds the whole step
  ASSERT_TRUE(f.ci_lo && f.ci_hi);
  EXPECT_LE(*f.ci_lo, 0.4);
  EXPECT_GE(*f.ci_hi, 0.6);
  EXPECT_GT(*f.ci_lo, 0.2);
  EXPECT_LT(*f.ci_hi, 0.8);
  EXPECT_NE(f.ci_method.find("bracket"), std::string::npos);

  // not symmetric, and falling: x50 between the neighbouring values
  std::vector<BinomialPoint> e = {{1, 5, 5}, {2, 5, 5}, {3, 5, 5}, {4, 5, 0}, {5, 5, 0}};
  auto g = FirthLogistic(e);
  EXPECT_EQ(g.separation, Separation::kComplete);
  ASSERT_TRUE(g.x50.has_value()) << g.reason;
  EXPECT_GT(*g.x50, 3.0);
  EXPECT_LT(*g.x50, 4.0);
  EXPECT_LT(g.slope, 0);
  ASSERT_TRUE(g.ci_lo && g.ci_hi);
  EXPECT_LE(*g.ci_lo, 3.0);
  EXPECT_GE(*g.ci_hi, 4.0);
}

TEST(Firth, TwoValuesHaveTheClosedFormAnswer) {
  // two values, two coefficients: Firth's estimate fits each rate as (k + 1/2) / (n + 1)
  for (int n : {1, 13}) {
    auto f = FirthLogistic({{0.0, n, n}, {1.3, n, 0}});
    ASSERT_TRUE(f.converged) << n;
    double logit = std::log((n + 0.5) / 0.5);  // of (n + 1/2) / (n + 1)
    EXPECT_NEAR(f.intercept, logit, 1e-7) << n;
    EXPECT_NEAR(f.slope, -2 * logit / 1.3, 1e-7) << n;
    ASSERT_TRUE(f.x50.has_value());
    EXPECT_NEAR(*f.x50, 0.65, 1e-9);
    EXPECT_EQ(f.separation, Separation::kComplete);
  }
}

TEST(Firth, FewTrialsGiveAnIntervalThatIsHonestlyWide) {
  // one trial per value: the step could be anywhere near; the interval holds the bracket, or
  // is unbounded (an empty end) where the profile never falls far enough
  std::vector<BinomialPoint> d = {{0.2, 1, 0}, {0.4, 1, 0}, {0.6, 1, 1}, {0.8, 1, 1}};
  auto f = FirthLogistic(d);
  EXPECT_EQ(f.separation, Separation::kComplete);
  ASSERT_TRUE(f.x50.has_value());
  EXPECT_GT(*f.x50, 0.4);
  EXPECT_LT(*f.x50, 0.6);
  EXPECT_TRUE(!f.ci_lo || *f.ci_lo <= 0.4);
  EXPECT_TRUE(!f.ci_hi || *f.ci_hi >= 0.6);
}

TEST(Firth, QuasiSeparation) {
  std::vector<BinomialPoint> d = {{0.2, 5, 0}, {0.4, 5, 2}, {0.6, 5, 5}};
  auto f = FirthLogistic(d);
  EXPECT_EQ(f.separation, Separation::kQuasi);
  ASSERT_TRUE(f.x50.has_value());
  EXPECT_GT(*f.x50, 0.2);
  EXPECT_LT(*f.x50, 0.6);
  EXPECT_FALSE(f.bracket_lo.has_value());
}

TEST(Firth, AConstantRateHasNoX50) {
  for (int events : {0, 10}) {
    std::vector<BinomialPoint> d = {{0.2, 10, events}, {0.4, 10, events}, {0.6, 10, events}};
    auto f = FirthLogistic(d);
    EXPECT_FALSE(f.fitted);
    EXPECT_FALSE(f.x50.has_value());
    EXPECT_FALSE(f.ci_lo.has_value());
    EXPECT_FALSE(f.reason.empty());
    EXPECT_EQ(f.trials, 30);
    EXPECT_EQ(f.events, 3 * events);
  }
  // one value of the key: nothing to fit against
  auto one = FirthLogistic({{0.5, 10, 4}});
  EXPECT_FALSE(one.x50.has_value());
  EXPECT_FALSE(one.reason.empty());
  // a rate that stays below one half over the values tried: no x50 within them
  auto low = FirthLogistic({{0.2, 20, 2}, {0.4, 20, 3}, {0.6, 20, 5}});
  EXPECT_TRUE(low.fitted);
  EXPECT_FALSE(low.x50.has_value());
  ASSERT_TRUE(low.x50_extrapolated.has_value());
  EXPECT_GT(*low.x50_extrapolated, 0.6);
  EXPECT_FALSE(low.reason.empty());
}

}  // namespace
