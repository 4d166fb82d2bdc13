// Bezier curves of any order in 3D, and the paper's modified control points (its equations 3 to
// 5) with a general pass-through fit where the paper's sequential formula is only approximate.
//
// Positions in metre; the curve parameter t is in [0, 1].
#pragma once

#include <Eigen/Core>
#include <vector>

namespace legi::trajectory {

// the binomial coefficient n over k, and the Bernstein basis polynomial b_{n,i}(t)
double Binomial(int n, int k);
double Bernstein(int n, int i, double t);

class Bezier {
 public:
  Bezier() = default;
  // order n = control_points.size() - 1; throws std::invalid_argument when empty
  explicit Bezier(std::vector<Eigen::Vector3d> control_points);

  int order() const { return static_cast<int>(points_.size()) - 1; }
  const std::vector<Eigen::Vector3d>& control_points() const { return points_; }
  const Eigen::Vector3d& start() const { return points_.front(); }
  const Eigen::Vector3d& end() const { return points_.back(); }

  // B(t) in Bernstein form: sum_i C(n, i) (1 - t)^(n - i) t^i P_i
  Eigen::Vector3d Evaluate(double t) const;
  // B(t) by de Casteljau's repeated linear interpolation
  Eigen::Vector3d DeCasteljau(double t) const;
  // the k-th derivative d^k B / dt^k at t (zero for k > order)
  Eigen::Vector3d Derivative(double t, int k = 1) const;
  // the hodograph: the curve of order n - 1 that is dB/dt (order 0 at zero for a point)
  Bezier Hodograph() const;

 private:
  std::vector<Eigen::Vector3d> points_;
};

// Paper eq. 3: the quadratic's P1 so that B(t) = desired (t in (0, 1)).
Eigen::Vector3d PaperQuadraticP1(const Eigen::Vector3d& p0, const Eigen::Vector3d& p2,
                                 const Eigen::Vector3d& desired, double t);
// Paper eq. 4: the cubic's P1 so that B(t) = desired, from the original P0, P2, P3.
Eigen::Vector3d PaperCubicP1(const Eigen::Vector3d& p0, const Eigen::Vector3d& p2,
                             const Eigen::Vector3d& p3, const Eigen::Vector3d& desired, double t);
// Paper eq. 5: the cubic's P2 so that B(t) = desired, from P0, the modified P1 and P3.
Eigen::Vector3d PaperCubicP2(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1_hat,
                             const Eigen::Vector3d& p3, const Eigen::Vector3d& desired, double t);

// A curve fitted through desired points, with how far it misses them.
struct FittedCurve {
  Bezier curve;
  double residual_m = 0;  // metre: max over k of |B(t_k) - desired_k|
};

// The paper's quadratic: P0, P2 fixed, P1 from eq. 3 (passes exactly through desired at t).
FittedCurve PaperQuadratic(const Eigen::Vector3d& p0, const Eigen::Vector3d& desired, double t,
                           const Eigen::Vector3d& p2);
// The paper's cubic, sequentially as it writes it: the control points P1 = d1, P2 = d2 are the
// desired points; P1 is modified by eq. 4 (for d1 at t1, with the original P2), then P2 by eq. 5
// (for d2 at t2, with the modified P1). It passes through d2 at t2; d1 is missed in general by
// the reported residual, because P2 moved after P1 was computed.
FittedCurve PaperCubic(const Eigen::Vector3d& p0, const Eigen::Vector3d& d1, double t1,
                       const Eigen::Vector3d& d2, double t2, const Eigen::Vector3d& p3);

// General pass-through fit of an order-n curve from start to end: the n - 1 interior control
// points are solved so that B(t_k) = desired_k. Square system: exact (when not singular);
// more points than unknowns: least squares; fewer: the solution closest to the initial interior
// points (default: evenly spaced on the straight line, i.e. the degree-elevated segment).
// Throws std::invalid_argument on order < 1, mismatched sizes or t outside [0, 1].
FittedCurve FitThrough(int order, const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                       const std::vector<Eigen::Vector3d>& desired_points,
                       const std::vector<double>& desired_t,
                       const std::vector<Eigen::Vector3d>* initial_interior = nullptr);

// max over k of |curve(t_k) - desired_k| (metre)
double PassThroughResidual(const Bezier& curve, const std::vector<Eigen::Vector3d>& desired_points,
                           const std::vector<double>& desired_t);

}  // namespace legi::trajectory
