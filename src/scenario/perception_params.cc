#include "legi/scenario/perception_params.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>

#include "legi/common/error.h"
#include "yaml_reader.h"

namespace legi::scenario {
namespace {

// an integer key that must be at least `min`
int IntAtLeast(MapReader& r, const std::string& key, int fallback, int min) {
  int v = r.Get<int>(key, "an integer", fallback);
  if (v < min) r.Fail(r.Key(key), "must be at least " + std::to_string(min) + ", got " +
                                      std::to_string(v));
  return v;
}

// a [lo, hi] pair of numbers with lo < hi
void Range(MapReader& r, const std::string& key, double* lo, double* hi) {
  if (!r.Has(key)) return;
  std::vector<double> v = Numbers(r, r.Node(key), r.Key(key));
  if (v.size() != 2) r.Fail(r.Key(key), "expected [min, max]");
  if (!(v[0] < v[1])) r.Fail(r.Key(key), "min must be below max");
  *lo = v[0];
  *hi = v[1];
}

}  // namespace

void ReadPerceptionParams(const YAML::Node& node, const std::string& file,
                          const std::string& path, PerceptionParams* p) {
  MapReader r(node, file, path);

  // depth image to cloud
  p->pixel_stride = IntAtLeast(r, "pixel_stride", p->pixel_stride, 1);

  // depth-edge (flying pixel) filter
  if (r.Has("edge_filter")) {
    MapReader e(r.Node("edge_filter"), file, r.Key("edge_filter"));
    p->edge_filter = e.Get<bool>("enabled", "true or false", p->edge_filter);
    p->edge_jump_per_m = Positive(e, e.Key("jump_per_m"),
                                  e.Get<double>("jump_per_m", "a number", p->edge_jump_per_m));
    p->edge_reach_px = IntAtLeast(e, "reach_px", p->edge_reach_px, 1);
    e.Finish();
  }

  // passthrough
  if (r.Has("passthrough")) {
    MapReader w(r.Node("passthrough"), file, r.Key("passthrough"));
    Range(w, "x_m", &p->workspace.x_min_m, &p->workspace.x_max_m);
    Range(w, "y_m", &p->workspace.y_min_m, &p->workspace.y_max_m);
    Range(w, "z_m", &p->workspace.z_min_m, &p->workspace.z_max_m);
    w.Finish();
  }

  // voxel grid
  if (r.Has("voxel_grid")) {
    MapReader v(r.Node("voxel_grid"), file, r.Key("voxel_grid"));
    p->voxel_leaf_m = Positive(v, v.Key("leaf_m"), v.Get<double>("leaf_m", "a number",
                                                                  p->voxel_leaf_m));
    v.Finish();
  }

  // ground plane
  if (r.Has("ground")) {
    MapReader g(r.Node("ground"), file, r.Key("ground"));
    p->ground_distance_m = Positive(g, g.Key("distance_m"),
                                    g.Get<double>("distance_m", "a number", p->ground_distance_m));
    double tilt_deg = g.Get<double>("max_tilt_deg", "a number", p->ground_max_tilt_rad / kDeg);
    if (!(tilt_deg > 0 && tilt_deg < 90)) g.Fail(g.Key("max_tilt_deg"), "must be in (0, 90)");
    p->ground_max_tilt_rad = tilt_deg * kDeg;
    p->ground_max_iterations = IntAtLeast(g, "max_iterations", p->ground_max_iterations, 1);
    p->ground_probability = g.Get<double>("probability", "a number", p->ground_probability);
    if (!(p->ground_probability > 0 && p->ground_probability < 1)) {
      g.Fail(g.Key("probability"), "must be in (0, 1)");
    }
    p->ground_min_points = IntAtLeast(g, "min_points", p->ground_min_points, 3);
    p->ground_seed = g.Get<uint64_t>("seed", "a non-negative integer", p->ground_seed);
    g.Finish();
  }

  // clusters
  if (r.Has("clusters")) {
    MapReader c(r.Node("clusters"), file, r.Key("clusters"));
    p->cluster_tolerance_m = Positive(c, c.Key("tolerance_m"),
                                      c.Get<double>("tolerance_m", "a number",
                                                    p->cluster_tolerance_m));
    p->cluster_min_points = IntAtLeast(c, "min_points", p->cluster_min_points, 1);
    p->cluster_max_points = IntAtLeast(c, "max_points", p->cluster_max_points, 1);
    p->min_obstacle_height_m = NonNegative(c, c.Key("min_height_m"),
                                           c.Get<double>("min_height_m", "a number",
                                                         p->min_obstacle_height_m));
    p->cluster_fringe_fraction = c.Get<double>("fringe_fraction", "a number",
                                               p->cluster_fringe_fraction);
    if (!(p->cluster_fringe_fraction >= 0 && p->cluster_fringe_fraction < 1)) {
      c.Fail(c.Key("fringe_fraction"), "must be in [0, 1)");
    }
    c.Finish();
  }

  // octree radius search
  if (r.Has("search")) {
    MapReader s(r.Node("search"), file, r.Key("search"));
    p->search_radius_m = Positive(s, s.Key("radius_m"),
                                  s.Get<double>("radius_m", "a number", p->search_radius_m));
    p->search_step_m = Positive(s, s.Key("step_m"),
                                s.Get<double>("step_m", "a number", p->search_step_m));
    s.Finish();
  }
  r.Finish();
  ValidatePerceptionParams(*p, file, path);
}

PerceptionParams ParsePerceptionParams(const std::string& yaml_text, const std::string& file) {
  YAML::Node root = ParseYaml(yaml_text, file);
  PerceptionParams params;
  if (root.IsNull()) return params;
  if (!root.IsMap()) throw InputError(file, "(top level)", "must be a mapping");
  if (root["perception"].IsDefined() && !root["perception"].IsNull()) {
    ReadPerceptionParams(root["perception"], file, "perception", &params);
  }
  return params;
}

void ValidatePerceptionParams(const PerceptionParams& p, const std::string& file,
                              const std::string& path) {
  auto key = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  const Workspace& w = p.workspace;
  if (!(w.x_min_m < w.x_max_m && w.y_min_m < w.y_max_m && w.z_min_m < w.z_max_m)) {
    throw InputError(file, key("passthrough"), "every min must be below its max");
  }
  if (p.pixel_stride < 1) throw InputError(file, key("pixel_stride"), "must be at least 1");
  if (!(p.edge_jump_per_m > 0)) {
    throw InputError(file, key("edge_filter.jump_per_m"), "must be positive");
  }
  if (p.edge_reach_px < 1) {
    throw InputError(file, key("edge_filter.reach_px"), "must be at least 1");
  }
  if (!(p.cluster_fringe_fraction >= 0 && p.cluster_fringe_fraction < 1)) {
    throw InputError(file, key("clusters.fringe_fraction"), "must be in [0, 1)");
  }
  if (!(p.voxel_leaf_m > 0)) throw InputError(file, key("voxel_grid.leaf_m"), "must be positive");
  if (p.cluster_min_points > p.cluster_max_points) {
    throw InputError(file, key("clusters.min_points"), "must not exceed clusters.max_points");
  }
  if (!(p.cluster_tolerance_m >= p.voxel_leaf_m * 0.5)) {
    throw InputError(file, key("clusters.tolerance_m"),
                     "must be at least half the voxel leaf, or every voxel is its own cluster");
  }
  if (!(p.search_step_m <= std::sqrt(2.0) * p.search_radius_m + 1e-12)) {
    throw InputError(file, key("search.step_m"),
                     "must not exceed sqrt(2) search.radius_m, or the searches leave gaps");
  }
}

}  // namespace legi::scenario
