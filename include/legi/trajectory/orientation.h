// Tip orientation: spherical linear interpolation between unit quaternions.
#pragma once

#include <Eigen/Geometry>

namespace legi::trajectory {

// q(u) from `from` (u = 0) to `to` (u = 1) along the short arc at constant angular rate; the
// result has unit norm (inputs are normalised; u is clamped to [0, 1]).
Eigen::Quaterniond Slerp(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to, double u);

// the angle of the short-arc rotation from `from` to `to` (radian, in [0, pi])
double ShortArcAngle(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to);

// the rotation axis of the short arc from `from` to `to`, in the world frame (zero when none)
Eigen::Vector3d ShortArcAxis(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to);

}  // namespace legi::trajectory
