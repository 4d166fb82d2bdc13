// The fast pipeline's stages on plain arrays (private to the perception module): passthrough
// (passthrough.cc), voxel grid (voxel_grid.cc), ground plane (ground_ransac.cc), Euclidean
// clusters and the radius search (clusters.cc). ObstacleDetector (obstacle_detector.cc) runs
// them in turn; each keeps its buffers from frame to frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "legi/perception/cloud.h"
#include "legi/perception/obstacle_detector.h"

namespace legi::perception::internal {

// The pages of [data, data + bytes) mapped in now, in one call rather than a fault each
// (madvise MADV_POPULATE_WRITE, Linux 5.14; before it, a write to each page).
void FaultIn(void* data, size_t bytes);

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

// The passthrough's output: n points in the body frame, as three arrays (the loops over them
// vectorise), and the voxel cell of each (the voxel grid's, written there).
struct CroppedPoints {
  Scratch<float> x, y, z;
  Scratch<int32_t> cell;
  size_t n = 0;

  void Reserve(size_t points, bool fault_in = false) {
    x.Reserve(points, fault_in);
    y.Reserve(points, fault_in);
    z.Reserve(points, fault_in);
    cell.Reserve(points, fault_in);
  }
};

// Passthrough: a depth frame, or an optical-frame cloud, to the body-frame points inside the
// workspace, the depth-edge filter's flying pixels left out.
class Passthrough {
 public:
  explicit Passthrough(const PerceptionParams& p) : p_(p) {}

  void CropDepth(const DepthImage& depth);
  void CropCloud(const Cloud& cloud, const Eigen::Isometry3d& body_from_optical);

  // buffers for frames of this size, or clouds like this one, faulted in now
  void Reserve(const Intrinsics& intrinsics);
  void Reserve(const Cloud& like);

  CroppedPoints& points() { return cropped_; }
  size_t size() const { return cropped_.n; }
  int edge_dropped() const { return edge_dropped_; }  // pixels in the workspace the filter removed

 private:
  size_t AppendKept(int m, size_t n);
  void Rows(int m);

  const PerceptionParams& p_;
  CroppedPoints cropped_;
  std::vector<float> column_a_;                  // (u - cx) / fx of each image column
  std::vector<uint8_t> edge_row_;                // flying-pixel flags of one image row
  std::vector<float> row_x_, row_y_, row_z_;     // one image row in the body frame
  std::vector<int32_t> row_keep_;                // 1: inside the workspace and not flying
  std::vector<float> row_d_, row_a_;             // depth and ray of the used pixels of a row
  std::vector<uint8_t> row_e_;                   // and their flying-pixel flags
  std::vector<float> row_ox_, row_oy_, row_oz_;  // a cloud's points of a row (or a chunk), optical
  Scratch<float> cloud_depth_;                   // optical z of an organized cloud (0: no point)
  int edge_dropped_ = 0;
};

// Voxel grid: the centroid of each occupied voxel, on a dense grid over the workspace padded by
// the cluster reach: cell -> slot (-1 empty). Cell (x, y, z) is at (x * nz + z) * ny + y: y (an
// image row, across) is the fastest, so that the voxels a row goes through share cache lines.
class VoxelGrid {
 public:
  explicit VoxelGrid(const PerceptionParams& p);

  // false when the workspace needs more cells than the grid may have
  bool fits() const { return !cell_slot_.empty(); }

  // the voxels of the points (whose cells it writes); Clear() leaves the grid clean for the
  // next frame
  void Voxelize(CroppedPoints* points);
  void Clear();

  const std::vector<Eigen::Vector3f>& voxels() const { return voxels_; }
  int32_t points_in(size_t voxel) const { return slots_[voxel].n; }
  // the slots of the cells around a voxel's: around[o] for o in neighbour_offsets() (-1: empty;
  // the padding keeps them inside the grid)
  const int32_t* Around(size_t voxel) const { return cell_slot_.data() + slots_[voxel].cell; }
  // neighbour cells that can hold a point within the cluster tolerance, linear
  const std::vector<int32_t>& neighbour_offsets() const { return offsets_; }

 private:
  struct Slot {
    float sx, sy, sz;
    int32_t n;
    int32_t cell;
  };

  int pad_ = 0, nx_ = 0, ny_ = 0, nz_ = 0;
  Eigen::Vector3f grid_origin_m_;  // corner of the first unpadded cell
  Eigen::Vector3f grid_cells_;     // unpadded cells along x, y, z
  float inv_leaf_ = 0;
  std::vector<int32_t> cell_slot_;
  std::vector<Slot> slots_;
  std::vector<Eigen::Vector3f> voxels_;  // centroid of each slot
  std::vector<int32_t> offsets_;
};

// Voxel labels through the later stages: the ground, not yet clustered, or a cluster's index.
constexpr int32_t kGroundLabel = -2;
constexpr int32_t kUnclustered = -1;

// Ground plane: RANSAC for the lowest near-level plane of the voxels.
class GroundRansac {
 public:
  explicit GroundRansac(const PerceptionParams& p) : p_(p) {}

  // The ground: the lowest near-level plane. A plane with many voxels clearly below it (a big
  // box top seen from close by) is not the ground; fit again on what lies below, at most 3
  // times. Labels every voxel kGroundLabel or kUnclustered; the plane into d (or d->failure).
  bool Fit(const std::vector<Eigen::Vector3f>& voxels, std::vector<int32_t>* label, Detection* d);

 private:
  bool FitPlane(const std::vector<Eigen::Vector3f>& voxels, const std::vector<int32_t>& subset,
                Eigen::Vector4f* plane, int* inliers_out);
  Eigen::Vector4f Refit(const Eigen::Vector4f& plane, size_t n) const;

  const PerceptionParams& p_;
  std::vector<float> vx_, vy_, vz_;  // the subset's voxels
};

// Euclidean clusters of the voxels left by the ground, and the radius search for the obstacle.
class Clusters {
 public:
  explicit Clusters(const PerceptionParams& p);

  struct Info {
    int size = 0;
    double top_m = -1e300;
    bool kept = false;
  };

  // the clusters of the unclustered voxels through the grid's neighbourhoods (labelled with
  // their index), with their tops above the ground; those an obstacle can be are kept
  // (counted in d). Returns the voxels of the kept ones.
  size_t Find(const VoxelGrid& grid, std::vector<int32_t>* label, Detection* d);

  // the first search location with a kept cluster's voxel within the radius picks its
  // cluster; -1 when none has (d->searches: the locations tried)
  int Search(const std::vector<Eigen::Vector3f>& voxels, const std::vector<int32_t>& label,
             Detection* d) const;

  const std::vector<Info>& found() const { return clusters_; }

 private:
  // the clusters of the unclustered voxels, each labelled with its index
  void Grow(const VoxelGrid& grid, std::vector<int32_t>* label);

  const PerceptionParams& p_;
  std::vector<Info> clusters_;
  std::vector<int32_t> queue_;
  std::vector<Eigen::Vector2d> centres_;
};

}  // namespace legi::perception::internal
