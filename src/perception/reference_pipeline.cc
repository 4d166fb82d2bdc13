// The reference: the same stages written the obvious way with PCL, as in its tutorials
// (voxel_grid, passthrough, planar_segmentation, cluster_extraction, octree). Slow on purpose;
// for benchmarks and cross-checks of the fast pipeline.
#include <pcl/ModelCoefficients.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/octree/octree_search.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "legi/perception/obstacle_detector.h"
#include "legi/perception/reference_pcl.h"
#include "stages.h"

namespace legi::perception {
namespace {

using Pcl = pcl::PointCloud<pcl::PointXYZ>;
using internal::StageLog;

// an organized PCL cloud from a depth image, as the tutorials' converters do, flying pixels
// (the depth-edge filter over the whole image) left out
Pcl::Ptr ToPcl(const DepthImage& depth, const PerceptionParams& params) {
  const Intrinsics& k = depth.intrinsics;
  Pcl::Ptr cloud(new Pcl(k.width, k.height));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<uint8_t> flying(depth.depth_m.size(), 0);
  if (params.edge_filter) {
    flying = DepthEdgeMask(depth.depth_m, k.width, k.height, params.edge_jump_per_m,
                           params.edge_reach_px);
  }
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      float d = depth.at(u, v);
      pcl::PointXYZ& p = cloud->at(u, v);
      if (d > 0 && std::isfinite(d) && !flying[static_cast<size_t>(v) * k.width + u]) {
        p.x = static_cast<float>((u - k.cx) / k.fx) * d;
        p.y = static_cast<float>((v - k.cy) / k.fy) * d;
        p.z = d;
      } else {
        p.x = p.y = p.z = nan;
      }
    }
  }
  cloud->is_dense = false;
  return cloud;
}

// organized: flying pixels (the depth-edge filter on z) become holes
void DropFlyingPixels(const PerceptionParams& params, Pcl* cloud) {
  if (!params.edge_filter || cloud->height <= 1 ||
      static_cast<size_t>(cloud->width) * cloud->height != cloud->size()) {
    return;
  }
  std::vector<float> z(cloud->size());
  for (size_t i = 0; i < z.size(); ++i) {
    const pcl::PointXYZ& p = (*cloud)[i];
    z[i] = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) ? p.z : 0.0f;
  }
  std::vector<uint8_t> flying =
      DepthEdgeMask(z, cloud->width, cloud->height, params.edge_jump_per_m, params.edge_reach_px);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < z.size(); ++i) {
    if (flying[i]) (*cloud)[i].x = (*cloud)[i].y = (*cloud)[i].z = nan;
  }
  cloud->is_dense = false;
}

Pcl::Ptr ToPcl(const Cloud& c, const PerceptionParams& params) {
  Pcl::Ptr cloud(new Pcl);
  cloud->width = c.height > 1 ? c.width : static_cast<uint32_t>(c.points.size());
  cloud->height = c.height > 1 ? c.height : 1;
  cloud->points.reserve(c.points.size());
  for (const Eigen::Vector3f& p : c.points) cloud->points.emplace_back(p.x(), p.y(), p.z());
  cloud->is_dense = false;
  DropFlyingPixels(params, cloud.get());
  return cloud;
}

// RANSAC ground plane perpendicular to body z; the voxels above it, or null (logged) when
// there is no plane or nothing above it
Pcl::Ptr RemoveGround(const Pcl::Ptr& cropped, const PerceptionParams& p, Detection& d,
                      StageLog& log) {
  pcl::ModelCoefficients::Ptr coefficients(new pcl::ModelCoefficients);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(p.ground_max_tilt_rad);
  seg.setMaxIterations(p.ground_max_iterations);
  seg.setProbability(p.ground_probability);
  seg.setDistanceThreshold(p.ground_distance_m);
  seg.setInputCloud(cropped);
  seg.segment(*inliers, *coefficients);
  if (static_cast<int>(inliers->indices.size()) < p.ground_min_points ||
      coefficients->values.size() != 4) {
    log.End("ground_ransac", 0, "no plane near level with at least " +
                                    std::to_string(p.ground_min_points) + " voxels");
    return nullptr;
  }
  Eigen::Vector3d n(coefficients->values[0], coefficients->values[1], coefficients->values[2]);
  double offset = coefficients->values[3];
  double scale = (n.z() < 0 ? -1.0 : 1.0) / n.norm();
  d.ground_found = true;
  d.ground.normal_up = n * scale;
  d.ground.offset_m = offset * scale;
  d.ground_inliers = static_cast<int>(inliers->indices.size());
  Pcl::Ptr above(new Pcl);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(cropped);
  extract.setIndices(inliers);
  extract.setNegative(true);
  extract.filter(*above);
  if (!log.End("ground_ransac", above->size(),
               "every voxel lies on the ground plane: nothing in front")) {
    return nullptr;
  }
  return above;
}

