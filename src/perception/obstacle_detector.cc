// The fast pipeline: the paper's stages on plain arrays, without PCL copies.
#include <Eigen/Eigenvalues>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "legi/common/rng.h"
#include "legi/common/vectorize.h"
#include "legi/perception/obstacle_detector.h"
#include "stages.h"

namespace legi::perception {
namespace {

using internal::StageLog;

constexpr size_t kMaxGridCells = size_t{1} << 24;  // 16 M voxels (64 MiB of slot indices)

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

// The pages of [data, data + bytes) mapped in now, in one call rather than a fault each
// (madvise MADV_POPULATE_WRITE, Linux 5.14; before it, a write to each page).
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

// An array that grows without initialising what it holds (a std::vector zero-fills it): a
// buffer sized for a whole frame then costs page faults only where a frame writes into it, or,
// with `fault_in`, all of them now. Reserve keeps nothing of what it held.
template <typename T>
class Scratch {
 public:
  void Reserve(size_t n, bool fault_in = false) {
    if (n <= capacity_) return;
    data_.reset(new T[n]);  // default-initialised: as the allocator gives it
    capacity_ = n;
    if (fault_in) FaultIn(data_.get(), n * sizeof(T));
  }
  T* data() { return data_.get(); }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<T[]> data_;
  size_t capacity_ = 0;
};

}  // namespace

struct ObstacleDetector::Impl {
  PerceptionParams p;

  // passthrough output, body frame, as three arrays (the loops over them vectorise), and the
  // voxel cell of each point
  Scratch<float> cropped_x, cropped_y, cropped_z;
  Scratch<int32_t> cropped_cell;
  std::vector<float> column_a;  // (u - cx) / fx of each image column
  std::vector<uint8_t> edge_row;   // flying-pixel flags of one image row
  std::vector<float> row_x, row_y, row_z;  // one image row in the body frame
  std::vector<int32_t> row_keep;           // 1: inside the workspace and not flying
  std::vector<float> row_d, row_a;         // depth and ray of the used pixels of a row
  std::vector<uint8_t> row_e;              // and their flying-pixel flags
  std::vector<float> row_ox, row_oy, row_oz;  // a cloud's points of a row (or a chunk), optical
  Scratch<float> cloud_depth;  // optical z of an organized cloud (0: no point)
  size_t n_cropped = 0;
  int edge_dropped = 0;            // pixels in the workspace the depth-edge filter removed

  // dense voxel grid over the workspace, padded by the cluster reach: cell -> slot (-1 empty);
  // cell (x, y, z) is at (x * nz + z) * ny + y: y (an image row, across) is the fastest, so that
  // the voxels a row goes through share cache lines
  int pad = 0, nx = 0, ny = 0, nz = 0;
  Eigen::Vector3f grid_origin_m;  // corner of the first unpadded cell
  Eigen::Vector3f grid_cells;     // unpadded cells along x, y, z
  float inv_leaf = 0;
  std::vector<int32_t> cell_slot;
  struct Slot {
    float sx, sy, sz;
    int32_t n;
    int32_t cell;
  };
  std::vector<Slot> slots;
  std::vector<Eigen::Vector3f> voxels;  // centroid of each slot

  // ground, clusters, search
  std::vector<float> vx, vy, vz;
  std::vector<int32_t> label;    // per slot: -2 ground, -1 not yet clustered, >= 0 cluster
  std::vector<int32_t> offsets;  // neighbour cells within the cluster tolerance, linear
  std::vector<int32_t> queue;
  std::vector<Eigen::Vector2d> centres;

