// The simulated depth camera's settings (a RealSense D435): resolution, frame rate and noise.
//
// Plain data with D435 defaults (docs/robot.md "The sensor"); YAML is layered over the defaults and
// parsed strictly like the scenario file: unknown keys, wrong types and impossible values throw
// legi::InputError naming the file and the key (for example "camera.noise.subpixel").
//
//   camera:
//     width_px: 848
//     height_px: 480
//     rate_hz: 30              # simulation time
//     rgb: false
//     noise:
//       enabled: true          # off: the ideal renderer's depth
//       axial: true            # sigma_z = Z^2 * subpixel / (f * B)
//       subpixel: 0.08
//       focal_baseline_px_mm: 21200
//       min_depth_mm: 195      # closer is invalid; 0 switches it off
//       max_depth_m: 10        # farther is invalid; 0 switches it off
//       dead_band: true        # left edge columns the right imager cannot see
//       flying_pixels: true
//       flying_edge_mm: 40     # depth jump between neighbours that makes an edge
//       flying_probability: 0.3
//       depth_unit_mm: 1       # quantisation of the output; 0 switches it off
#pragma once

#include <string>

namespace YAML {
class Node;
}

namespace legi::scenario {

struct DepthNoiseParams {
  bool enabled = true;                 // master switch: off gives the ideal depth
  bool axial = true;                   // Gaussian depth noise growing with Z^2
  double subpixel = 0.08;              // pixel, RMS disparity error (0.08 textured .. 0.2)
  double focal_baseline_px_mm = 21200; // pixel millimetre, f * B at 848 px wide (scaled to width)
  double min_depth_m = 0.195;          // metre, closer is invalid (0: off)
  double max_depth_m = 10.0;           // metre, farther is invalid (0: off)
  bool dead_band = true;               // left columns with no match in the right imager invalid
  bool flying_pixels = true;           // depth edges blend the two sides
  double flying_edge_m = 0.04;         // metre, neighbour depth jump that marks an edge
  double flying_probability = 0.3;     // chance that an edge pixel flies
  double depth_unit_m = 0.001;         // metre, output quantisation (0: off)
};

struct CameraParams {
  int width_px = 848;   // pixel, the D435's recommended depth mode
  int height_px = 480;  // pixel
  double rate_hz = 30;  // Hz, simulation time
  bool rgb = false;     // also read back the colour image
  DepthNoiseParams noise;
};

// Reads a `camera:` mapping (the node itself, found at `path`, for example "camera") over the
// defaults. Throws legi::InputError naming file and key.
CameraParams ReadCameraParams(const YAML::Node& node, const std::string& file,
                              const std::string& path = "camera");

// The `camera:` mapping of a YAML file (defaults when the file has none; other top-level keys are
// left to their own readers). Throws legi::InputError.
CameraParams LoadCameraParams(const std::string& path);

// The same from YAML text (`file` names it in errors).
CameraParams ParseCameraParams(const std::string& yaml_text, const std::string& file);

}  // namespace legi::scenario