// Euclidean clusters of the voxels above the ground, without those too small, too large or too
// low (each drop counted in d)
std::vector<pcl::PointIndices> KeepClusters(const Pcl::Ptr& above, const PerceptionParams& p,
                                            Detection& d) {
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(above);
  std::vector<pcl::PointIndices> found;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(p.cluster_tolerance_m);
  ec.setMinClusterSize(1);  // sizes are checked below, so that every drop is counted
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(above);
  ec.extract(found);
  std::vector<pcl::PointIndices> clusters;
  d.clusters_found = static_cast<int>(found.size());
  for (pcl::PointIndices& c : found) {
    int size = static_cast<int>(c.indices.size());
    double top = -1e300;
    for (int i : c.indices) {
      top = std::max(top, d.ground.Height((*above)[i].getVector3fMap().cast<double>()));
    }
    if (size < p.cluster_min_points) {
      ++d.clusters_dropped_small;
    } else if (size > p.cluster_max_points) {
      ++d.clusters_dropped_large;
    } else if (top < p.min_obstacle_height_m) {
      ++d.clusters_dropped_low;
    } else {
      clusters.push_back(std::move(c));
    }
  }
  d.clusters_kept = static_cast<int>(clusters.size());
  return clusters;
}

// octree radius searches on the clusters' footprints, from the centre of the workspace outwards:
// the cluster of the nearest point at the first location that finds any, -1 when none does
int NearestCluster(const Pcl& above, const std::vector<pcl::PointIndices>& clusters,
                   const PerceptionParams& p, float leaf, Detection& d) {
  Pcl::Ptr footprint(new Pcl);
  std::vector<int> owner;
  for (size_t c = 0; c < clusters.size(); ++c) {
    for (int i : clusters[c].indices) {
      footprint->points.emplace_back(above[i].x, above[i].y, 0.0f);
      owner.push_back(static_cast<int>(c));
    }
  }
  footprint->width = static_cast<uint32_t>(footprint->points.size());
  footprint->height = 1;
  pcl::octree::OctreePointCloudSearch<pcl::PointXYZ> octree(leaf);
  octree.setInputCloud(footprint);
  octree.addPointsFromInputCloud();
  std::vector<Eigen::Vector2d> centres = internal::SearchCentres(p.workspace, p.search_step_m);
  int chosen = -1;
  for (size_t k = 0; k < centres.size() && chosen < 0; ++k) {
    pcl::Indices hits;
    std::vector<float> d2;
    pcl::PointXYZ at(static_cast<float>(centres[k].x()), static_cast<float>(centres[k].y()), 0);
    if (octree.radiusSearch(at, p.search_radius_m, hits, d2) > 0) {
      size_t nearest = std::min_element(d2.begin(), d2.end()) - d2.begin();
      chosen = owner[hits[nearest]];
    }
    d.searches = static_cast<int>(k + 1);
  }
  return chosen;
}

// the workspace's box with PassThrough x, y, z
Pcl::Ptr Crop(const Pcl::Ptr& cloud, const Workspace& w) {
  Pcl::Ptr cropped = cloud;
  const char* axes[3] = {"x", "y", "z"};
  double lo[3] = {w.x_min_m, w.y_min_m, w.z_min_m}, hi[3] = {w.x_max_m, w.y_max_m, w.z_max_m};
  for (int a = 0; a < 3; ++a) {
    Pcl::Ptr out(new Pcl);
    pcl::PassThrough<pcl::PointXYZ> pass;
    pass.setInputCloud(cropped);
    pass.setFilterFieldName(axes[a]);
    pass.setFilterLimits(static_cast<float>(lo[a]), static_cast<float>(hi[a]));
    pass.filter(*out);
    cropped = out;
  }
  return cropped;
}

// VoxelGrid's centroids, `leaf` on each side
Pcl::Ptr Voxelize(const Pcl::Ptr& cloud, float leaf) {
  Pcl::Ptr voxels(new Pcl);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*voxels);
  return voxels;
}

