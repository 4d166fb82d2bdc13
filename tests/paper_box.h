// The paper's Object 2 as a perfect perception reports it, for tests that drive the controller
// without the camera: 300 mm along body y, 224 mm along x, 115 mm high, its key points in the
// paper's Figure 4 order, body frame with the floor at ground_z.
#pragma once

#include "legi/legipulation/sequence.h"

namespace legi::test {

inline legipulation::ObstacleView PaperBoxView(double ground_z, double x = 0.36, double y = -0.03) {
  const double depth = 0.224, width = 0.300, height = 0.115;
  legipulation::ObstacleView v;
  const Eigen::Vector3d c(x, y, ground_z + height / 2);
  const Eigen::Vector3d f = Eigen::Vector3d::UnitX(), l = Eigen::Vector3d::UnitY();
  v.key_points_m[0] = c - depth / 2 * f + height / 2 * Eigen::Vector3d::UnitZ();
  v.key_points_m[1] = c - depth / 2 * f;
  v.key_points_m[2] = c - width / 2 * l;
  v.key_points_m[3] = c + width / 2 * l;
  v.key_points_m[4] = c + width / 2 * l + depth / 2 * f;
  v.center_m = c;
  v.ground_z_m = ground_z;
  return v;
}

}  // namespace legi::test
