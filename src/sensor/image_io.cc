#include "legi/sensor/image_io.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "legi/common/error.h"

namespace legi::sensor {
namespace {

void Put32(std::vector<uint8_t>* out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<uint8_t>(v >> s));
}

// one PNG chunk: length, type, data, CRC over type and data
void Chunk(std::vector<uint8_t>* out, const char* type, const std::vector<uint8_t>& data) {
  Put32(out, static_cast<uint32_t>(data.size()));
  size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data.begin(), data.end());
  uLong crc = crc32(0L, out->data() + start, static_cast<uInt>(out->size() - start));
  Put32(out, static_cast<uint32_t>(crc));
}

}  // namespace

void WritePng(const std::string& path, int width_px, int height_px, int channels,
              const std::vector<uint8_t>& pixels) {
  static const uint8_t kColourType[5] = {0, 0, 0, 2, 6};
  if (channels != 1 && channels != 3 && channels != 4) throw RunError("PNG: 1, 3 or 4 channels");
  const size_t row = static_cast<size_t>(width_px) * channels;
  if (pixels.size() != row * height_px) throw RunError("PNG: pixel count does not match size");

  // rows with filter byte 0, deflated
  std::vector<uint8_t> raw;
  raw.reserve((row + 1) * height_px);
  for (int v = 0; v < height_px; ++v) {
    raw.push_back(0);
    raw.insert(raw.end(), pixels.begin() + v * row, pixels.begin() + (v + 1) * row);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<uint8_t> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6) !=
      Z_OK) {
    throw RunError("PNG: zlib failed for " + path);
  }
  packed.resize(packed_size);

  // signature, header, data, end
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> header;
  Put32(&header, static_cast<uint32_t>(width_px));
  Put32(&header, static_cast<uint32_t>(height_px));
  header.insert(header.end(), {8, kColourType[channels], 0, 0, 0});
  Chunk(&png, "IHDR", header);
  Chunk(&png, "IDAT", packed);
  Chunk(&png, "IEND", {});
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!f) throw RunError("PNG: cannot write " + path);
}

std::vector<uint8_t> DepthToRgb(const DepthImage& image, double min_m, double max_m) {
  std::vector<uint8_t> rgb;
  rgb.reserve(image.depth_m.size() * 3);
  for (float z : image.depth_m) {
    if (z <= 0) {
      rgb.insert(rgb.end(), {200, 0, 0});
      continue;
    }
    double t = std::clamp((max_m - z) / (max_m - min_m), 0.0, 1.0);
    auto g = static_cast<uint8_t>(std::lround(30 + 225 * t));
    rgb.insert(rgb.end(), {g, g, g});
  }
  return rgb;
}

}  // namespace legi::sensor
