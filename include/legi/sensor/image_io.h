// Writing images for a person to look at: depth frames and colour as PNG.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "legi/common/depth_image.h"

namespace legi::sensor {

// 8-bit PNG, rows top first; channels 1 (grey), 3 (RGB) or 4 (RGBA). Throws legi::RunError.
void WritePng(const std::string& path, int width_px, int height_px, int channels,
              const std::vector<uint8_t>& pixels);

// depth to RGB for the eye: near bright, far dark over [min_m, max_m], invalid pixels red
std::vector<uint8_t> DepthToRgb(const DepthImage& image, double min_m, double max_m);

}  // namespace legi::sensor