  explicit Impl(const PerceptionParams& params) : p(params) {
    scenario::ValidatePerceptionParams(p, "perception parameters", "");
    const Workspace& w = p.workspace;
    inv_leaf = static_cast<float>(1.0 / p.voxel_leaf_m);

    // voxels aligned to multiples of the leaf, as pcl::VoxelGrid's
    int ix0 = static_cast<int>(std::floor(w.x_min_m * inv_leaf));
    int iy0 = static_cast<int>(std::floor(w.y_min_m * inv_leaf));
    int iz0 = static_cast<int>(std::floor(w.z_min_m * inv_leaf));
    int cx = static_cast<int>(std::floor(w.x_max_m * inv_leaf)) - ix0 + 1;
    int cy = static_cast<int>(std::floor(w.y_max_m * inv_leaf)) - iy0 + 1;
    int cz = static_cast<int>(std::floor(w.z_max_m * inv_leaf)) - iz0 + 1;
    grid_origin_m = Eigen::Vector3f(ix0, iy0, iz0) * static_cast<float>(p.voxel_leaf_m);
    grid_cells = Eigen::Vector3f(cx, cy, cz);
    pad = static_cast<int>(std::ceil(p.cluster_tolerance_m / p.voxel_leaf_m - 1e-9));
    nx = cx + 2 * pad;
    ny = cy + 2 * pad;
    nz = cz + 2 * pad;
    size_t cells = static_cast<size_t>(nx) * ny * nz;
    if (cells <= kMaxGridCells) cell_slot.assign(cells, -1);

    // neighbour cells that can hold a point within the cluster tolerance
    for (int dx = -pad; dx <= pad; ++dx) {
      for (int dy = -pad; dy <= pad; ++dy) {
        for (int dz = -pad; dz <= pad; ++dz) {
          auto gap = [&](int d) { return std::max(std::abs(d) - 1, 0) * p.voxel_leaf_m; };
          double g2 = gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz);
          if ((dx || dy || dz) && g2 <= p.cluster_tolerance_m * p.cluster_tolerance_m) {
            offsets.push_back((dx * nz + dz) * ny + dy);
          }
        }
      }
    }
    centres = internal::SearchCentres(w, p.search_step_m);
  }

  void Reserve(size_t n, bool fault_in = false) {
    cropped_x.Reserve(n, fault_in);
    cropped_y.Reserve(n, fault_in);
    cropped_z.Reserve(n, fault_in);
    cropped_cell.Reserve(n, fault_in);
  }

  // the kept ones of the m points in row_x, row_y, row_z (row_keep) appended to the cropped
  // points from n on; returns the new count. They come in long spans (the workspace's image,
  // less the odd flying pixel): copied span by span
  size_t AppendKept(int m, size_t n) {
    for (int j = 0; j < m;) {
      while (j < m && !row_keep[j]) ++j;
      const int j0 = j;
      while (j < m && row_keep[j]) ++j;
      std::copy(row_x.begin() + j0, row_x.begin() + j, cropped_x.data() + n);
      std::copy(row_y.begin() + j0, row_y.begin() + j, cropped_y.data() + n);
      std::copy(row_z.begin() + j0, row_z.begin() + j, cropped_z.data() + n);
      n += j - j0;
    }
    return n;
  }

