// Obstacle identification (paper, "Obstacle Identification"): a depth frame or a recorded cloud
// to the closest obstacle in front of the robot, its yaw-oriented bounding box and the five key
// contact points of the paper's Figure 4.
//
// Stages, in order, each timed and counted in Detection::stages (names as in the JSON):
//   input              valid points of the frame (NaN and depth 0 dropped explicitly)
//   passthrough        depth-edge (flying pixel) filter on the organized image or cloud
//                      (PerceptionParams::edge_filter), depth to body frame, cropped to the front
//                      legs' workspace; pixels whose ray cannot reach the workspace are skipped
//                      (crop before the voxel grid: the grid then never sees a far point)
//   voxel_grid         centroid of the points in each 1 cm voxel (dense grid over the workspace)
//   ground_ransac      RANSAC plane whose normal is within ground_max_tilt of body z; its
//                      inliers (within ground_distance) are removed
//   euclidean_clusters Euclidean cluster extraction of the rest (tolerance, min and max size),
//                      then clusters whose top is below min_obstacle_height above the plane are
//                      dropped (stepped over); every drop is counted with its reason
//   radius_search      radius searches on the ground from the centre of the workspace's near
//                      edge outwards in growing rings until one finds a cluster: the closest
//   bounding_box       the cluster's sparse fringe dropped (voxels with few points), then the
//                      minimum-area rectangle of its footprint (yaw), height from the ground
//                      plane to its top
//   key_points         the five contact points below
// A stage whose output is empty stops the pipeline: Detection::failed_stage names it and
// Detection::failure says why. Nothing here includes PCL.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "legi/common/depth_image.h"
#include "legi/perception/cloud.h"
#include "legi/scenario/perception_params.h"

namespace legi::perception {

using scenario::PerceptionParams;
using scenario::Workspace;

// A box standing on the ground plane, turned about body z. Body frame, metre, radian.
struct Box {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  // z halfway from the ground to the top
  // size_m.x(): depth along the box's own x axis (the yaw direction, away from the robot);
  // size_m.y(): width along its own y axis (to the left); size_m.z(): height above the ground
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;  // in (-pi/4, pi/4]: the box's x axis is the one nearest body x

  Eigen::Vector3d Forward() const { return {std::cos(yaw_rad), std::sin(yaw_rad), 0.0}; }
  Eigen::Vector3d Left() const { return {-std::sin(yaw_rad), std::cos(yaw_rad), 0.0}; }
};

// The paper's Figure 4 key contact points, in its order (index = number - 1). With the box's
// centre c, depth D along Forward() f, width W along Left() l and height H, and "front" the face
// nearest the robot (-f), "right" the -l side (body -y at yaw 0):
//   1 front top centre   c - D/2 f + H/2 z   centre of the front face's top edge
//   2 front centre       c - D/2 f           centre of the front face (mid-height)
//   3 right centre       c - W/2 l           centre of the right face (mid-height)
//   4 left centre        c + W/2 l           centre of the left face (mid-height)
//   5 left back centre   c + W/2 l + D/2 f   middle of the left-back vertical edge (mid-height)
enum KeyPoint { kFrontTopCentre = 0, kFrontCentre, kRightCentre, kLeftCentre, kLeftBackCentre };
constexpr int kNumKeyPoints = 5;
std::array<Eigen::Vector3d, kNumKeyPoints> KeyPoints(const Box& box);
// "front_top_centre", "front_centre", "right_centre", "left_centre", "left_back_centre"
const char* KeyPointName(int k);

// The ground plane in the body frame: normal_up . p + offset_m = height of p above the plane.
struct Plane {
  Eigen::Vector3d normal_up = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;

  double Height(const Eigen::Vector3d& p) const { return normal_up.dot(p) + offset_m; }
  // z of the plane at (x, y)
  double ZAt(double x, double y) const {
    return -(normal_up.x() * x + normal_up.y() * y + offset_m) / normal_up.z();
  }
};

struct Stage {
  std::string name;
  double ms = 0.0;        // wall time of the stage, millisecond
  size_t points_out = 0;  // points (or voxels, clusters) it handed on
};

struct Detection {
  bool detected = false;
  std::string failed_stage;  // the stage that stopped the pipeline; empty when detected
  std::string failure;       // why, in one line; empty when detected

  Box box;
  std::array<Eigen::Vector3d, kNumKeyPoints> key_points_m{};  // body frame, paper's order
  std::vector<Eigen::Vector3f> object_points_m;  // voxel centroids of the chosen cluster, body
                                                 // (its fringe dropped)
  int edge_pixels_dropped = 0;   // flying pixels the depth-edge filter removed (organized input)
  int self_points_dropped = 0;   // workspace points on the robot's own links (SetSelf)
  int fringe_voxels_dropped = 0;  // the chosen cluster's sparse voxels left out of the box
  // The chosen cluster reaches the depth image's edge (beyond a voxel of it, no depth up to the
  // border: the edge itself, or a stereo camera's invalid band along it), or on that side
  // something nearer hides it (the first depth beyond a voxel 3 cm or more nearer the camera: a
  // leg, another object): the object may go on beyond what the camera sees. Left and right as in the
  // body frame (+y left); far: the image's top edge. Depth image input only (a cloud has no
  // border): false otherwise.
  bool cut_left = false, cut_right = false, cut_top = false;

