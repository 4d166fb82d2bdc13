#include "legi/perception/cloud.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "legi/common/vectorize.h"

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

namespace {

// a neighbour n is evidence against z when it has depth and lies more than k z away
inline int Differs(float z, float n, float jump_per_m) {
  return (n > 0.0f) & (std::abs(z - n) > jump_per_m * z);
}

// FlagDepthEdgesRow for reach R, columns [a, b) with all their neighbours in the image: every
// test in one pass (the row loaded once and the flags written once; it vectorises)
template <int R>
inline void FlagDepthEdgesInterior(const float* __restrict row, ptrdiff_t stride, int a, int b,
                                   float jump_per_m, uint8_t* __restrict flags_row) {
  for (int u = a; u < b; ++u) {
    const float z = row[u];
    int f = 0;
    for (int r = 1; r <= R; ++r) {
      f |= Differs(z, row[u - r], jump_per_m) & Differs(z, row[u + r], jump_per_m);
      f |= Differs(z, row[u - r * stride], jump_per_m) &
           Differs(z, row[u + r * stride], jump_per_m);
    }
    flags_row[u] |= static_cast<uint8_t>(f);
  }
}

// the reaches it is built for, one function each (target_clones takes no templates in Clang)
LEGI_TARGET_CLONES_AVX2 void FlagDepthEdgesInterior1(const float* row, ptrdiff_t stride, int a,
                                                     int b, float jump_per_m, uint8_t* flags_row) {
  FlagDepthEdgesInterior<1>(row, stride, a, b, jump_per_m, flags_row);
}

LEGI_TARGET_CLONES_AVX2 void FlagDepthEdgesInterior2(const float* row, ptrdiff_t stride, int a,
                                                     int b, float jump_per_m, uint8_t* flags_row) {
  FlagDepthEdgesInterior<2>(row, stride, a, b, jump_per_m, flags_row);
}

// the same, one reach at a time, for any columns [u0, u1)
void FlagDepthEdgesAnyColumns(const float* row, int width, int height, int v, int u0, int u1,
                              float jump_per_m, int reach_px, uint8_t* flags_row) {
  for (int r = 1; r <= reach_px; ++r) {
    // along the column, when both neighbours are in the image
    if (v - r >= 0 && v + r < height) {
      const float* up = row - static_cast<ptrdiff_t>(r) * width;
      const float* down = row + static_cast<ptrdiff_t>(r) * width;
      for (int u = u0; u < u1; ++u) {
        const float z = row[u];
        flags_row[u] |=
            static_cast<uint8_t>(Differs(z, up[u], jump_per_m) & Differs(z, down[u], jump_per_m));
      }
    }
    // along the row
    const int a = std::max(u0, r), b = std::min(u1, width - r);
    for (int u = a; u < b; ++u) {
      const float z = row[u];
      flags_row[u] |= static_cast<uint8_t>(Differs(z, row[u - r], jump_per_m) &
                                           Differs(z, row[u + r], jump_per_m));
    }
  }
}

}  // namespace

void FlagDepthEdgesRow(const float* depth_m, int width, int height, int v, int u0, int u1,
                       float jump_per_m, int reach_px, uint8_t* flags_row) {
  const float* row = depth_m + static_cast<size_t>(v) * width;
  u0 = std::max(u0, 0);
  u1 = std::min(u1, width);

  // the usual reaches, away from the image's border, in one pass; the rest reach by reach
  const int a = std::clamp(reach_px, u0, u1), b = std::clamp(width - reach_px, a, u1);
  const bool rows_inside = v - reach_px >= 0 && v + reach_px < height;
  if (rows_inside && (reach_px == 1 || reach_px == 2) && a < b) {
    if (reach_px == 1) {
      FlagDepthEdgesInterior1(row, width, a, b, jump_per_m, flags_row);
    } else {
      FlagDepthEdgesInterior2(row, width, a, b, jump_per_m, flags_row);
    }
    FlagDepthEdgesAnyColumns(row, width, height, v, u0, a, jump_per_m, reach_px, flags_row);
    FlagDepthEdgesAnyColumns(row, width, height, v, b, u1, jump_per_m, reach_px, flags_row);
    return;
  }
  FlagDepthEdgesAnyColumns(row, width, height, v, u0, u1, jump_per_m, reach_px, flags_row);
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
