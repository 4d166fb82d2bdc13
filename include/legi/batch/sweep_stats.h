// Statistics of a sweep: the rate of an outcome against one numeric key, fitted with Firth's
// bias-reduced logistic regression, and the key's value where the rate is one half (x50) with a
// profile penalised likelihood interval.
//
// The simulation is nearly deterministic, so a sweep's data are often completely separated (no
// event below some value, all events above it). There the ordinary maximum likelihood estimate
// does not exist (the slope runs off to infinity); Firth's penalty (half the log determinant of
// the Fisher information, the Jeffreys prior) keeps the estimate finite, and the interval is
// widened to the bracket between the neighbouring values, which is all such data can tell.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace legi::batch {

// k events out of n trials at one value x of the key.
struct BinomialPoint {
  double x = 0.0;
  int trials = 0;
  int events = 0;
};

// How the events lie along x. kComplete: a value splits them (no event on one side, all events
// on the other); kQuasi: the same but for one value that has both; kNone: they overlap.
enum class Separation { kNone, kQuasi, kComplete };
const char* SeparationName(Separation s);

struct LogisticFit {
  int points = 0;  // values of x with at least one trial
  int trials = 0;
  int events = 0;
  // false: no fit was made (fewer than two values of x, or no trial); `reason` says why
  bool fitted = false;
  // logit(rate) = intercept + slope * x, Firth's penalised maximum likelihood
  double intercept = 0.0;
  double slope = 0.0;
  bool converged = false;
  int iterations = 0;
  Separation separation = Separation::kNone;
  // complete separation: the values on either side of the split (x50 lies between them)
  std::optional<double> bracket_lo, bracket_hi;
  // -intercept / slope when it lies within the values tried; otherwise empty, with `reason`
  std::optional<double> x50;
  std::optional<double> x50_extrapolated;  // the fitted x50 when it lies outside the values
  // 95 % interval of x50 by the profile penalised likelihood (an empty end: the profile does not
  // fall by the chi-square quantile on that side within a thousand ranges of x: unbounded)
  std::optional<double> profile_lo, profile_hi;
  // the interval reported: the profile interval, widened to the bracket under separation
  std::optional<double> ci_lo, ci_hi;
  std::string ci_method;
  std::string reason;  // why there is no x50 (empty when there is one)
};

// Fits logit(events / trials) against x. Points with no trial are left out.
LogisticFit FirthLogistic(const std::vector<BinomialPoint>& data);

// The separation of the events along x (see Separation).
Separation FindSeparation(const std::vector<BinomialPoint>& data);

}  // namespace legi::batch
