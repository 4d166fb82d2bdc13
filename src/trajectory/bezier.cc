#include "legi/trajectory/bezier.h"

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace legi::trajectory {

double Binomial(int n, int k) {
  if (k < 0 || k > n) return 0;
  k = std::min(k, n - k);
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

namespace {

// t^k by repeated multiplication (exact for small k, no pow)
double IntPow(double x, int k) {
  double r = 1;
  for (int i = 0; i < k; ++i) r *= x;
  return r;
}

void CheckT(double t, const char* what) {
  if (!(t >= 0 && t <= 1)) {
    throw std::invalid_argument(std::string(what) + ": t = " + std::to_string(t) +
                                " is outside [0, 1]");
  }
}

}  // namespace

double Bernstein(int n, int i, double t) {
  if (i < 0 || i > n) return 0;
  return Binomial(n, i) * IntPow(1 - t, n - i) * IntPow(t, i);
}

Bezier::Bezier(std::vector<Eigen::Vector3d> control_points) : points_(std::move(control_points)) {
  if (points_.empty()) throw std::invalid_argument("Bezier: no control points");
}

Eigen::Vector3d Bezier::Evaluate(double t) const {
  const int n = order();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = 0; i <= n; ++i) b += Bernstein(n, i, t) * points_[i];
  return b;
}

Eigen::Vector3d Bezier::DeCasteljau(double t) const {
  std::vector<Eigen::Vector3d> p = points_;
  for (int level = order(); level > 0; --level) {
    for (int i = 0; i < level; ++i) p[i] = (1 - t) * p[i] + t * p[i + 1];
  }
  return p[0];
}

Bezier Bezier::Hodograph() const {
  const int n = order();
  if (n == 0) return Bezier({Eigen::Vector3d::Zero()});
  std::vector<Eigen::Vector3d> q(n);
  for (int i = 0; i < n; ++i) q[i] = n * (points_[i + 1] - points_[i]);
  return Bezier(std::move(q));
}

Eigen::Vector3d Bezier::Derivative(double t, int k) const {
  const int n = order();
  if (k <= 0) return Evaluate(t);
  if (k > n) return Eigen::Vector3d::Zero();
  // k-th forward differences of the control points, scaled by n! / (n - k)!; in place of a copy
  // of the points, on the stack for the curves a trajectory uses (no allocation per sample)
  constexpr int kOnStack = 8;
  std::array<Eigen::Vector3d, kOnStack> stack;
  std::vector<Eigen::Vector3d> heap;
  Eigen::Vector3d* d = stack.data();
  if (n + 1 > kOnStack) {
    heap = points_;
    d = heap.data();
  } else {
    std::copy(points_.begin(), points_.end(), stack.begin());
  }
  double scale = 1;
  for (int level = 0, size = n + 1; level < k; ++level, --size) {
    for (int i = 0; i + 1 < size; ++i) d[i] = d[i + 1] - d[i];
    scale *= n - level;
  }
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  const int m = n - k;
  for (int i = 0; i <= m; ++i) b += Bernstein(m, i, t) * d[i];
  return scale * b;
}

Eigen::Vector3d PaperQuadraticP1(const Eigen::Vector3d& p0, const Eigen::Vector3d& p2,
                                 const Eigen::Vector3d& desired, double t) {
  // eq. 3: P1 = (B(t) - s^2 P0 - t^2 P2) / (2 t s)
  const double s = 1 - t;
  return (desired - s * s * p0 - t * t * p2) / (2 * t * s);
}

Eigen::Vector3d PaperCubicP1(const Eigen::Vector3d& p0, const Eigen::Vector3d& p2,
                             const Eigen::Vector3d& p3, const Eigen::Vector3d& desired, double t) {
  // eq. 4: P1 = (B(t) - s^3 P0 - 3 s t^2 P2 - t^3 P3) / (3 t s^2)
  const double s = 1 - t;
  return (desired - s * s * s * p0 - 3 * s * t * t * p2 - t * t * t * p3) / (3 * t * s * s);
}

Eigen::Vector3d PaperCubicP2(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1_hat,
                             const Eigen::Vector3d& p3, const Eigen::Vector3d& desired, double t) {
  // eq. 5: P2 = (B(t) - s^3 P0 - 3 t s^2 P1_hat - t^3 P3) / (3 s t^2)
  const double s = 1 - t;
  return (desired - s * s * s * p0 - 3 * t * s * s * p1_hat - t * t * t * p3) / (3 * s * t * t);
}

double PassThroughResidual(const Bezier& curve, const std::vector<Eigen::Vector3d>& desired_points,
                           const std::vector<double>& desired_t) {
  double r = 0;
  for (size_t k = 0; k < desired_points.size() && k < desired_t.size(); ++k) {
    r = std::max(r, (curve.Evaluate(desired_t[k]) - desired_points[k]).norm());
  }
  return r;
}

FittedCurve PaperQuadratic(const Eigen::Vector3d& p0, const Eigen::Vector3d& desired, double t,
                           const Eigen::Vector3d& p2) {
  if (!(t > 0 && t < 1)) throw std::invalid_argument("PaperQuadratic: t must be in (0, 1)");
  FittedCurve f;
  f.curve = Bezier({p0, PaperQuadraticP1(p0, p2, desired, t), p2});
  f.residual_m = PassThroughResidual(f.curve, {desired}, {t});
  return f;
}

FittedCurve PaperCubic(const Eigen::Vector3d& p0, const Eigen::Vector3d& d1, double t1,
                       const Eigen::Vector3d& d2, double t2, const Eigen::Vector3d& p3) {
  if (!(t1 > 0 && t1 < 1 && t2 > 0 && t2 < 1)) {
    throw std::invalid_argument("PaperCubic: t1 and t2 must be in (0, 1)");
  }
  // eq. 4 with the original points (P2 = d2), then eq. 5 with the modified P1
  Eigen::Vector3d p1 = PaperCubicP1(p0, d2, p3, d1, t1);
  Eigen::Vector3d p2 = PaperCubicP2(p0, p1, p3, d2, t2);
  FittedCurve f;
  f.curve = Bezier({p0, p1, p2, p3});
  f.residual_m = PassThroughResidual(f.curve, {d1, d2}, {t1, t2});
  return f;
}

FittedCurve FitThrough(int order, const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                       const std::vector<Eigen::Vector3d>& desired_points,
                       const std::vector<double>& desired_t,
                       const std::vector<Eigen::Vector3d>* initial_interior) {
  // check the request
  if (order < 1) throw std::invalid_argument("FitThrough: order must be at least 1");
  if (desired_points.size() != desired_t.size()) {
    throw std::invalid_argument("FitThrough: desired_points and desired_t differ in size");
  }
  for (double t : desired_t) CheckT(t, "FitThrough");
  const int unknowns = order - 1;
  if (initial_interior && static_cast<int>(initial_interior->size()) != unknowns) {
    throw std::invalid_argument("FitThrough: initial_interior needs order - 1 points");
  }

  // initial interior points: given, or evenly spaced on the chord
  Eigen::MatrixXd x0(unknowns, 3);
  for (int j = 0; j < unknowns; ++j) {
    const Eigen::Vector3d chord = start + (end - start) * (j + 1.0) / order;
    const Eigen::Vector3d p = initial_interior ? (*initial_interior)[j] : chord;
    x0.row(j) = p.transpose();
  }

  // B(t_k) = sum_j b_{n,j}(t_k) P_j: the interior weights on the left, the rest on the right
  const int m = static_cast<int>(desired_t.size());
  Eigen::MatrixXd x = x0;
  if (m > 0 && unknowns > 0) {
    Eigen::MatrixXd a(m, unknowns);
    Eigen::MatrixXd rhs(m, 3);
    for (int k = 0; k < m; ++k) {
      const double t = desired_t[k];
      for (int j = 0; j < unknowns; ++j) a(k, j) = Bernstein(order, j + 1, t);
      rhs.row(k) = (desired_points[k] - Bernstein(order, 0, t) * start -
                    Bernstein(order, order, t) * end)
                       .transpose();
    }
    // minimum-norm least squares correction of the initial points
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(a);
    x = x0 + cod.solve(rhs - a * x0);
  }

  // the curve and how far it misses
  std::vector<Eigen::Vector3d> p;
  p.reserve(order + 1);
  p.push_back(start);
  for (int j = 0; j < unknowns; ++j) p.push_back(x.row(j).transpose());
  p.push_back(end);
  FittedCurve f;
  f.curve = Bezier(std::move(p));
  f.residual_m = PassThroughResidual(f.curve, desired_points, desired_t);
  return f;
}

}  // namespace legi::trajectory
