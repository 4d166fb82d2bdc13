// A depth image and its pinhole intrinsics: what a depth camera hands to perception.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace legi {

struct Intrinsics {
  int width = 0, height = 0;  // pixel
  double fx = 0, fy = 0;      // pixel
  double cx = 0, cy = 0;      // pixel, principal point (x right, y down)
};

// Row-major, top row first (image convention, not OpenGL's), depth in metre along the optical
// axis (planar z, not range). 0 marks an invalid pixel (no return, too close, dead band).
struct DepthImage {
  Intrinsics intrinsics;
  std::vector<float> depth_m;
  double stamp_s = 0;  // simulation time of the exposure
  // pose of the camera optical frame (x right, y down, z forward) in the robot body frame
  Eigen::Isometry3d body_from_optical = Eigen::Isometry3d::Identity();

  float at(int u, int v) const { return depth_m[static_cast<size_t>(v) * intrinsics.width + u]; }
};

}  // namespace legi