  // passthrough: a depth frame to body-frame points inside the workspace
  void CropDepth(const DepthImage& depth) {
    const Intrinsics& k = depth.intrinsics;
    const Workspace& w = p.workspace;
    Window win = PixelWindow(k, depth.body_from_optical, w);
    Eigen::Matrix3f r = depth.body_from_optical.linear().cast<float>();
    Eigen::Vector3f t = depth.body_from_optical.translation().cast<float>();
    Eigen::Array3f lo(w.x_min_m, w.y_min_m, w.z_min_m), hi(w.x_max_m, w.y_max_m, w.z_max_m);
    Reserve(static_cast<size_t>(std::max(0, win.u1 - win.u0)) * std::max(0, win.v1 - win.v0));
    size_t n = 0;

    // ray of pixel (u, v) in the body frame is a_u * r.col(0) + b_v * r.col(1) + r.col(2)
    column_a.resize(k.width);
    for (int u = 0; u < k.width; ++u) column_a[u] = static_cast<float>((u - k.cx) / k.fx);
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
    const float jump = static_cast<float>(p.edge_jump_per_m);
    edge_row.assign(k.width, 0);
    row_x.resize(k.width);
    row_y.resize(k.width);
    row_z.resize(k.width);
    row_keep.resize(k.width);
    if (p.pixel_stride > 1) {
      row_d.resize(k.width);
      row_a.resize(k.width);
      row_e.resize(k.width);
    }
    int dropped = 0;
    for (int v = win.v0; v < win.v1; v += p.pixel_stride) {
      // flying pixels of this row (flags stay 0 with the filter off)
      if (p.edge_filter) {
        std::fill(edge_row.begin() + win.u0, edge_row.begin() + win.u1, 0);
        FlagDepthEdgesRow(depth.depth_m.data(), k.width, k.height, v, win.u0, win.u1, jump,
                          p.edge_reach_px, edge_row.data());
      }
      const Eigen::Vector3f row = static_cast<float>((v - k.cy) / k.fy) * r.col(1) + r.col(2);
      ray.rx = row.x();
      ray.ry = row.y();
      ray.rz = row.z();
      const float* d_row = depth.depth_m.data() + static_cast<size_t>(v) * k.width;

      // the pixels of this row that are used, contiguous (gathered when pixels are skipped)
      const float *d_use = d_row + win.u0, *a_use = column_a.data() + win.u0;
      const uint8_t* e_use = edge_row.data() + win.u0;
      int m = win.u1 - win.u0;
      if (p.pixel_stride > 1) {
        m = 0;
        for (int u = win.u0; u < win.u1; u += p.pixel_stride, ++m) {
          row_d[m] = d_row[u];
          row_a[m] = column_a[u];
          row_e[m] = edge_row[u];
        }
        d_use = row_d.data();
        a_use = row_a.data();
        e_use = row_e.data();
      }

      // the row in the body frame and what the passthrough keeps of it
      dropped += RowToBody(ray, m, d_use, a_use, e_use, row_x.data(), row_y.data(), row_z.data(),
                           row_keep.data());
      n = AppendKept(m, n);
    }
    n_cropped = n;
    edge_dropped = dropped;
  }

  // passthrough: an optical-frame cloud to body-frame points inside the workspace, a row (or a
  // chunk) at a time through the vectorised transform, as depth frames
  void CropCloud(const Cloud& cloud, const Eigen::Isometry3d& body_from_optical) {
    const Workspace& w = p.workspace;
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
    Reserve(cloud.points.size());
    size_t n = 0;
    int dropped = 0;

    // m points, every step-th from `first`, with their flying-pixel flags
    auto take = [&](const Eigen::Vector3f* first, int m, int step, const uint8_t* flying) {
      for (int j = 0; j < m; ++j) {
        const Eigen::Vector3f& o = first[static_cast<size_t>(j) * step];
        row_ox[j] = o.x();
        row_oy[j] = o.y();
        row_oz[j] = o.z();
      }
      dropped += PointsToBody(map, m, row_ox.data(), row_oy.data(), row_oz.data(), flying,
                              row_x.data(), row_y.data(), row_z.data(), row_keep.data());
      n = AppendKept(m, n);
    };

    // organized clouds: the depth-edge filter on their z, pixels skipped as in depth frames
    const bool organized = cloud.organized() &&
                           static_cast<size_t>(cloud.width) * cloud.height == cloud.points.size();
    const int step = p.pixel_stride;
    if (organized && (step > 1 || p.edge_filter)) {
      const int width = cloud.width, height = cloud.height;
      if (p.edge_filter) {
        cloud_depth.Reserve(cloud.points.size());
        for (size_t i = 0; i < cloud.points.size(); ++i) {
          const float z = cloud.points[i].z();
          cloud_depth[i] = Valid(cloud.points[i]) && z > 0 ? z : 0.0f;
        }
      }
      const int m = (width + step - 1) / step;
      Rows(m);
      edge_row.assign(width, 0);
      row_e.resize(m);
      const float jump = static_cast<float>(p.edge_jump_per_m);
      for (int v = 0; v < height; v += step) {
        if (p.edge_filter) {
          std::fill(edge_row.begin(), edge_row.end(), 0);
          FlagDepthEdgesRow(cloud_depth.data(), width, height, v, 0, width, jump,
                            p.edge_reach_px, edge_row.data());
        }
        const uint8_t* flying = edge_row.data();
        if (step > 1) {
          for (int j = 0; j < m; ++j) row_e[j] = edge_row[static_cast<size_t>(j) * step];
          flying = row_e.data();
        }
        take(cloud.points.data() + static_cast<size_t>(v) * width, m, step, flying);
      }
    } else {
      // every point, in chunks
      constexpr int kChunk = 1024;
      Rows(kChunk);
      row_e.assign(kChunk, 0);
      for (size_t i = 0; i < cloud.points.size(); i += kChunk) {
        const int m = static_cast<int>(std::min<size_t>(kChunk, cloud.points.size() - i));
        take(cloud.points.data() + i, m, 1, row_e.data());
      }
    }
    n_cropped = n;
    edge_dropped = dropped;
  }

