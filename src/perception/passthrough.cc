// Passthrough, the fast pipeline's first stage (fast_stages.h): a depth frame back-projected,
// or a cloud transformed, a row at a time through vectorised loops, into the body-frame points
// inside the workspace.
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fast_stages.h"
#include "legi/common/vectorize.h"

namespace legi::perception::internal {
namespace {

// pixel window that can see the workspace, and the depth range the workspace can have
struct Window {
  int u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // pixel, [u0, u1) x [v0, v1)
  float z_min_m = 0, z_max_m = std::numeric_limits<float>::infinity();
};

Window PixelWindow(const Intrinsics& k, const Eigen::Isometry3d& body_from_optical,
                   const Workspace& w) {
  // the workspace's corners in the optical frame
  Window win{0, k.width, 0, k.height};
  Eigen::Isometry3d optical_from_body = body_from_optical.inverse();
  double u_lo = 1e300, u_hi = -1e300, v_lo = 1e300, v_hi = -1e300, z_lo = 1e300, z_hi = -1e300;
  bool all_in_front = true;
  for (int c = 0; c < 8; ++c) {
    Eigen::Vector3d corner(c & 1 ? w.x_max_m : w.x_min_m, c & 2 ? w.y_max_m : w.y_min_m,
                           c & 4 ? w.z_max_m : w.z_min_m);
    Eigen::Vector3d q = optical_from_body * corner;
    z_lo = std::min(z_lo, q.z());
    z_hi = std::max(z_hi, q.z());
    if (q.z() <= 1e-6) {
      all_in_front = false;
      continue;
    }
    u_lo = std::min(u_lo, k.fx * q.x() / q.z() + k.cx);
    u_hi = std::max(u_hi, k.fx * q.x() / q.z() + k.cx);
    v_lo = std::min(v_lo, k.fy * q.y() / q.z() + k.cy);
    v_hi = std::max(v_hi, k.fy * q.y() / q.z() + k.cy);
  }

  // the workspace is convex: its image lies inside its corners' image (when all are in front)
  win.z_min_m = static_cast<float>(std::max(0.0, z_lo));
  win.z_max_m = static_cast<float>(z_hi);
  if (all_in_front) {
    win.u0 = std::clamp(static_cast<int>(std::floor(u_lo)), 0, k.width);
    win.u1 = std::clamp(static_cast<int>(std::ceil(u_hi)) + 1, 0, k.width);
    win.v0 = std::clamp(static_cast<int>(std::floor(v_lo)), 0, k.height);
    win.v1 = std::clamp(static_cast<int>(std::ceil(v_hi)) + 1, 0, k.height);
  }
  return win;
}

// One image row's rays in the body frame and the passthrough's bounds: the pixel with ray
// parameter a and depth d is at d * (a * c0 + r) + t.
struct RowRays {
  float c0x, c0y, c0z;  // the optical x axis in the body frame
  float rx, ry, rz;     // the row's part of the ray: b_v * optical y + optical z
  float tx, ty, tz;     // the camera's position
  float z_lo, z_hi;     // the depth range that can reach the workspace
  float lo_x, lo_y, lo_z, hi_x, hi_y, hi_z;  // the workspace
};

// The m pixels (depth d, ray parameter a, flying-pixel flag e) in the body frame, and 1 in
// keep[j] for those in the workspace that are not flying (depth out of range, 0 and NaN are
// out); returns how many in the workspace are flying. No branch and no aliasing, so that it
// vectorises: this loop is most of the passthrough's arithmetic.
LEGI_TARGET_CLONES_AVX2 int RowToBody(const RowRays& k, int m, const float* __restrict d,
                                      const float* __restrict a, const uint8_t* __restrict e,
                                      float* __restrict x, float* __restrict y,
                                      float* __restrict z, int32_t* __restrict keep) {
  const RowRays r = k;
  int flying_inside = 0;
  for (int j = 0; j < m; ++j) {
    const float qx = d[j] * (a[j] * r.c0x + r.rx) + r.tx;
    const float qy = d[j] * (a[j] * r.c0y + r.ry) + r.ty;
    const float qz = d[j] * (a[j] * r.c0z + r.rz) + r.tz;
    x[j] = qx;
    y[j] = qy;
    z[j] = qz;
    const int32_t inside = (d[j] >= r.z_lo) & (d[j] <= r.z_hi) & (qx >= r.lo_x) &
                           (qx <= r.hi_x) & (qy >= r.lo_y) & (qy <= r.hi_y) & (qz >= r.lo_z) &
                           (qz <= r.hi_z);
    const int32_t flying = e[j] != 0;
    flying_inside += inside & flying;
    keep[j] = inside & (flying ^ 1);
  }
  return flying_inside;
}

// A rigid map of optical-frame points to the body frame, and the workspace there.
struct PointMap {
  float r[3][3];  // rotation, row-major
  float t[3];     // translation
  float lo[3], hi[3];  // the workspace's bounds
};

// The m points (optical frame: ox, oy, oz; NaN for a hole; flying-pixel flag e) in the body
// frame, and 1 in keep[j] for those in the workspace that are not flying (a NaN is in no
// workspace); returns how many in the workspace are flying. As RowToBody: no branch, no
// aliasing, it vectorises.
LEGI_TARGET_CLONES_AVX2 int PointsToBody(const PointMap& k, int m, const float* __restrict ox,
                                         const float* __restrict oy, const float* __restrict oz,
                                         const uint8_t* __restrict e, float* __restrict x,
                                         float* __restrict y, float* __restrict z,
                                         int32_t* __restrict keep) {
  const PointMap c = k;
  int flying_inside = 0;
  for (int j = 0; j < m; ++j) {
    const float qx = c.r[0][0] * ox[j] + c.r[0][1] * oy[j] + c.r[0][2] * oz[j] + c.t[0];
    const float qy = c.r[1][0] * ox[j] + c.r[1][1] * oy[j] + c.r[1][2] * oz[j] + c.t[1];
    const float qz = c.r[2][0] * ox[j] + c.r[2][1] * oy[j] + c.r[2][2] * oz[j] + c.t[2];
    x[j] = qx;
    y[j] = qy;
    z[j] = qz;
    const int32_t inside = (qx >= c.lo[0]) & (qx <= c.hi[0]) & (qy >= c.lo[1]) &
                           (qy <= c.hi[1]) & (qz >= c.lo[2]) & (qz <= c.hi[2]);
    const int32_t flying = e[j] != 0;
    flying_inside += inside & flying;
    keep[j] = inside & (flying ^ 1);
  }
  return flying_inside;
}

}  // namespace

void FaultIn(void* data, size_t bytes) {
  const uintptr_t page = static_cast<uintptr_t>(::sysconf(_SC_PAGESIZE));
  const uintptr_t a = reinterpret_cast<uintptr_t>(data), b = a + bytes;
  const uintptr_t first = (a + page - 1) / page * page, end = b / page * page;
  if (first >= end) return;
#ifdef MADV_POPULATE_WRITE
  if (::madvise(reinterpret_cast<void*>(first), end - first, MADV_POPULATE_WRITE) == 0) return;
#endif
  for (uintptr_t p = first; p < end; p += page) *reinterpret_cast<volatile char*>(p) = 0;
}

void Passthrough::Reserve(const Intrinsics& intrinsics) {
  const int w = std::max(intrinsics.width, 0), h = std::max(intrinsics.height, 0);
  cropped_.Reserve(static_cast<size_t>(w) * h, true);
  Rows(w);
  row_d_.resize(w);
  row_a_.resize(w);
  row_e_.resize(w);
}

void Passthrough::Reserve(const Cloud& like) {
  cropped_.Reserve(like.points.size(), true);
  if (like.organized() && p_.edge_filter) cloud_depth_.Reserve(like.size(), true);
  Rows(std::max(like.width, 1024));
}


// the kept ones of the m points in row_x_, row_y_, row_z_ (row_keep_) appended to the cropped
// points from n on; returns the new count. They come in long spans (the workspace's image,
// less the odd flying pixel): copied span by span
size_t Passthrough::AppendKept(int m, size_t n) {
  for (int j = 0; j < m;) {
    while (j < m && !row_keep_[j]) ++j;
    const int j0 = j;
    while (j < m && row_keep_[j]) ++j;
    std::copy(row_x_.begin() + j0, row_x_.begin() + j, cropped_.x.data() + n);
    std::copy(row_y_.begin() + j0, row_y_.begin() + j, cropped_.y.data() + n);
    std::copy(row_z_.begin() + j0, row_z_.begin() + j, cropped_.z.data() + n);
    n += j - j0;
  }
  return n;
}

// passthrough: a depth frame to body-frame points inside the workspace
void Passthrough::CropDepth(const DepthImage& depth) {
  const Intrinsics& k = depth.intrinsics;
  const Workspace& w = p_.workspace;
  Window win = PixelWindow(k, depth.body_from_optical, w);
  Eigen::Matrix3f r = depth.body_from_optical.linear().cast<float>();
  Eigen::Vector3f t = depth.body_from_optical.translation().cast<float>();
  Eigen::Array3f lo(w.x_min_m, w.y_min_m, w.z_min_m), hi(w.x_max_m, w.y_max_m, w.z_max_m);
  cropped_.Reserve(static_cast<size_t>(std::max(0, win.u1 - win.u0)) *
                   std::max(0, win.v1 - win.v0));
  size_t n = 0;

  // ray of pixel (u, v) in the body frame is a_u * r.col(0) + b_v * r.col(1) + r.col(2)
  column_a_.resize(k.width);
  for (int u = 0; u < k.width; ++u) column_a_[u] = static_cast<float>((u - k.cx) / k.fx);
  RowRays ray;
  ray.c0x = r(0, 0);
  ray.c0y = r(1, 0);
  ray.c0z = r(2, 0);
  ray.tx = t.x();
  ray.ty = t.y();
  ray.tz = t.z();
  ray.z_lo = win.z_min_m;
  ray.z_hi = win.z_max_m;
  ray.lo_x = lo.x();
  ray.lo_y = lo.y();
  ray.lo_z = lo.z();
  ray.hi_x = hi.x();
  ray.hi_y = hi.y();
  ray.hi_z = hi.z();
  const float jump = static_cast<float>(p_.edge_jump_per_m);
  edge_row_.assign(k.width, 0);
  row_x_.resize(k.width);
  row_y_.resize(k.width);
  row_z_.resize(k.width);
  row_keep_.resize(k.width);
  if (p_.pixel_stride > 1) {
    row_d_.resize(k.width);
    row_a_.resize(k.width);
    row_e_.resize(k.width);
  }
  int dropped = 0;
  for (int v = win.v0; v < win.v1; v += p_.pixel_stride) {
    // flying pixels of this row (flags stay 0 with the filter off)
    if (p_.edge_filter) {
      std::fill(edge_row_.begin() + win.u0, edge_row_.begin() + win.u1, 0);
      FlagDepthEdgesRow(depth.depth_m.data(), k.width, k.height, v, win.u0, win.u1, jump,
                        p_.edge_reach_px, edge_row_.data());
    }
    const Eigen::Vector3f row = static_cast<float>((v - k.cy) / k.fy) * r.col(1) + r.col(2);
    ray.rx = row.x();
    ray.ry = row.y();
    ray.rz = row.z();
    const float* d_row = depth.depth_m.data() + static_cast<size_t>(v) * k.width;

    // the pixels of this row that are used, contiguous (gathered when pixels are skipped)
    const float *d_use = d_row + win.u0, *a_use = column_a_.data() + win.u0;
    const uint8_t* e_use = edge_row_.data() + win.u0;
    int m = win.u1 - win.u0;
    if (p_.pixel_stride > 1) {
      m = 0;
      for (int u = win.u0; u < win.u1; u += p_.pixel_stride, ++m) {
        row_d_[m] = d_row[u];
        row_a_[m] = column_a_[u];
        row_e_[m] = edge_row_[u];
      }
      d_use = row_d_.data();
      a_use = row_a_.data();
      e_use = row_e_.data();
    }

    // the row in the body frame and what the passthrough keeps of it
    dropped += RowToBody(ray, m, d_use, a_use, e_use, row_x_.data(), row_y_.data(), row_z_.data(),
                         row_keep_.data());
    n = AppendKept(m, n);
  }
  cropped_.n = n;
  edge_dropped_ = dropped;
}

// passthrough: an optical-frame cloud to body-frame points inside the workspace, a row (or a
// chunk) at a time through the vectorised transform, as depth frames
void Passthrough::CropCloud(const Cloud& cloud, const Eigen::Isometry3d& body_from_optical) {
  const Workspace& w = p_.workspace;
  PointMap map;
  const Eigen::Matrix3f r = body_from_optical.linear().cast<float>();
  const Eigen::Vector3f t = body_from_optical.translation().cast<float>();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) map.r[i][j] = r(i, j);
    map.t[i] = t[i];
  }
  const double lo[3] = {w.x_min_m, w.y_min_m, w.z_min_m};
  const double hi[3] = {w.x_max_m, w.y_max_m, w.z_max_m};
  for (int i = 0; i < 3; ++i) {
    map.lo[i] = static_cast<float>(lo[i]);
    map.hi[i] = static_cast<float>(hi[i]);
  }
  cropped_.Reserve(cloud.points.size());
  size_t n = 0;
  int dropped = 0;

  // m points, every step-th from `first`, with their flying-pixel flags
  auto take = [&](const Eigen::Vector3f* first, int m, int step, const uint8_t* flying) {
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector3f& o = first[static_cast<size_t>(j) * step];
      row_ox_[j] = o.x();
      row_oy_[j] = o.y();
      row_oz_[j] = o.z();
    }
    dropped += PointsToBody(map, m, row_ox_.data(), row_oy_.data(), row_oz_.data(), flying,
                            row_x_.data(), row_y_.data(), row_z_.data(), row_keep_.data());
    n = AppendKept(m, n);
  };

  // organized clouds: the depth-edge filter on their z, pixels skipped as in depth frames
  const bool organized = cloud.organized() &&
                         static_cast<size_t>(cloud.width) * cloud.height == cloud.points.size();
  const int step = p_.pixel_stride;
  if (organized && (step > 1 || p_.edge_filter)) {
    const int width = cloud.width, height = cloud.height;
    if (p_.edge_filter) {
      cloud_depth_.Reserve(cloud.points.size());
      for (size_t i = 0; i < cloud.points.size(); ++i) {
        const float z = cloud.points[i].z();
        cloud_depth_[i] = Valid(cloud.points[i]) && z > 0 ? z : 0.0f;
      }
    }
    const int m = (width + step - 1) / step;
    Rows(m);
    edge_row_.assign(width, 0);
    row_e_.resize(m);
    const float jump = static_cast<float>(p_.edge_jump_per_m);
    for (int v = 0; v < height; v += step) {
      if (p_.edge_filter) {
        std::fill(edge_row_.begin(), edge_row_.end(), 0);
        FlagDepthEdgesRow(cloud_depth_.data(), width, height, v, 0, width, jump,
                          p_.edge_reach_px, edge_row_.data());
      }
      const uint8_t* flying = edge_row_.data();
      if (step > 1) {
        for (int j = 0; j < m; ++j) row_e_[j] = edge_row_[static_cast<size_t>(j) * step];
        flying = row_e_.data();
      }
      take(cloud.points.data() + static_cast<size_t>(v) * width, m, step, flying);
    }
  } else {
    // every point, in chunks
    constexpr int kChunk = 1024;
    Rows(kChunk);
    row_e_.assign(kChunk, 0);
    for (size_t i = 0; i < cloud.points.size(); i += kChunk) {
      const int m = static_cast<int>(std::min<size_t>(kChunk, cloud.points.size() - i));
      take(cloud.points.data() + i, m, 1, row_e_.data());
    }
  }
  cropped_.n = n;
  edge_dropped_ = dropped;
}

// the row buffers for m points
void Passthrough::Rows(int m) {
  for (std::vector<float>* b : {&row_ox_, &row_oy_, &row_oz_, &row_x_, &row_y_, &row_z_}) {
    b->resize(m);
  }
  row_keep_.resize(m);
}

}  // namespace legi::perception::internal
