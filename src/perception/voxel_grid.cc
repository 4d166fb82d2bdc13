// The voxel grid, the fast pipeline's second stage (fast_stages.h): the points' centroid per
// occupied voxel of a dense grid over the workspace, the neighbourhoods the clusters grow
// through.
#include <algorithm>
#include <cmath>

#include "fast_stages.h"

namespace legi::perception::internal {
namespace {

constexpr size_t kMaxGridCells = size_t{1} << 24;  // 16 M voxels (64 MiB of slot indices)

}  // namespace

VoxelGrid::VoxelGrid(const PerceptionParams& p) {
  const Workspace& w = p.workspace;
  inv_leaf_ = static_cast<float>(1.0 / p.voxel_leaf_m);

  // voxels aligned to multiples of the leaf, as pcl::VoxelGrid's
  int ix0 = static_cast<int>(std::floor(w.x_min_m * inv_leaf_));
  int iy0 = static_cast<int>(std::floor(w.y_min_m * inv_leaf_));
  int iz0 = static_cast<int>(std::floor(w.z_min_m * inv_leaf_));
  int cx = static_cast<int>(std::floor(w.x_max_m * inv_leaf_)) - ix0 + 1;
  int cy = static_cast<int>(std::floor(w.y_max_m * inv_leaf_)) - iy0 + 1;
  int cz = static_cast<int>(std::floor(w.z_max_m * inv_leaf_)) - iz0 + 1;
  grid_origin_m_ = Eigen::Vector3f(ix0, iy0, iz0) * static_cast<float>(p.voxel_leaf_m);
  grid_cells_ = Eigen::Vector3f(cx, cy, cz);
  pad_ = static_cast<int>(std::ceil(p.cluster_tolerance_m / p.voxel_leaf_m - 1e-9));
  nx_ = cx + 2 * pad_;
  ny_ = cy + 2 * pad_;
  nz_ = cz + 2 * pad_;
  size_t cells = static_cast<size_t>(nx_) * ny_ * nz_;
  if (cells <= kMaxGridCells) cell_slot_.assign(cells, -1);

  // neighbour cells that can hold a point within the cluster tolerance
  for (int dx = -pad_; dx <= pad_; ++dx) {
    for (int dy = -pad_; dy <= pad_; ++dy) {
      for (int dz = -pad_; dz <= pad_; ++dz) {
        auto gap = [&](int d) { return std::max(std::abs(d) - 1, 0) * p.voxel_leaf_m; };
        double g2 = gap(dx) * gap(dx) + gap(dy) * gap(dy) + gap(dz) * gap(dz);
        if ((dx || dy || dz) && g2 <= p.cluster_tolerance_m * p.cluster_tolerance_m) {
          offsets_.push_back((dx * nz_ + dz) * ny_ + dy);
        }
      }
    }
  }
}

// voxel grid: centroid per occupied voxel; the grid is left clean for the next frame
void VoxelGrid::Voxelize(CroppedPoints* points) {
  slots_.clear();

  // the padded grid cell of each point inside the workspace (on the three arrays: it vectorises)
  const float ox = grid_origin_m_.x(), oy = grid_origin_m_.y(), oz = grid_origin_m_.z();
  const float mx = grid_cells_.x() - 1, my = grid_cells_.y() - 1, mz = grid_cells_.z() - 1;
  const int32_t sx = nz_ * ny_, sz = ny_, base = (pad_ * nz_ + pad_) * ny_ + pad_;
  for (size_t i = 0; i < points->n; ++i) {
    const int32_t gx = static_cast<int32_t>(std::min((points->x[i] - ox) * inv_leaf_, mx));
    const int32_t gy = static_cast<int32_t>(std::min((points->y[i] - oy) * inv_leaf_, my));
    const int32_t gz = static_cast<int32_t>(std::min((points->z[i] - oz) * inv_leaf_, mz));
    points->cell[i] = gx * sx + gz * sz + gy + base;
  }

  // neighbouring pixels mostly share a voxel: sum runs in registers, then add them to its slot
  auto flush = [&](int32_t cell, float sum_x, float sum_y, float sum_z, int32_t n) {
    int32_t& s = cell_slot_[cell];
    if (s < 0) {
      s = static_cast<int32_t>(slots_.size());
      slots_.push_back({0, 0, 0, 0, cell});
    }
    Slot& slot = slots_[s];
    slot.sx += sum_x;
    slot.sy += sum_y;
    slot.sz += sum_z;
    slot.n += n;
  };
  int32_t run_cell = -1, run_n = 0;
  float run_x = 0, run_y = 0, run_z = 0;
  for (size_t i = 0; i < points->n; ++i) {
    if (points->cell[i] != run_cell) {
      if (run_n > 0) flush(run_cell, run_x, run_y, run_z, run_n);
      run_cell = points->cell[i];
      run_x = run_y = run_z = 0;
      run_n = 0;
    }
    run_x += points->x[i];
    run_y += points->y[i];
    run_z += points->z[i];
    ++run_n;
  }
  if (run_n > 0) flush(run_cell, run_x, run_y, run_z, run_n);
  voxels_.resize(slots_.size());
  for (size_t i = 0; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    voxels_[i] = Eigen::Vector3f(s.sx, s.sy, s.sz) / static_cast<float>(s.n);
  }
}

void VoxelGrid::Clear() {
  for (const Slot& s : slots_) cell_slot_[s.cell] = -1;
}

}  // namespace legi::perception::internal
