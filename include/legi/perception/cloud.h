// A point cloud as perception sees it, without PCL: organized or not, NaN marks a hole.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "legi/common/depth_image.h"

namespace legi::perception {

// Points in one frame (the camera optical frame, x right, y down, z forward, unless said
// otherwise), metre. Organized clouds keep one point per pixel, row-major, top row first, and
// NaN (all three coordinates) for a pixel without depth; an unorganized cloud has height 1.
struct Cloud {
  int width = 0, height = 0;  // pixel (height 1: unorganized)
  std::vector<Eigen::Vector3f> points;

  bool organized() const { return height > 1; }
  size_t size() const { return points.size(); }
};

// True when every coordinate of p is finite.
inline bool Valid(const Eigen::Vector3f& p) { return p.allFinite(); }

// Number of valid (finite) points.
size_t CountValid(const Cloud& cloud);

// Depth image (0 = invalid) to an organized cloud in the camera optical frame.
Cloud CloudFromDepth(const DepthImage& depth);

// Depth-edge (flying pixel) filter on one row of a row-major depth image (metre; 0 or NaN: no
// depth): flags_row[u] becomes 1 for u in [u0, u1) when pixel (u, v)'s depth differs by more
// than jump_per_m times itself from both of its opposite neighbours r pixels away along the row,
// or from both along the column, for some r in 1..reach_px. Neighbours without depth, or outside
// the image, are no evidence. A real edge keeps its pixels (one side of it is continuous); a
// pixel blended between the two sides of an edge (or a lone spike) is flagged. Other entries
// of flags_row are left alone.
void FlagDepthEdgesRow(const float* depth_m, int width, int height, int v, int u0, int u1,
                       float jump_per_m, int reach_px, uint8_t* flags_row);

// The same over a whole image (or an organized cloud's z): 1 marks a flying pixel.
std::vector<uint8_t> DepthEdgeMask(const std::vector<float>& depth_m, int width, int height,
                                   double jump_per_m, int reach_px);

// The same cloud with every point mapped through `to_from` (NaN stays NaN).
Cloud Transformed(const Cloud& cloud, const Eigen::Isometry3d& to_from);

// Reads a .pcd file (ascii, binary or binary_compressed; fields x y z, others ignored) as is,
// organized when the file is. Throws legi::InputError(file, ...) for a missing or malformed file.
Cloud LoadPcd(const std::string& path);

// Writes a cloud as binary_compressed .pcd (fields x y z, float; organized when the cloud is),
// which PCL reads. Throws legi::RunError when the file cannot be written.
void SavePcd(const Cloud& cloud, const std::string& path);

}  // namespace legi::perception