  bool ground_found = false;
  Plane ground;
  int ground_inliers = 0;  // voxels

  // Euclidean clusters: found = kept + every dropped one
  int clusters_found = 0;
  int clusters_kept = 0;
  int clusters_dropped_small = 0;  // fewer voxels than cluster_min_points (noise)
  int clusters_dropped_large = 0;  // more voxels than cluster_max_points (not an object)
  int clusters_dropped_low = 0;    // top below min_obstacle_height_m above the ground
  int clusters_dropped() const {
    return clusters_dropped_small + clusters_dropped_large + clusters_dropped_low;
  }
  int searches = 0;  // radius searches run before one found the obstacle

  std::vector<Stage> stages;
  double total_ms = 0.0;      // wall time of the stages
  double total_cpu_ms = 0.0;  // this thread's CPU time over them: what the frame cost, less the
                              // time other programs had the core (a shared machine)
  // `perceive --repeat N`: the N - 1 runs after this one on the same input with the same
  // detector (its buffers, the caches and the branch predictors warm), their median wall time
  // per stage and in all, and their median CPU time; runs 0 when it was not repeated
  struct Warm {
    int runs = 0;
    std::vector<Stage> stages;
    double total_ms = 0.0;
    double total_cpu_ms = 0.0;
  } warm;
  std::string pipeline;  // "legi" or "reference"
  // for a person: the workspace limits the box reaches (perceive fills them: WorkspaceWarnings)
  std::vector<std::string> warnings;

  // the `perceive` JSON (docs/records.md): detected, bbox {center_m, size_m, yaw_deg},
  // key_points_m, stage_ms, points, failed_stage, failure, ground_plane, clusters, counts, and
  // warm when it was repeated.
  nlohmann::json ToJson() const;
};

// A part of the robot itself, body frame: the points within `radius_m` of the segment a-b.
struct Capsule {
  Eigen::Vector3f a = Eigen::Vector3f::Zero(), b = Eigen::Vector3f::Zero();
  float radius_m = 0;
};

// The fast pipeline. Keeps its buffers between frames: one per thread, reuse it.
class ObstacleDetector {
 public:
  explicit ObstacleDetector(const PerceptionParams& params = {});
  ~ObstacleDetector();
  ObstacleDetector(const ObstacleDetector&) = delete;
  ObstacleDetector& operator=(const ObstacleDetector&) = delete;

  // a depth frame; its body_from_optical places it in the body frame
  Detection Detect(const DepthImage& depth);
  // a cloud in the camera optical frame (organized or not, NaN = hole)
  Detection Detect(const Cloud& optical, const Eigen::Isometry3d& body_from_optical);

  const PerceptionParams& params() const;

  // The robot's own links where the robot knows them to be (its encoders through its URDF),
  // for the frames until the next call: their points inside the workspace are the robot, not
  // the world, and are dropped after the passthrough (stage `self_filter`, run only with
  // links given). A camera whose view the front legs enter would otherwise report a leg.
  void SetSelf(std::vector<Capsule> links);

  // Makes room for frames of these intrinsics, or clouds of the size (and organization) of
  // `like`, and maps it in now, so that the first frame costs what the later ones do (its
  // buffers are otherwise allocated and faulted in while it runs); a larger frame grows them.
  void Reserve(const Intrinsics& intrinsics);
  void Reserve(const Cloud& like);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot forms of ObstacleDetector::Detect.
Detection DetectObstacle(const DepthImage& depth, const PerceptionParams& params = {});
Detection DetectObstacle(const Cloud& optical, const Eigen::Isometry3d& body_from_optical,
                         const PerceptionParams& params = {});

// The same stages written the obvious way with PCL, as in its tutorials: depth to a
// pcl::PointCloud, transformPointCloud, removeNaN, VoxelGrid over the whole cloud, PassThrough
// x, y, z, SACSegmentation (perpendicular plane, RANSAC) with ExtractIndices,
// EuclideanClusterExtraction on a KdTree, OctreePointCloudSearch radius searches. Box and key
// points are shared with the fast pipeline. For benchmarks and cross-checks.
Detection ReferenceDetectObstacle(const DepthImage& depth, const PerceptionParams& params = {});
Detection ReferenceDetectObstacle(const Cloud& optical, const Eigen::Isometry3d& body_from_optical,
                                  const PerceptionParams& params = {});

}  // namespace legi::perception