  // the row buffers for m points
  void Rows(int m) {
    for (std::vector<float>* b : {&row_ox, &row_oy, &row_oz, &row_x, &row_y, &row_z}) {
      b->resize(m);
    }
    row_keep.resize(m);
  }

  // voxel grid: centroid per occupied voxel; the grid is left clean for the next frame
  void Voxelize() {
    slots.clear();

    // the padded grid cell of each point inside the workspace (on the three arrays: it vectorises)
    const float ox = grid_origin_m.x(), oy = grid_origin_m.y(), oz = grid_origin_m.z();
    const float mx = grid_cells.x() - 1, my = grid_cells.y() - 1, mz = grid_cells.z() - 1;
    const int32_t sx = nz * ny, sz = ny, base = (pad * nz + pad) * ny + pad;
    for (size_t i = 0; i < n_cropped; ++i) {
      const int32_t gx = static_cast<int32_t>(std::min((cropped_x[i] - ox) * inv_leaf, mx));
      const int32_t gy = static_cast<int32_t>(std::min((cropped_y[i] - oy) * inv_leaf, my));
      const int32_t gz = static_cast<int32_t>(std::min((cropped_z[i] - oz) * inv_leaf, mz));
      cropped_cell[i] = gx * sx + gz * sz + gy + base;
    }

    // neighbouring pixels mostly share a voxel: sum runs in registers, then add them to its slot
    auto flush = [&](int32_t cell, float sum_x, float sum_y, float sum_z, int32_t n) {
      int32_t& s = cell_slot[cell];
      if (s < 0) {
        s = static_cast<int32_t>(slots.size());
        slots.push_back({0, 0, 0, 0, cell});
      }
      Slot& slot = slots[s];
      slot.sx += sum_x;
      slot.sy += sum_y;
      slot.sz += sum_z;
      slot.n += n;
    };
    int32_t run_cell = -1, run_n = 0;
    float run_x = 0, run_y = 0, run_z = 0;
    for (size_t i = 0; i < n_cropped; ++i) {
      if (cropped_cell[i] != run_cell) {
        if (run_n > 0) flush(run_cell, run_x, run_y, run_z, run_n);
        run_cell = cropped_cell[i];
        run_x = run_y = run_z = 0;
        run_n = 0;
      }
      run_x += cropped_x[i];
      run_y += cropped_y[i];
      run_z += cropped_z[i];
      ++run_n;
    }
    if (run_n > 0) flush(run_cell, run_x, run_y, run_z, run_n);
    voxels.resize(slots.size());
    for (size_t i = 0; i < slots.size(); ++i) {
      const Slot& s = slots[i];
      voxels[i] = Eigen::Vector3f(s.sx, s.sy, s.sz) / static_cast<float>(s.n);
    }
  }

  void ClearGrid() {
    for (const Slot& s : slots) cell_slot[s.cell] = -1;
  }

