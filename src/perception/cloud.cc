#include "legi/perception/cloud.h"

#include <limits>

namespace legi::perception {

size_t CountValid(const Cloud& cloud) {
  size_t n = 0;
  for (const Eigen::Vector3f& p : cloud.points) n += Valid(p);
  return n;
}

Cloud CloudFromDepth(const DepthImage& depth) {
  const Intrinsics& k = depth.intrinsics;
  Cloud cloud;
  cloud.width = k.width;
  cloud.height = k.height;
  cloud.points.assign(static_cast<size_t>(k.width) * k.height,
                      Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));

  // back-project every valid pixel along its ray
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      float d = depth.at(u, v);
      if (!(d > 0) || !std::isfinite(d)) continue;
      cloud.points[static_cast<size_t>(v) * k.width + u] =
          Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx) * d,
                          static_cast<float>((v - k.cy) / k.fy) * d, d);
    }
  }
  return cloud;
}

Cloud Transformed(const Cloud& cloud, const Eigen::Isometry3d& to_from) {
  Eigen::Isometry3f t = to_from.cast<float>();
  Cloud out = cloud;
  for (Eigen::Vector3f& p : out.points) {
    if (Valid(p)) p = t * p;
  }
  return out;
}

}  // namespace legi::perception
