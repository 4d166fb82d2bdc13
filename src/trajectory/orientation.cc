#include "legi/trajectory/orientation.h"

#include <algorithm>
#include <cmath>

namespace legi::trajectory {

namespace {

// `to` on the same hemisphere as `from` (q and -q are the same rotation)
Eigen::Quaterniond SameHemisphere(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to) {
  if (from.dot(to) < 0) return Eigen::Quaterniond(-to.w(), -to.x(), -to.y(), -to.z());
  return to;
}

}  // namespace

Eigen::Quaterniond Slerp(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to, double u) {
  u = std::clamp(u, 0.0, 1.0);
  const Eigen::Quaterniond a = from.normalized();
  const Eigen::Quaterniond b = SameHemisphere(a, to.normalized());
  // angle between them on the unit sphere of quaternions
  const double c = std::clamp(a.dot(b), -1.0, 1.0);
  const double theta = std::acos(c);
  Eigen::Vector4d v;
  if (theta < 1e-9) {
    // nearly equal: linear interpolation is exact to rounding
    v = (1 - u) * a.coeffs() + u * b.coeffs();
  } else {
    const double s = std::sin(theta);
    v = std::sin((1 - u) * theta) / s * a.coeffs() + std::sin(u * theta) / s * b.coeffs();
  }
  Eigen::Quaterniond q;
  q.coeffs() = v.normalized();
  return q;
}

double ShortArcAngle(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to) {
  const double c = std::abs(from.normalized().dot(to.normalized()));
  return 2 * std::acos(std::min(1.0, c));
}

Eigen::Vector3d ShortArcAxis(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to) {
  const Eigen::Quaterniond a = from.normalized();
  const Eigen::Quaterniond d = SameHemisphere(Eigen::Quaterniond::Identity(),
                                              to.normalized() * a.conjugate());
  const Eigen::Vector3d v = d.vec();
  if (v.norm() < 1e-15) return Eigen::Vector3d::Zero();
  return v.normalized();
}

}  // namespace legi::trajectory
