#include "legi/perception/cloud.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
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

void FlagDepthEdgesRow(const float* depth_m, int width, int height, int v, int u0, int u1,
                       float jump_per_m, int reach_px, uint8_t* flags_row) {
  const float* row = depth_m + static_cast<size_t>(v) * width;
  u0 = std::max(u0, 0);
  u1 = std::min(u1, width);
  // a neighbour n is evidence against z when it has depth and lies more than k z away
  auto differs = [jump_per_m](float z, float n) {
    return (n > 0.0f) & (std::abs(z - n) > jump_per_m * z);
  };
  for (int r = 1; r <= reach_px; ++r) {
    // along the column, when both neighbours are in the image
    if (v - r >= 0 && v + r < height) {
      const float* up = row - static_cast<ptrdiff_t>(r) * width;
      const float* down = row + static_cast<ptrdiff_t>(r) * width;
      for (int u = u0; u < u1; ++u) {
        const float z = row[u];
        flags_row[u] |= static_cast<uint8_t>(differs(z, up[u]) & differs(z, down[u]));
      }
    }
    // along the row
    const int a = std::max(u0, r), b = std::min(u1, width - r);
    for (int u = a; u < b; ++u) {
      const float z = row[u];
      flags_row[u] |= static_cast<uint8_t>(differs(z, row[u - r]) & differs(z, row[u + r]));
    }
  }
}

std::vector<uint8_t> DepthEdgeMask(const std::vector<float>& depth_m, int width, int height,
                                   double jump_per_m, int reach_px) {
  std::vector<uint8_t> mask(depth_m.size(), 0);
  if (static_cast<size_t>(width) * height != depth_m.size()) return mask;
  for (int v = 0; v < height; ++v) {
    FlagDepthEdgesRow(depth_m.data(), width, height, v, 0, width, static_cast<float>(jump_per_m),
                      reach_px, mask.data() + static_cast<size_t>(v) * width);
  }
  return mask;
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
