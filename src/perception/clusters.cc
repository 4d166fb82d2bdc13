// Euclidean clusters and the radius search, the fast pipeline's last stages before the box
// (fast_stages.h): the voxels above the ground grown into clusters through the voxel grid's
// neighbourhoods, and the cluster nearest the start of the search taken for the obstacle.
#include <algorithm>

#include "fast_stages.h"
#include "stages.h"

namespace legi::perception::internal {

Clusters::Clusters(const PerceptionParams& p)
    : p_(p), centres_(SearchCentres(p.workspace, p.search_step_m)) {}

void Clusters::Grow(const VoxelGrid& grid, std::vector<int32_t>* labels) {
  const std::vector<Eigen::Vector3f>& voxels = grid.voxels();
  std::vector<int32_t>& label = *labels;
  clusters_.clear();
  const float tol2 = static_cast<float>(p_.cluster_tolerance_m * p_.cluster_tolerance_m);
  for (size_t seed = 0; seed < voxels.size(); ++seed) {
    if (label[seed] != kUnclustered) continue;
    int id = static_cast<int>(clusters_.size());
    clusters_.emplace_back();
    label[seed] = id;
    queue_.assign(1, static_cast<int32_t>(seed));
    for (size_t head = 0; head < queue_.size(); ++head) {
      int32_t s = queue_[head];
      const int32_t* around = grid.Around(s);
      for (int32_t o : grid.neighbour_offsets()) {
        int32_t t = around[o];
        if (t < 0 || label[t] != kUnclustered) continue;
        if ((voxels[t] - voxels[s]).squaredNorm() > tol2) continue;
        label[t] = id;
        queue_.push_back(t);
      }
    }
    clusters_[id].size = static_cast<int>(queue_.size());
  }
}

size_t Clusters::Find(const VoxelGrid& grid, std::vector<int32_t>* label, Detection* d) {
  Grow(grid, label);
  const std::vector<Eigen::Vector3f>& voxels = grid.voxels();
  for (size_t i = 0; i < voxels.size(); ++i) {
    if ((*label)[i] >= 0) {
      Info& c = clusters_[(*label)[i]];
      c.top_m = std::max(c.top_m, d->ground.Height(voxels[i].cast<double>()));
    }
  }
  size_t kept_voxels = 0;
  d->clusters_found = static_cast<int>(clusters_.size());
  for (Info& c : clusters_) {
    if (c.size < p_.cluster_min_points) {
      ++d->clusters_dropped_small;
    } else if (c.size > p_.cluster_max_points) {
      ++d->clusters_dropped_large;
    } else if (c.top_m < p_.min_obstacle_height_m) {
      ++d->clusters_dropped_low;
    } else {
      c.kept = true;
      ++d->clusters_kept;
      kept_voxels += c.size;
    }
  }
  return kept_voxels;
}

int Clusters::Search(const std::vector<Eigen::Vector3f>& voxels,
                     const std::vector<int32_t>& label, Detection* d) const {
  const std::vector<Info>& clusters = clusters_;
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
  const float r = static_cast<float>(p_.search_radius_m);
  for (size_t k = 0; k < centres_.size(); ++k) {
    Eigen::Vector2f c = centres_[k].cast<float>();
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
  d->searches = static_cast<int>(centres_.size());
  return -1;
}

}  // namespace legi::perception::internal
