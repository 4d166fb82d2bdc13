#include "stages.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace legi::perception {
namespace internal {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// convex hull, counter-clockwise (Andrew's monotone chain)
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace

Rectangle MinAreaRectangle(std::vector<Eigen::Vector2d> points) {
  Rectangle best;
  if (points.empty()) return best;
  std::vector<Eigen::Vector2d> hull = ConvexHull(std::move(points));

  // try every hull edge's direction (rotating calipers), keep the smallest area
  double best_area = std::numeric_limits<double>::infinity();
  size_t n = hull.size();
  for (size_t i = 0; i < std::max<size_t>(n, 1); ++i) {
    Eigen::Vector2d e = n >= 2 ? Eigen::Vector2d(hull[(i + 1) % n] - hull[i]) : Eigen::Vector2d(1, 0);
    if (e.norm() < 1e-12) e = Eigen::Vector2d(1, 0);
    e.normalize();
    Eigen::Vector2d f(-e.y(), e.x());
    double lo_e = 1e300, hi_e = -1e300, lo_f = 1e300, hi_f = -1e300;
    for (const Eigen::Vector2d& q : hull) {
      lo_e = std::min(lo_e, q.dot(e));
      hi_e = std::max(hi_e, q.dot(e));
      lo_f = std::min(lo_f, q.dot(f));
      hi_f = std::max(hi_f, q.dot(f));
    }
    double area = (hi_e - lo_e) * (hi_f - lo_f);
    if (area < best_area - 1e-12) {
      best_area = area;
      best.center = e * (lo_e + hi_e) / 2 + f * (lo_f + hi_f) / 2;
      best.yaw_rad = std::atan2(e.y(), e.x());
      best.size_x_m = hi_e - lo_e;
      best.size_y_m = hi_f - lo_f;
    }
  }

  // turn by quarter turns into (-pi/4, pi/4], swapping the extents on odd turns
  int quarters = static_cast<int>(std::ceil((best.yaw_rad - M_PI / 4) / (M_PI / 2)));
  best.yaw_rad -= quarters * M_PI / 2;
  if (best.yaw_rad <= -M_PI / 4 + 1e-12) {
    best.yaw_rad += M_PI / 2;
    --quarters;
  }
  if (quarters % 2 != 0) std::swap(best.size_x_m, best.size_y_m);
  return best;
}

Box FitBox(const std::vector<Eigen::Vector3f>& points_m, const Plane& ground) {
  // footprint and top
  std::vector<Eigen::Vector2d> footprint;
  footprint.reserve(points_m.size());
  double top_m = 0.0;
  for (const Eigen::Vector3f& p : points_m) {
    footprint.emplace_back(p.x(), p.y());
    top_m = std::max(top_m, ground.Height(p.cast<double>()));
  }
  Rectangle r = MinAreaRectangle(std::move(footprint));

  // a box standing on the plane
  Box box;
  box.yaw_rad = r.yaw_rad;
  box.size_m = Eigen::Vector3d(r.size_x_m, r.size_y_m, top_m);
  box.center_m = Eigen::Vector3d(r.center.x(), r.center.y(),
                                 ground.ZAt(r.center.x(), r.center.y()) + top_m / 2);
  return box;
}

std::vector<Eigen::Vector2d> SearchCentres(const Workspace& w, double step_m) {
  // a grid from the start point over the workspace's footprint
  Eigen::Vector2d start(w.x_min_m, (w.y_min_m + w.y_max_m) / 2);
  double half_width = (w.y_max_m - w.y_min_m) / 2;
  int nx = static_cast<int>(std::floor((w.x_max_m - w.x_min_m) / step_m + 1e-9));
  int ny = static_cast<int>(std::ceil(half_width / step_m - 1e-9));
  struct Node {
    double dist;
    int i, j;
  };
  std::vector<Node> nodes;
  for (int i = 0; i <= nx; ++i) {
    for (int j = -ny; j <= ny; ++j) nodes.push_back({std::hypot(i, j) * step_m, i, j});
  }

  // nearest first; ties: centre line, then right (-y), then left
  std::sort(nodes.begin(), nodes.end(), [](const Node& a, const Node& b) {
    if (std::abs(a.dist - b.dist) > 1e-9) return a.dist < b.dist;
    if (std::abs(a.j) != std::abs(b.j)) return std::abs(a.j) < std::abs(b.j);
    if (a.j != b.j) return a.j < b.j;
    return a.i < b.i;
  });
  std::vector<Eigen::Vector2d> centres;
  centres.reserve(nodes.size());
  for (const Node& n : nodes) {
    centres.emplace_back(start.x() + n.i * step_m,
                         std::clamp(start.y() + n.j * step_m, w.y_min_m, w.y_max_m));
  }
  return centres;
}

std::string NoClusterWhy(const Detection& d, const PerceptionParams& p) {
  std::ostringstream out;
  if (d.clusters_found == 0) {
    out << "nothing above the ground plane";
    return out.str();
  }
  out << "no obstacle: " << d.clusters_found << " cluster(s) found, all dropped (";
  std::string sep;
  if (d.clusters_dropped_small) {
    out << d.clusters_dropped_small << " under " << p.cluster_min_points << " voxels";
    sep = ", ";
  }
  if (d.clusters_dropped_large) {
    out << sep << d.clusters_dropped_large << " over " << p.cluster_max_points << " voxels";
    sep = ", ";
  }
  if (d.clusters_dropped_low) {
    out << sep << d.clusters_dropped_low << " lower than " << p.min_obstacle_height_m
        << " m: stepped over";
  }
  out << ")";
  return out.str();
}

void FinishDetection(const std::vector<Eigen::Vector3f>& object_points_m,
                     const std::vector<int>& points_per_voxel, double fringe_fraction,
                     StageLog* log, Detection* d) {
  // the sparse fringe: voxels far below the cluster's typical density
  d->object_points_m.clear();
  int min_count = 0;
  if (fringe_fraction > 0 && points_per_voxel.size() == object_points_m.size() &&
      !points_per_voxel.empty()) {
    std::vector<int> counts = points_per_voxel;
    std::nth_element(counts.begin(), counts.begin() + counts.size() / 2, counts.end());
    min_count = static_cast<int>(std::ceil(fringe_fraction * counts[counts.size() / 2]));
  }
  for (size_t i = 0; i < object_points_m.size(); ++i) {
    if (min_count > 0 && points_per_voxel[i] < min_count) {
      ++d->fringe_voxels_dropped;
    } else {
      d->object_points_m.push_back(object_points_m[i]);
    }
  }
  d->box = FitBox(d->object_points_m, d->ground);
  log->End("bounding_box", 1, "");
  d->key_points_m = KeyPoints(d->box);
  log->End("key_points", kNumKeyPoints, "");
  d->detected = true;
}

}  // namespace internal

