#include "legi/sensor/d435_noise.h"

#include <cmath>
#include <vector>

namespace legi::sensor {
namespace {

constexpr double kReferenceWidthPx = 848;  // pixel, the mode that f * B is given for

// standard normal deviates two at a time (Marsaglia's polar method) from a legi::Rng
class NormalPairs {
 public:
  explicit NormalPairs(Rng& rng) : rng_(rng) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double x, y, s;
    do {
      x = 2 * rng_.Uniform() - 1;
      y = 2 * rng_.Uniform() - 1;
      s = x * x + y * y;
    } while (s >= 1 || s == 0);
    double f = std::sqrt(-2 * std::log(s) / s);
    spare_ = y * f;
    has_spare_ = true;
    return x * f;
  }

 private:
  Rng& rng_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace

double FocalBaselinePxM(const scenario::DepthNoiseParams& p, int width_px) {
  return p.focal_baseline_px_mm * 1e-3 * (width_px / kReferenceWidthPx);
}

double AxialSigmaM(const scenario::DepthNoiseParams& p, double z_m, int width_px) {
  return z_m * z_m * p.subpixel / FocalBaselinePxM(p, width_px);
}

void ApplyD435Noise(const scenario::DepthNoiseParams& p, Rng& rng, DepthImage* image) {
  if (!p.enabled) return;
  const int w = image->intrinsics.width, h = image->intrinsics.height;
  std::vector<float>& z = image->depth_m;
  const std::vector<float> ideal = z;
  auto at = [&](int u, int v) { return ideal[static_cast<size_t>(v) * w + u]; };

  // flying pixels on depth edges, from the ideal depth so that they do not cascade
  if (p.flying_pixels && p.flying_probability > 0) {
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        float z0 = at(u, v);
        if (z0 <= 0) continue;
        float best = 0, other = 0;
        const int du[4] = {-1, 1, 0, 0}, dv[4] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
          int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || uu >= w || vv < 0 || vv >= h) continue;
          float zn = at(uu, vv);
          if (zn <= 0) continue;
          float jump = std::abs(zn - z0);
          if (jump > best) {
            best = jump;
            other = zn;
          }
        }
        if (best <= p.flying_edge_m) continue;
        if (rng.Uniform() >= p.flying_probability) continue;
        z[static_cast<size_t>(v) * w + u] = static_cast<float>(z0 + rng.Uniform() * (other - z0));
      }
    }
  }

  // axial noise, quantisation, range limits and the dead band, pixel by pixel
  NormalPairs normal(rng);
  const double fb_px_m = FocalBaselinePxM(p, w);
  const double k_sigma = p.subpixel / fb_px_m;  // 1 / metre
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      const double z_true = ideal[i];
      if (z_true <= 0) continue;
      double zi = z[i];
      if (p.axial && p.subpixel > 0) zi += k_sigma * z_true * z_true * normal.Next();
      if (p.depth_unit_m > 0) zi = std::round(zi / p.depth_unit_m) * p.depth_unit_m;
      bool invalid = (p.min_depth_m > 0 && zi < p.min_depth_m) ||
                     (p.max_depth_m > 0 && zi > p.max_depth_m) || zi <= 0;
      // the right imager is B to the right: it cannot see left columns closer than f*B/z
      if (p.dead_band && u < fb_px_m / z_true) invalid = true;
      z[i] = invalid ? 0.0f : static_cast<float>(zi);
    }
  }
}

}  // namespace legi::sensor
