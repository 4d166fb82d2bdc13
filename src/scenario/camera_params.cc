#include "legi/scenario/camera_params.h"

#include <yaml-cpp/yaml.h>

#include "legi/common/error.h"
#include "yaml_reader.h"

namespace legi::scenario {
namespace {

DepthNoiseParams ReadNoise(const YAML::Node& node, const std::string& file,
                           const std::string& path) {
  MapReader r(node, file, path);
  DepthNoiseParams n;
  auto number = [&](const char* key, double fallback) {
    return Finite(r, r.Key(key), r.Get<double>(key, "a number", fallback));
  };
  auto non_negative = [&](const char* key, double fallback) {
    return NonNegative(r, r.Key(key), number(key, fallback));
  };
  n.enabled = r.Get<bool>("enabled", "true or false", n.enabled);
  n.axial = r.Get<bool>("axial", "true or false", n.axial);
  n.subpixel = non_negative("subpixel", n.subpixel);
  n.focal_baseline_px_mm = Positive(r, r.Key("focal_baseline_px_mm"),
                                    number("focal_baseline_px_mm", n.focal_baseline_px_mm));
  n.min_depth_m = non_negative("min_depth_mm", n.min_depth_m / kMm) * kMm;
  n.max_depth_m = non_negative("max_depth_m", n.max_depth_m);
  if (n.max_depth_m > 0 && n.max_depth_m <= n.min_depth_m) {
    r.Fail(r.Key("max_depth_m"), "must be above min_depth_mm (or 0 for no limit)");
  }
  n.dead_band = r.Get<bool>("dead_band", "true or false", n.dead_band);
  n.flying_pixels = r.Get<bool>("flying_pixels", "true or false", n.flying_pixels);
  n.flying_edge_m = Positive(r, r.Key("flying_edge_mm"),
                             number("flying_edge_mm", n.flying_edge_m / kMm)) * kMm;
  n.flying_probability = non_negative("flying_probability", n.flying_probability);
  if (n.flying_probability > 1) r.Fail(r.Key("flying_probability"), "must be within [0, 1]");
  n.depth_unit_m = non_negative("depth_unit_mm", n.depth_unit_m / kMm) * kMm;
  r.Finish();
  return n;
}

}  // namespace

CameraParams ReadCameraParams(const YAML::Node& node, const std::string& file,
                              const std::string& path) {
  MapReader r(node, file, path);
  CameraParams c;
  c.width_px = r.Get<int>("width_px", "an integer", c.width_px);
  c.height_px = r.Get<int>("height_px", "an integer", c.height_px);
  // mujoco's offscreen buffer and llvmpipe both handle this range; beyond is a typo
  if (c.width_px < 16 || c.width_px > 4096) r.Fail(r.Key("width_px"), "must be within [16, 4096]");
  if (c.height_px < 16 || c.height_px > 4096) {
    r.Fail(r.Key("height_px"), "must be within [16, 4096]");
  }
  c.rate_hz = Positive(r, r.Key("rate_hz"), r.Get<double>("rate_hz", "a number", c.rate_hz));
  if (c.rate_hz > 1000) r.Fail(r.Key("rate_hz"), "must be at most 1000 Hz");
  c.rgb = r.Get<bool>("rgb", "true or false", c.rgb);
  if (r.Has("noise")) c.noise = ReadNoise(r.Node("noise"), file, r.Key("noise"));
  r.Finish();
  return c;
}

CameraParams LoadCameraParams(const std::string& path) {
  YAML::Node root = LoadYamlFile(path);
  MapReader r(root, path, "");
  if (!r.Has("camera")) return CameraParams{};
  return ReadCameraParams(r.Node("camera"), path, "camera");
}

CameraParams ParseCameraParams(const std::string& yaml_text, const std::string& file) {
  YAML::Node root = ParseYaml(yaml_text, file);
  if (root.IsNull()) return CameraParams{};
  MapReader r(root, file, "");
  if (!r.Has("camera")) return CameraParams{};
  return ReadCameraParams(r.Node("camera"), file, "camera");
}

}  // namespace legi::scenario