std::array<Eigen::Vector3d, kNumKeyPoints> KeyPoints(const Box& box) {
  Eigen::Vector3d c = box.center_m, f = box.Forward(), l = box.Left();
  double depth = box.size_m.x(), width = box.size_m.y(), height = box.size_m.z();
  std::array<Eigen::Vector3d, kNumKeyPoints> k;
  k[kFrontTopCentre] = c - depth / 2 * f + height / 2 * Eigen::Vector3d::UnitZ();
  k[kFrontCentre] = c - depth / 2 * f;
  k[kRightCentre] = c - width / 2 * l;
  k[kLeftCentre] = c + width / 2 * l;
  k[kLeftBackCentre] = c + width / 2 * l + depth / 2 * f;
  return k;
}

const char* KeyPointName(int k) {
  static const char* kNames[kNumKeyPoints] = {"front_top_centre", "front_centre", "right_centre",
                                              "left_centre", "left_back_centre"};
  return k >= 0 && k < kNumKeyPoints ? kNames[k] : "?";
}

nlohmann::json Detection::ToJson() const {
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j;
  j["detected"] = detected;
  j["pipeline"] = pipeline;

  // the obstacle
  if (detected) {
    // size_m is [x, y, z] of the box's frame; the same by name, as a scenario's size_mm map
    j["bbox"] = {{"center_m", vec(box.center_m)},
                 {"size_m", vec(box.size_m)},
                 {"size_named_m", {{"x", box.size_m.x()}, {"y", box.size_m.y()}, {"z", box.size_m.z()}}},
                 {"yaw_deg", box.yaw_rad * 180.0 / M_PI}};
    j["key_points_m"] = nlohmann::json::array();
    for (const Eigen::Vector3d& k : key_points_m) j["key_points_m"].push_back(vec(k));
    // the same, each with the paper's number and name
    j["key_points"] = nlohmann::json::array();
    for (int k = 0; k < kNumKeyPoints; ++k) {
      j["key_points"].push_back({{"point", k + 1}, {"name", KeyPointName(k)},
                                 {"position_m", vec(key_points_m[k])}});
    }
  } else {
    j["bbox"] = nullptr;
    j["key_points_m"] = nlohmann::json::array();
    j["key_points"] = nlohmann::json::array();
  }
  j["failed_stage"] = failed_stage;
  j["failure"] = failure;
  j["warnings"] = warnings;

  // how each stage went
  j["stage_ms"] = nlohmann::json::object();
  j["points"] = nlohmann::json::object();
  for (const Stage& s : stages) {
    j["stage_ms"][s.name] = s.ms;
    j["points"][s.name] = s.points_out;
  }
  j["total_ms"] = total_ms;
  j["total_cpu_ms"] = total_cpu_ms;
  if (warm.runs > 0) {
    j["warm"] = {{"runs", warm.runs}, {"stage_ms", nlohmann::json::object()},
                 {"total_ms", warm.total_ms}, {"total_cpu_ms", warm.total_cpu_ms}};
    for (const Stage& s : warm.stages) j["warm"]["stage_ms"][s.name] = s.ms;
  }
  j["ground_plane"] = ground_found ? nlohmann::json{{"normal", vec(ground.normal_up)},
                                                    {"offset_m", ground.offset_m},
                                                    {"inliers", ground_inliers}}
                                   : nlohmann::json(nullptr);
  j["clusters"] = {{"found", clusters_found},
                   {"kept", clusters_kept},
                   {"dropped", clusters_dropped()},
                   {"dropped_small", clusters_dropped_small},
                   {"dropped_large", clusters_dropped_large},
                   {"dropped_low", clusters_dropped_low}};
  j["searches"] = searches;
  j["edge_pixels_dropped"] = edge_pixels_dropped;
  j["self_points_dropped"] = self_points_dropped;
  j["fringe_voxels_dropped"] = fringe_voxels_dropped;
  return j;
}

}  // namespace legi::perception