  // RANSAC on the voxels in `subset`: the plane near level with the most inliers, refit by least
  // squares on them (as PCL's optimizeCoefficients); false when it has too few
  bool FitPlane(const std::vector<int32_t>& subset, Eigen::Vector4f* plane, int* inliers_out) {
    size_t n = subset.size();
    *inliers_out = 0;
    if (n < 3) return false;
    vx.resize(n);
    vy.resize(n);
    vz.resize(n);
    for (size_t i = 0; i < n; ++i) {
      vx[i] = voxels[subset[i]].x();
      vy[i] = voxels[subset[i]].y();
      vz[i] = voxels[subset[i]].z();
    }
    const float thr = static_cast<float>(p.ground_distance_m);
    const double cos_tilt = std::cos(p.ground_max_tilt_rad);
    auto inlier = [&](const Eigen::Vector4f& m, size_t i) {
      return std::abs(m[0] * vx[i] + m[1] * vy[i] + m[2] * vz[i] + m[3]) <= thr;
    };
    auto count = [&](const Eigen::Vector4f& m) {
      int c = 0;
      for (size_t i = 0; i < n; ++i) c += inlier(m, i);
      return c;
    };

    // samples of three voxels; the plane through them must be near level
    Rng rng(p.ground_seed);
    auto pick = [&] { return static_cast<size_t>(rng.UniformInt(n)); };
    Eigen::Vector4f best(0, 0, 1, 0);
    int best_count = 0;
    double needed = p.ground_max_iterations;
    int valid_samples = 0;
    for (int tries = 0; valid_samples < needed && tries < 10 * p.ground_max_iterations; ++tries) {
      size_t a = pick(), b = pick(), c = pick();
      if (a == b || b == c || a == c) continue;
      Eigen::Vector3f pa(vx[a], vy[a], vz[a]), pb(vx[b], vy[b], vz[b]), pc(vx[c], vy[c], vz[c]);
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
                          : std::min<double>(p.ground_max_iterations,
                                             std::log(1 - p.ground_probability) /
                                                 std::log(1 - w3));
      }
    }
    *inliers_out = best_count;
    if (best_count < p.ground_min_points) return false;

    // least-squares refit on the inliers
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int m = 0;
    for (size_t i = 0; i < n; ++i) {
      if (inlier(best, i)) {
        mean += Eigen::Vector3d(vx[i], vy[i], vz[i]);
        ++m;
      }
    }
    mean /= m;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      if (inlier(best, i)) {
        Eigen::Vector3d e = Eigen::Vector3d(vx[i], vy[i], vz[i]) - mean;
        cov += e * e.transpose();
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d nrm = eig.eigenvectors().col(0);
    if (nrm.z() < 0) nrm = -nrm;
    if (nrm.z() >= cos_tilt) best = Eigen::Vector4f(nrm.x(), nrm.y(), nrm.z(), -nrm.dot(mean));
    *plane = best;
    return true;
  }

  // The ground: the lowest near-level plane. A plane with many voxels clearly below it (a big
  // box top seen from close by) is not the ground; fit again on what lies below, at most 3 times.
  // Marks the ground's inliers -2 in `label`.
  bool GroundRansac(Detection* d) {
    const float thr = static_cast<float>(p.ground_distance_m);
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
      if (!FitPlane(subset, &candidate, &count)) {
        if (!found) inliers = count;
        break;
      }
      plane = candidate;
      found = true;
      std::vector<int32_t> below;
      for (size_t i = 0; i < voxels.size(); ++i) {
        if (height(plane, i) < -2 * thr) below.push_back(static_cast<int32_t>(i));
      }
      if (static_cast<int>(below.size()) < p.ground_min_points) break;
      subset.swap(below);
    }
    if (!found) {
      std::ostringstream why;
      why << "no plane within " << p.ground_max_tilt_rad * 180 / M_PI << " deg of level with at"
          << " least " << p.ground_min_points << " voxels (best " << inliers << " of "
          << voxels.size() << ")";
      d->failure = why.str();
      return false;
    }

