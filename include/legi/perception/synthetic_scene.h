// Ray-cast depth frames of a floor and boxes: exact geometry for tests and benchmarks until
// (and beside) the rendered camera. Not a sensor model: no noise, no holes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "legi/common/depth_image.h"

namespace legi::perception {

// A box in the robot body frame, turned about z; size along its own x, y, z; metre, radian.
struct SceneBox {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

// A box of size (sx, sy, sz) standing on the floor at (x, y).
SceneBox BoxOnFloor(double x_m, double y_m, double sx_m, double sy_m, double sz_m, double yaw_rad,
                    double floor_z_m);

struct SyntheticScene {
  double floor_z_m = -0.215;  // Weaver's body origin stands 0.215 m above the floor (stance)
  std::vector<SceneBox> boxes;
};

// A D435 depth stream's pinhole: square pixels, vertical field of view fovy, principal point at
// the image centre (pixel centres at integer coordinates, as CloudFromDepth assumes).
Intrinsics PinholeIntrinsics(int width = 848, int height = 480, double fovy_deg = 58.0);

// Weaver's d435 camera pose (models/weaver/weaver.xml: pos 0.19 0 0.2, pitched 60 deg down) as
// body_from_optical.
Eigen::Isometry3d WeaverBodyFromOptical();

// Planar depth (optical z) of the nearest surface along each pixel's ray; 0 where nothing is hit
// within max_range_m.
DepthImage RayCast(const SyntheticScene& scene, const Intrinsics& intrinsics,
                   const Eigen::Isometry3d& body_from_optical, double max_range_m = 10.0);

}  // namespace legi::perception
