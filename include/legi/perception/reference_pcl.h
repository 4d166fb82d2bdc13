// The reference pipeline (ReferenceDetectObstacle) on a cloud PCL has read, for programs that
// load clouds with PCL themselves (bench/perception/pcl_pipeline.cc). Unlike the rest of the
// perception module's headers this one includes PCL.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "legi/perception/obstacle_detector.h"

namespace legi::perception {

// Where the reference crops to the workspace: after a voxel grid over the whole cloud (as PCL's
// tutorials chain the two; ReferenceDetectObstacle's order) or before it, so that the voxel grid
// sees only the workspace (what a program on a whole camera frame does).
enum class ReferenceCrop { kAfterVoxelGrid, kBeforeVoxelGrid };

// `optical`: camera optical frame, organized or not, NaN = hole. Flying pixels of an organized
// cloud are dropped first (PerceptionParams::edge_filter), as ReferenceDetectObstacle does.
Detection ReferenceDetectObstacle(pcl::PointCloud<pcl::PointXYZ> optical,
                                  const Eigen::Isometry3d& body_from_optical,
                                  const PerceptionParams& params, ReferenceCrop crop);

}  // namespace legi::perception