    // label ground and the rest
    label.assign(voxels.size(), -1);
    inliers = 0;
    for (size_t i = 0; i < voxels.size(); ++i) {
      if (std::abs(height(plane, i)) <= thr) {
        label[i] = -2;
        ++inliers;
      }
    }
    d->ground_found = true;
    d->ground.normal_up = plane.head<3>().cast<double>();
    d->ground.offset_m = plane[3];
    d->ground_inliers = inliers;
    return true;
  }

  // Euclidean clusters of the non-ground voxels through the grid's neighbourhoods
  struct ClusterInfo {
    int size = 0;
    double top_m = -1e300;
    bool kept = false;
  };
  std::vector<ClusterInfo> Cluster() {
    std::vector<ClusterInfo> clusters;
    const float tol2 = static_cast<float>(p.cluster_tolerance_m * p.cluster_tolerance_m);
    for (size_t seed = 0; seed < slots.size(); ++seed) {
      if (label[seed] != -1) continue;
      int id = static_cast<int>(clusters.size());
      clusters.emplace_back();
      label[seed] = id;
      queue.assign(1, static_cast<int32_t>(seed));
      for (size_t head = 0; head < queue.size(); ++head) {
        int32_t s = queue[head];
        const int32_t* around = cell_slot.data() + slots[s].cell;  // the padding keeps it inside
        for (int32_t o : offsets) {
          int32_t t = around[o];
          if (t < 0 || label[t] != -1) continue;
          if ((voxels[t] - voxels[s]).squaredNorm() > tol2) continue;
          label[t] = id;
          queue.push_back(t);
        }
      }
      clusters[id].size = static_cast<int>(queue.size());
    }
    return clusters;
  }

  void Run(Detection& d, StageLog& log) {
    d.pipeline = "legi";

    // voxel grid
    if (cell_slot.empty()) {
      log.End("voxel_grid", 0, "workspace needs more than 16M voxels; crop it or grow the leaf");
      return;
    }
    Voxelize();
    bool ok = log.End("voxel_grid", voxels.size(), "no voxel");
    if (!ok) return Done();

    // ground plane
    if (!GroundRansac(&d)) {
      std::string why = d.failure.empty() ? "fewer than 3 voxels" : d.failure;
      log.End("ground_ransac", 0, why);
      return Done();
    }
    size_t above = voxels.size() - d.ground_inliers;
    if (!log.End("ground_ransac", above, "every voxel lies on the ground plane: nothing in front")) {
      return Done();
    }

    // clusters, and the ones an obstacle can be
    std::vector<ClusterInfo> clusters = Cluster();
    for (size_t i = 0; i < voxels.size(); ++i) {
      if (label[i] >= 0) {
        ClusterInfo& c = clusters[label[i]];
        c.top_m = std::max(c.top_m, d.ground.Height(voxels[i].cast<double>()));
      }
    }
    size_t kept_voxels = 0;
    d.clusters_found = static_cast<int>(clusters.size());
    for (ClusterInfo& c : clusters) {
      if (c.size < p.cluster_min_points) {
        ++d.clusters_dropped_small;
      } else if (c.size > p.cluster_max_points) {
        ++d.clusters_dropped_large;
      } else if (c.top_m < p.min_obstacle_height_m) {
        ++d.clusters_dropped_low;
      } else {
        c.kept = true;
        ++d.clusters_kept;
        kept_voxels += c.size;
      }
    }
    if (!log.End("euclidean_clusters", kept_voxels, internal::NoClusterWhy(d, p))) {
      return Done();
    }

    // radius searches outwards from the centre of the near edge
    int chosen = Search(clusters, &d);
    if (!log.End("radius_search", chosen >= 0 ? static_cast<size_t>(clusters[chosen].size) : 0,
                 "no kept cluster within any search location")) {
      return Done();
    }

    // box and key points
    std::vector<Eigen::Vector3f> object;
    std::vector<int> counts;
    object.reserve(clusters[chosen].size);
    counts.reserve(clusters[chosen].size);
    for (size_t i = 0; i < voxels.size(); ++i) {
      if (label[i] == chosen) {
        object.push_back(voxels[i]);
        counts.push_back(slots[i].n);
      }
    }
    internal::FinishDetection(object, counts, p.cluster_fringe_fraction, &log, &d);
    Done();
  }

  // the first search location with a kept cluster's voxel within the radius picks its cluster
  int Search(const std::vector<ClusterInfo>& clusters, Detection* d) {
    // kept voxels' footprints, grouped by cluster, with each cluster's bounds
    struct Bounds {
      float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
      std::vector<Eigen::Vector2f> pts;
    };
    std::vector<Bounds> bounds(clusters.size());
    for (size_t i = 0; i < voxels.size(); ++i) {
      int c = label[i];
      if (c < 0 || !clusters[c].kept) continue;
      Bounds& b = bounds[c];
      b.x0 = std::min(b.x0, voxels[i].x());
      b.x1 = std::max(b.x1, voxels[i].x());
      b.y0 = std::min(b.y0, voxels[i].y());
      b.y1 = std::max(b.y1, voxels[i].y());
      b.pts.emplace_back(voxels[i].x(), voxels[i].y());
    }

    // search locations nearest first
    const float r = static_cast<float>(p.search_radius_m);
    for (size_t k = 0; k < centres.size(); ++k) {
      Eigen::Vector2f c = centres[k].cast<float>();
      int best = -1;
      float best_d2 = r * r;
      for (size_t id = 0; id < bounds.size(); ++id) {
        const Bounds& b = bounds[id];
        if (b.pts.empty()) continue;
        float gx = std::max({b.x0 - c.x(), 0.0f, c.x() - b.x1});
        float gy = std::max({b.y0 - c.y(), 0.0f, c.y() - b.y1});
        if (gx * gx + gy * gy > best_d2) continue;
        for (const Eigen::Vector2f& q : b.pts) {
          float d2 = (q - c).squaredNorm();
          if (d2 <= best_d2) {
            best_d2 = d2;
            best = static_cast<int>(id);
          }
        }
      }
      if (best >= 0) {
        d->searches = static_cast<int>(k + 1);
        return best;
      }
    }
    d->searches = static_cast<int>(centres.size());
    return -1;
  }

  void Done() { ClearGrid(); }
};

