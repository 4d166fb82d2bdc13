#include "legi/batch/sweep_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace legi::batch {
namespace {

constexpr double kChiSquare95 = 3.841458820694124;  // 95 % quantile, one degree of freedom
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr int kMaxIterations = 300;
constexpr double kMaxStep = 5.0;  // largest Newton step of the coefficients (scaled x)
// the profile is followed this far out (in units of the scaled x, whose range is [-1, 1]):
// a thousand ranges of x
constexpr double kProfileReach = 2000.0;

// the data on a scaled axis z = (x - centre) / half_range, so that z spans [-1, 1]: the
// coefficients of any sweep are of order one there, whatever the unit of the key
struct Scaled {
  std::vector<double> z, n, k;
  double centre = 0.0, half_range = 1.0;
};

double LogisticOf(double eta) {
  if (eta >= 0) return 1.0 / (1.0 + std::exp(-eta));
  double e = std::exp(eta);
  return e / (1.0 + e);
}

// log(1 + e^eta) without overflow
double Softplus(double eta) {
  return eta > 0 ? eta + std::log1p(std::exp(-eta)) : std::log1p(std::exp(eta));
}

// the penalised log-likelihood at (b0, b1), its gradient (Firth's modified score) and the
// Fisher information
struct Evaluation {
  double value = kNegInf;
  double g0 = 0.0, g1 = 0.0;
  double i00 = 0.0, i01 = 0.0, i11 = 0.0;
};

Evaluation Evaluate(const Scaled& d, double b0, double b1) {
  const size_t m = d.z.size();
  std::vector<double> p(m), w(m);
  Evaluation e;
  double loglik = 0.0;
  for (size_t i = 0; i < m; ++i) {
    double eta = b0 + b1 * d.z[i];
    p[i] = LogisticOf(eta);
    w[i] = d.n[i] * p[i] * LogisticOf(-eta);  // n p (1 - p), 1 - p without cancellation
    loglik += d.k[i] * eta - d.n[i] * Softplus(eta);
    e.i00 += w[i];
    e.i01 += w[i] * d.z[i];
    e.i11 += w[i] * d.z[i] * d.z[i];
  }
  // det I = sum over pairs of w_i w_j (z_i - z_j)^2 (Cauchy-Binet): no cancellation
  double det = 0.0;
  for (size_t i = 0; i < m; ++i) {
    for (size_t j = i + 1; j < m; ++j) det += w[i] * w[j] * (d.z[i] - d.z[j]) * (d.z[i] - d.z[j]);
  }
  if (!(det > 0) || !std::isfinite(loglik)) return Evaluation{};
  e.value = loglik + 0.5 * std::log(det);
  // leverages h_i = w_i z_i' I^-1 z_i, z_i = (1, z); the modified score X'(k - n p + h (1/2 - p))
  for (size_t i = 0; i < m; ++i) {
    double h = w[i] * (e.i11 - 2 * e.i01 * d.z[i] + e.i00 * d.z[i] * d.z[i]) / det;
    double r = d.k[i] - d.n[i] * p[i] + h * (0.5 - p[i]);
    e.g0 += r;
    e.g1 += r * d.z[i];
  }
  return e;
}

// Newton's method with the Fisher information, halving a step that lowers the penalised
// likelihood (Firth's own scheme). Converged when the step or the score is negligible; a step
// that no halving makes an ascent ends it, converged when the score is small there (rounding)
struct Maximum {
  double b0 = 0.0, b1 = 0.0, value = kNegInf;
  bool converged = false;
  int iterations = 0;
};

double Total(const Scaled& d) {
  double n = 0;
  for (double v : d.n) n += v;
  return std::max(1.0, n);
}

// the maximum over b = origin + t * dir (dims 1) or over both coefficients (dir empty)
Maximum Ascend(const Scaled& d, double b0, double b1, const double* dir) {
  const double score_tolerance = 1e-9 * Total(d);
  Maximum m;
  Evaluation e = Evaluate(d, b0, b1);
  auto score_of = [&](const Evaluation& x) {
    return dir ? std::abs(x.g0 * dir[0] + x.g1 * dir[1])
               : std::max(std::abs(x.g0), std::abs(x.g1));
  };
  for (int it = 0; it < kMaxIterations && std::isfinite(e.value); ++it) {
    m.iterations = it;
    double s0, s1;
    const double score = score_of(e);
    if (dir) {  // along the line: the directional derivative over the information along it
      double g = e.g0 * dir[0] + e.g1 * dir[1];
      double info = e.i00 * dir[0] * dir[0] + 2 * e.i01 * dir[0] * dir[1] + e.i11 * dir[1] * dir[1];
      if (!(info > 0)) break;
      s0 = g / info * dir[0];
      s1 = g / info * dir[1];
    } else {
      double det = e.i00 * e.i11 - e.i01 * e.i01;
      if (!(det > 0)) break;
      s0 = (e.i11 * e.g0 - e.i01 * e.g1) / det;
      s1 = (-e.i01 * e.g0 + e.i00 * e.g1) / det;
    }
    double size = std::max(std::abs(s0), std::abs(s1));
    // a step of 1e-8 on the scaled axis moves x50 by a hundred-millionth of the range: below
    // what rounding lets the score settle to where the data are separated
    if (size < 1e-8 || score < score_tolerance) {
      m.converged = true;
      break;
    }
    if (size > kMaxStep) {
      s0 *= kMaxStep / size;
      s1 *= kMaxStep / size;
    }
    // an ascent; near the top, where the penalised likelihood changes by less than its last
    // digits, a step that lowers the score (the information is not its Hessian: a full step
    // can overshoot to the other side and back)
    const double rounding = 1e-13 * (1.0 + std::abs(e.value));
    double f = 1.0;
    Evaluation next;
    bool ascent = false;
    for (int h = 0; h < 30 && !ascent; ++h) {
      next = Evaluate(d, b0 + f * s0, b1 + f * s1);
      ascent = next.value > e.value + rounding ||
               (next.value >= e.value - rounding && score_of(next) < score);
      if (!ascent) f *= 0.5;
    }
    if (!ascent) {
      m.converged = score < 1e3 * score_tolerance || size < 1e-6;
      break;
    }
    b0 += f * s0;
    b1 += f * s1;
    e = next;
  }
  m.b0 = b0;
  m.b1 = b1;
  m.value = e.value;
  return m;
}

Maximum Maximise2(const Scaled& d, double b0, double b1) { return Ascend(d, b0, b1, nullptr); }

// the largest penalised likelihood along b = t * (dir0, dir1), from a start t
Maximum MaximiseAlong(const Scaled& d, double dir0, double dir1, double t) {
  const double dir[2] = {dir0, dir1};
  return Ascend(d, t * dir0, t * dir1, dir);
}

// the profile penalised log-likelihood of x50 = theta (scaled): the largest penalised
// likelihood on the line b0 + theta * b1 = 0, i.e. b = t * (-theta, 1). The line has a branch of
// rising and one of falling rates; both are tried, and the previous point's slope (`t`, kept for
// the next call) first
double Profile(const Scaled& d, double theta, double* t) {
  double value = kNegInf, t_best = *t;
  for (double start : {*t, -*t, 0.5, -0.5}) {
    Maximum m = MaximiseAlong(d, -theta, 1.0, start);
    if (m.value > value) {
      value = m.value;
      t_best = m.b1;
    }
  }
  *t = t_best;
  return value;
}

// one end of the profile interval, from the estimate theta0 (deviance 0) towards `side`
std::optional<double> ProfileEnd(const Scaled& d, double theta0, double t0, double top,
                                 int side) {
  auto deviance = [&](double theta, double* t) { return 2.0 * (top - Profile(d, theta, t)); };
  double inside = theta0, t_inside = t0, step = 0.02;
  while (true) {
    double outside = theta0 + side * step;
    if (std::abs(outside) > kProfileReach) return std::nullopt;
    double t = t_inside;
    if (deviance(outside, &t) >= kChiSquare95) {
      // bisect between the last point inside and this one
      double lo = inside, hi = outside;
      for (int i = 0; i < 200 && std::abs(hi - lo) > 1e-10 * std::max(1.0, std::abs(hi)); ++i) {
        double mid = 0.5 * (lo + hi), tm = t_inside;
        if (deviance(mid, &tm) >= kChiSquare95) {
          hi = mid;
        } else {
          lo = mid;
          t_inside = tm;
        }
      }
      return 0.5 * (lo + hi);
    }
    inside = outside;
    t_inside = t;
    step *= 2.0;
  }
}

std::string Format(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

const char* SeparationName(Separation s) {
  switch (s) {
    case Separation::kNone: return "none";
    case Separation::kQuasi: return "quasi";
    case Separation::kComplete: return "complete";
  }
  return "?";
}

Separation FindSeparation(const std::vector<BinomialPoint>& data) {
  // the largest x with a non-event and the smallest with an event, and the other way round
  double max_non = -INFINITY, min_non = INFINITY, max_ev = -INFINITY, min_ev = INFINITY;
  for (const auto& p : data) {
    if (p.trials <= 0) continue;
    if (p.events > 0) {
      max_ev = std::max(max_ev, p.x);
      min_ev = std::min(min_ev, p.x);
    }
    if (p.events < p.trials) {
      max_non = std::max(max_non, p.x);
      min_non = std::min(min_non, p.x);
    }
  }
  if (!std::isfinite(max_ev) || !std::isfinite(max_non)) return Separation::kNone;  // constant
  if (max_non < min_ev || max_ev < min_non) return Separation::kComplete;
  if (max_non == min_ev || max_ev == min_non) return Separation::kQuasi;
  return Separation::kNone;
}

namespace {

// the points with a trial, their counts added to fit's, and the range of their x
std::vector<BinomialPoint> UsedPoints(const std::vector<BinomialPoint>& data, LogisticFit* fit,
                                      double* xmin, double* xmax) {
  std::vector<BinomialPoint> used;
  for (const auto& p : data) {
    if (p.trials <= 0) continue;
    used.push_back(p);
    fit->trials += p.trials;
    fit->events += p.events;
    *xmin = std::min(*xmin, p.x);
    *xmax = std::max(*xmax, p.x);
  }
  fit->points = static_cast<int>(used.size());
  return used;
}

// why the counts allow no fit; empty when they do
std::string NoFitReason(const LogisticFit& fit, double xmin, double xmax) {
  if (fit.points == 0) return "no trial";
  if (!(xmax > xmin)) return "needs at least two values of the key";
  if (fit.events == 0 || fit.events == fit.trials) {
    return std::string("the outcome happened in ") + (fit.events == 0 ? "none" : "all") +
           " of the " + std::to_string(fit.trials) + " trials: the rate does not change "
           "over the values tried";
  }
  return "";
}

// complete separation: the values on either side of the split
void SetBracket(const std::vector<BinomialPoint>& used, LogisticFit* fit) {
  bool rising = false;
  double max_non = -INFINITY, min_ev = INFINITY, max_ev = -INFINITY, min_non = INFINITY;
  for (const auto& p : used) {
    if (p.events > 0) max_ev = std::max(max_ev, p.x), min_ev = std::min(min_ev, p.x);
    if (p.events < p.trials) max_non = std::max(max_non, p.x), min_non = std::min(min_non, p.x);
  }
  rising = max_non < min_ev;
  fit->bracket_lo = rising ? max_non : max_ev;
  fit->bracket_hi = rising ? min_ev : min_non;
}

Scaled ScaleData(const std::vector<BinomialPoint>& used, double xmin, double xmax) {
  Scaled d;
  d.centre = 0.5 * (xmin + xmax);
  d.half_range = 0.5 * (xmax - xmin);
  for (const auto& p : used) {
    d.z.push_back((p.x - d.centre) / d.half_range);
    d.n.push_back(p.trials);
    d.k.push_back(p.events);
  }
  return d;
}

// the fitted 50 % point theta (scaled), within the values tried or extrapolated
void SetX50(const Scaled& d, double theta, double xmin, double xmax, LogisticFit* fit) {
  const double x50 = d.centre + d.half_range * theta;
  if (x50 < xmin || x50 > xmax) {
    fit->x50_extrapolated = x50;
    fit->reason = "the fitted 50 % point (" + Format(x50) + ") lies outside the values tried [" +
                  Format(xmin) + ", " + Format(xmax) + "]";
  } else {
    fit->x50 = x50;
  }
}

// the 95 % interval of the 50 % point theta by the profile of the penalised likelihood at its
// maximum m, widened to the bracket under complete separation
void SetInterval(const Scaled& d, const Maximum& m, double theta, LogisticFit* fit) {
  auto lo = ProfileEnd(d, theta, m.b1, m.value, -1);
  auto hi = ProfileEnd(d, theta, m.b1, m.value, +1);
  if (lo) fit->profile_lo = d.centre + d.half_range * *lo;
  if (hi) fit->profile_hi = d.centre + d.half_range * *hi;
  fit->ci_lo = fit->profile_lo;
  fit->ci_hi = fit->profile_hi;
  fit->ci_method = "profile penalised likelihood";
  if (fit->separation == Separation::kComplete) {
    // the data say only that the step lies between the neighbouring values: the interval
    // covers the whole bracket, however steep the penalty lets the fitted curve be
    if (fit->ci_lo) fit->ci_lo = std::min(*fit->ci_lo, *fit->bracket_lo);
    if (fit->ci_hi) fit->ci_hi = std::max(*fit->ci_hi, *fit->bracket_hi);
    fit->ci_method += ", widened to the bracket between the neighbouring values (separation)";
  }
}

}  // namespace

LogisticFit FirthLogistic(const std::vector<BinomialPoint>& data) {
  LogisticFit fit;
  double xmin = INFINITY, xmax = -INFINITY;
  const std::vector<BinomialPoint> used = UsedPoints(data, &fit, &xmin, &xmax);
  fit.reason = NoFitReason(fit, xmin, xmax);
  if (!fit.reason.empty()) return fit;
  fit.separation = FindSeparation(used);
  if (fit.separation == Separation::kComplete) SetBracket(used, &fit);

  const Scaled d = ScaleData(used, xmin, xmax);
  double rate = (fit.events + 0.5) / (fit.trials + 1.0);
  Maximum m = Maximise2(d, std::log(rate / (1 - rate)), 0.0);
  fit.fitted = true;
  fit.converged = m.converged;
  fit.iterations = m.iterations;
  fit.slope = m.b1 / d.half_range;
  fit.intercept = m.b0 - m.b1 * d.centre / d.half_range;
  if (!m.converged) {
    fit.reason = "the penalised likelihood did not converge";
    return fit;
  }
  if (std::abs(m.b1) < 1e-9) {
    fit.reason = "the fitted rate does not change with the key (slope 0)";
    return fit;
  }
  const double theta = -m.b0 / m.b1;
  SetX50(d, theta, xmin, xmax, &fit);
  SetInterval(d, m, theta, &fit);
  return fit;
}

}  // namespace legi::batch