// fills d through log (which writes into d)
void Reference(const Pcl& optical, const Eigen::Isometry3d& body_from_optical,
               const PerceptionParams& p, ReferenceCrop crop, Detection& d, StageLog& log) {
  d.pipeline = "reference";
  const Workspace& w = p.workspace;

  // input: body frame, NaN removed
  Pcl::Ptr body(new Pcl);
  pcl::transformPointCloud(optical, *body, body_from_optical.cast<float>().matrix());
  Pcl::Ptr valid(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::Indices kept;
  pcl::removeNaNFromPointCloud(*body, *valid, kept);
  if (!log.End("input", valid->size(), "no valid point")) return;

  // voxel grid over the whole cloud, then passthrough x, y, z; or the other way round
  const float leaf = static_cast<float>(p.voxel_leaf_m);
  Pcl::Ptr cropped;
  if (crop == ReferenceCrop::kAfterVoxelGrid) {
    Pcl::Ptr voxels = Voxelize(valid, leaf);
    if (!log.End("voxel_grid", voxels->size(), "no voxel")) return;
    cropped = Crop(voxels, w);
    if (!log.End("passthrough", cropped->size(), "no point inside the workspace")) return;
  } else {
    Pcl::Ptr inside = Crop(valid, w);
    if (!log.End("passthrough", inside->size(), "no point inside the workspace")) return;
    cropped = Voxelize(inside, leaf);
    if (!log.End("voxel_grid", cropped->size(), "no voxel")) return;
  }

  // RANSAC ground plane perpendicular to body z, inliers removed
  Pcl::Ptr above = RemoveGround(cropped, p, d, log);
  if (!above) return;

  // Euclidean clusters on a kd-tree, then the ones too low to matter
  const std::vector<pcl::PointIndices> clusters = KeepClusters(above, p, d);
  size_t kept_points = 0;
  for (const auto& c : clusters) kept_points += c.indices.size();
  if (!log.End("euclidean_clusters", kept_points, internal::NoClusterWhy(d, p))) return;

  // octree radius searches on the kept clusters' footprints, from the centre outwards
  const int chosen = NearestCluster(*above, clusters, p, leaf, d);
  size_t chosen_size = chosen >= 0 ? clusters[chosen].indices.size() : 0;
  if (!log.End("radius_search", chosen_size, "no kept cluster within any search location")) {
    return;
  }

  // box and key points; the points in each of the cluster's voxels, counted over the input
  std::vector<Eigen::Vector3f> object;
  std::map<std::array<int, 3>, int> voxel_points;
  auto leaf_of = [&](const pcl::PointXYZ& q) {
    return std::array<int, 3>{static_cast<int>(std::floor(q.x / leaf)),
                              static_cast<int>(std::floor(q.y / leaf)),
                              static_cast<int>(std::floor(q.z / leaf))};
  };
  for (int i : clusters[chosen].indices) {
    object.push_back((*above)[i].getVector3fMap());
    voxel_points[leaf_of((*above)[i])] = 0;
  }
  for (const pcl::PointXYZ& q : valid->points) {
    auto it = voxel_points.find(leaf_of(q));
    if (it != voxel_points.end()) ++it->second;
  }
  std::vector<int> counts;
  for (int i : clusters[chosen].indices) counts.push_back(voxel_points[leaf_of((*above)[i])]);
  internal::FinishDetection(object, counts, p.cluster_fringe_fraction, &log, &d);
}

}  // namespace

Detection ReferenceDetectObstacle(const DepthImage& depth, const PerceptionParams& params) {
  Detection d;
  StageLog log(&d);
  Reference(*ToPcl(depth, params), depth.body_from_optical, params,
            ReferenceCrop::kAfterVoxelGrid, d, log);
  return d;
}

Detection ReferenceDetectObstacle(const Cloud& optical, const Eigen::Isometry3d& body_from_optical,
                                  const PerceptionParams& params) {
  Detection d;
  StageLog log(&d);
  Reference(*ToPcl(optical, params), body_from_optical, params, ReferenceCrop::kAfterVoxelGrid,
            d, log);
  return d;
}

Detection ReferenceDetectObstacle(pcl::PointCloud<pcl::PointXYZ> optical,
                                  const Eigen::Isometry3d& body_from_optical,
                                  const PerceptionParams& params, ReferenceCrop crop) {
  Detection d;
  StageLog log(&d);
  DropFlyingPixels(params, &optical);
  Reference(optical, body_from_optical, params, crop, d, log);
  return d;
}

}  // namespace legi::perception
