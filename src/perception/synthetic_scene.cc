#include "legi/perception/synthetic_scene.h"

#include <cmath>
#include <limits>

#include "legi/perception/perceive.h"

namespace legi::perception {

SceneBox BoxOnFloor(double x_m, double y_m, double sx_m, double sy_m, double sz_m, double yaw_rad,
                    double floor_z_m) {
  SceneBox b;
  b.center_m = Eigen::Vector3d(x_m, y_m, floor_z_m + sz_m / 2);
  b.size_m = Eigen::Vector3d(sx_m, sy_m, sz_m);
  b.yaw_rad = yaw_rad;
  return b;
}

Intrinsics PinholeIntrinsics(int width, int height, double fovy_deg) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fy = (height / 2.0) / std::tan(fovy_deg * M_PI / 180.0 / 2);
  k.fx = k.fy;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

Eigen::Isometry3d WeaverBodyFromOptical() { return BodyFromOptical(WeaverD435Pose()); }

DepthImage RayCast(const SyntheticScene& scene, const Intrinsics& k,
                   const Eigen::Isometry3d& body_from_optical, double max_range_m) {
  DepthImage img;
  img.intrinsics = k;
  img.body_from_optical = body_from_optical;
  img.depth_m.assign(static_cast<size_t>(k.width) * k.height, 0.0f);
  const Eigen::Matrix3d r = body_from_optical.linear();
  const Eigen::Vector3d origin = body_from_optical.translation();

  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      // ray with unit optical z, so that the hit's parameter is the planar depth
      Eigen::Vector3d dir = r * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double best = std::numeric_limits<double>::infinity();

      // floor
      if (dir.z() < -1e-12) best = (scene.floor_z_m - origin.z()) / dir.z();
      if (best < 0) best = std::numeric_limits<double>::infinity();

      // boxes: slabs in each box's own frame
      for (const SceneBox& b : scene.boxes) {
        double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
        Eigen::Vector3d o = origin - b.center_m;
        Eigen::Vector3d lo(c * o.x() + s * o.y(), -s * o.x() + c * o.y(), o.z());
        Eigen::Vector3d ld(c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y(), dir.z());
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3 && t0 <= t1; ++a) {
          double h = b.size_m[a] / 2;
          if (std::abs(ld[a]) < 1e-15) {
            if (std::abs(lo[a]) > h) t0 = 1, t1 = 0;
            continue;
          }
          double ta = (-h - lo[a]) / ld[a], tb = (h - lo[a]) / ld[a];
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
        }
        if (t0 <= t1 && t0 > 0) best = std::min(best, t0);
      }
      if (best * dir.norm() <= max_range_m) {
        img.depth_m[static_cast<size_t>(v) * k.width + u] = static_cast<float>(best);
      }
    }
  }
  return img;
}

}  // namespace legi::perception