ObstacleDetector::ObstacleDetector(const PerceptionParams& params)
    : impl_(std::make_unique<Impl>(params)) {}

ObstacleDetector::~ObstacleDetector() = default;

const PerceptionParams& ObstacleDetector::params() const { return impl_->p; }

void ObstacleDetector::Reserve(const Intrinsics& intrinsics) {
  const int w = std::max(intrinsics.width, 0), h = std::max(intrinsics.height, 0);
  impl_->Reserve(static_cast<size_t>(w) * h, true);
  impl_->Rows(w);
  impl_->row_d.resize(w);
  impl_->row_a.resize(w);
  impl_->row_e.resize(w);
}

void ObstacleDetector::Reserve(const Cloud& like) {
  impl_->Reserve(like.points.size(), true);
  if (like.organized() && impl_->p.edge_filter) impl_->cloud_depth.Reserve(like.size(), true);
  impl_->Rows(std::max(like.width, 1024));
}

Detection ObstacleDetector::Detect(const DepthImage& depth) {
  Detection d;
  StageLog log(&d);

  // input: valid pixels
  size_t valid = 0;
  const float big = std::numeric_limits<float>::max();
  for (float z : depth.depth_m) valid += (z > 0.0f) & (z <= big);
  if (!log.End("input", valid, "no valid depth pixel")) return d;

  // passthrough while back-projecting
  impl_->CropDepth(depth);
  d.edge_pixels_dropped = impl_->edge_dropped;
  if (!log.End("passthrough", impl_->n_cropped, "no point inside the workspace")) return d;
  impl_->Run(d, log);
  return d;
}

Detection ObstacleDetector::Detect(const Cloud& optical,
                                   const Eigen::Isometry3d& body_from_optical) {
  Detection d;
  StageLog log(&d);

  // input: valid points
  if (!log.End("input", CountValid(optical), "no valid point in the cloud")) return d;

  // passthrough while transforming
  impl_->CropCloud(optical, body_from_optical);
  d.edge_pixels_dropped = impl_->edge_dropped;
  if (!log.End("passthrough", impl_->n_cropped, "no point inside the workspace")) return d;
  impl_->Run(d, log);
  return d;
}

Detection DetectObstacle(const DepthImage& depth, const PerceptionParams& params) {
  ObstacleDetector detector(params);
  return detector.Detect(depth);
}

Detection DetectObstacle(const Cloud& optical, const Eigen::Isometry3d& body_from_optical,
                         const PerceptionParams& params) {
  ObstacleDetector detector(params);
  return detector.Detect(optical, body_from_optical);
}

}  // namespace legi::perception
