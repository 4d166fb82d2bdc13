// The ground plane, the fast pipeline's third stage (fast_stages.h): RANSAC on the voxels for
// the lowest near-level plane, refit by least squares.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fast_stages.h"
#include "legi/common/rng.h"

namespace legi::perception::internal {
namespace {

// within thr of the plane m (normal, offset)
bool OnPlane(const Eigen::Vector4f& m, float x, float y, float z, float thr) {
  return std::abs(m[0] * x + m[1] * y + m[2] * z + m[3]) <= thr;
}

}  // namespace

// RANSAC on the voxels in `subset`: the plane near level with the most inliers, refit by least
// squares on them (as PCL's optimizeCoefficients); false when it has too few
bool GroundRansac::FitPlane(const std::vector<Eigen::Vector3f>& voxels,
                            const std::vector<int32_t>& subset, Eigen::Vector4f* plane,
                            int* inliers_out) {
  size_t n = subset.size();
  *inliers_out = 0;
  if (n < 3) return false;
  vx_.resize(n);
  vy_.resize(n);
  vz_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    vx_[i] = voxels[subset[i]].x();
    vy_[i] = voxels[subset[i]].y();
    vz_[i] = voxels[subset[i]].z();
  }
  const float thr = static_cast<float>(p_.ground_distance_m);
  const double cos_tilt = std::cos(p_.ground_max_tilt_rad);
  auto count = [&](const Eigen::Vector4f& m) {
    int c = 0;
    for (size_t i = 0; i < n; ++i) c += OnPlane(m, vx_[i], vy_[i], vz_[i], thr);
    return c;
  };

  // samples of three voxels; the plane through them must be near level
  Rng rng(p_.ground_seed);
  auto pick = [&] { return static_cast<size_t>(rng.UniformInt(n)); };
  Eigen::Vector4f best(0, 0, 1, 0);
  int best_count = 0;
  double needed = p_.ground_max_iterations;
  int valid_samples = 0;
  for (int tries = 0; valid_samples < needed && tries < 10 * p_.ground_max_iterations; ++tries) {
    size_t a = pick(), b = pick(), c = pick();
    if (a == b || b == c || a == c) continue;
    Eigen::Vector3f pa(vx_[a], vy_[a], vz_[a]), pb(vx_[b], vy_[b], vz_[b]);
    Eigen::Vector3f pc(vx_[c], vy_[c], vz_[c]);
    Eigen::Vector3f nrm = (pb - pa).cross(pc - pa);
    float len = nrm.norm();
    if (len < 1e-9f) continue;
    nrm /= len;
    if (nrm.z() < 0) nrm = -nrm;
    if (nrm.z() < cos_tilt) continue;
    ++valid_samples;
    Eigen::Vector4f m(nrm.x(), nrm.y(), nrm.z(), -nrm.dot(pa));
    int inliers = count(m);
    if (inliers > best_count) {
      best_count = inliers;
      best = m;
      double w3 = std::pow(static_cast<double>(inliers) / n, 3);
      needed = w3 >= 1 ? 1
                        : std::min<double>(p_.ground_max_iterations,
                                           std::log(1 - p_.ground_probability) /
                                               std::log(1 - w3));
    }
  }
  *inliers_out = best_count;
  if (best_count < p_.ground_min_points) return false;
  *plane = Refit(best, n);
  return true;
}

// the least-squares plane through the inliers of `plane` among the n voxels in vx_, vy_, vz_,
// when it is near level; `plane` itself otherwise
Eigen::Vector4f GroundRansac::Refit(const Eigen::Vector4f& plane, size_t n) const {
  const float thr = static_cast<float>(p_.ground_distance_m);
  const double cos_tilt = std::cos(p_.ground_max_tilt_rad);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int m = 0;
  for (size_t i = 0; i < n; ++i) {
    if (OnPlane(plane, vx_[i], vy_[i], vz_[i], thr)) {
      mean += Eigen::Vector3d(vx_[i], vy_[i], vz_[i]);
      ++m;
    }
  }
  mean /= m;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    if (OnPlane(plane, vx_[i], vy_[i], vz_[i], thr)) {
      Eigen::Vector3d e = Eigen::Vector3d(vx_[i], vy_[i], vz_[i]) - mean;
      cov += e * e.transpose();
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d nrm = eig.eigenvectors().col(0);
  if (nrm.z() < 0) nrm = -nrm;
  if (nrm.z() >= cos_tilt) return Eigen::Vector4f(nrm.x(), nrm.y(), nrm.z(), -nrm.dot(mean));
  return plane;
}

bool GroundRansac::Fit(const std::vector<Eigen::Vector3f>& voxels, std::vector<int32_t>* label,
                       Detection* d) {
  const float thr = static_cast<float>(p_.ground_distance_m);
  auto height = [&](const Eigen::Vector4f& m, size_t i) {
    return m.head<3>().dot(voxels[i]) + m[3];
  };
  std::vector<int32_t> subset(voxels.size());
  for (size_t i = 0; i < subset.size(); ++i) subset[i] = static_cast<int32_t>(i);
  Eigen::Vector4f plane;
  int inliers = 0;
  bool found = false;
  for (int attempt = 0; attempt < 3; ++attempt) {
    Eigen::Vector4f candidate;
    int count = 0;
    if (!FitPlane(voxels, subset, &candidate, &count)) {
      if (!found) inliers = count;
      break;
    }
    plane = candidate;
    found = true;
    std::vector<int32_t> below;
    for (size_t i = 0; i < voxels.size(); ++i) {
      if (height(plane, i) < -2 * thr) below.push_back(static_cast<int32_t>(i));
    }
    if (static_cast<int>(below.size()) < p_.ground_min_points) break;
    subset.swap(below);
  }
  if (!found) {
    std::ostringstream why;
    why << "no plane within " << p_.ground_max_tilt_rad * 180 / M_PI << " deg of level with at"
        << " least " << p_.ground_min_points << " voxels (best " << inliers << " of "
        << voxels.size() << ")";
    d->failure = why.str();
    return false;
  }

  // label ground and the rest
  label->assign(voxels.size(), kUnclustered);
  inliers = 0;
  for (size_t i = 0; i < voxels.size(); ++i) {
    if (std::abs(height(plane, i)) <= thr) {
      (*label)[i] = kGroundLabel;
      ++inliers;
    }
  }
  d->ground_found = true;
  d->ground.normal_up = plane.head<3>().cast<double>();
  d->ground.offset_m = plane[3];
  d->ground_inliers = inliers;
  return true;
}

}  // namespace legi::perception::internal
