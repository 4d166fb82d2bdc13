#include "legi/sensor/d435_noise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "legi/common/vectorize.h"

namespace legi::sensor {
namespace {

constexpr double kReferenceWidthPx = 848;  // pixel, the mode that f * B is given for

// inverse of the standard normal CDF (P. J. Acklam's rational approximation, relative error
// 1.15e-9), for p in (0, 1)
double InverseNormalCdf(double p) {
  static const double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                              -2.759285104469687e+02, 1.383577518672690e+02,
                              -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                              -1.556989798598866e+02, 6.680131188771972e+01,
                              -1.328068155288572e+01};
  static const double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                              -2.400758277161838e+00, -2.549732539343734e+00,
                              4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[4] = {7.784695709041462e-03, 3.224671290700398e-01,
                              2.445134137142996e+00, 3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo || p > 1 - lo) {
    double q = std::sqrt(-2 * std::log(p < lo ? p : 1 - p));
    double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    return p < lo ? x : -x;
  }
  double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// standard normal deviates by inverse transform: a table of the inverse CDF at 2048 quantiles,
// linear in between, exact in the outermost bins (tails beyond 3.3 sigma); two deviates from
// 26 bits each of one legi::Rng draw. Several times faster than Box-Muller: no log per pixel.
class FastNormal {
 public:
  explicit FastNormal(Rng& rng) : rng_(rng) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return FromBits(spare_);
    }
    const auto bits = static_cast<uint64_t>(rng_.Uniform() * 0x1.0p53);  // 53 random bits
    spare_ = static_cast<uint32_t>(bits & kMask);
    has_spare_ = true;
    return FromBits(static_cast<uint32_t>((bits >> kBits) & kMask));
  }

 private:
  static constexpr int kBits = 26;                 // bits per deviate
  static constexpr uint32_t kMask = (1u << kBits) - 1;
  static constexpr int kBins = 2048;               // table resolution
  static constexpr int kFracBits = kBits - 11;     // 2^11 = kBins

  static const std::vector<double>& Table() {
    static const std::vector<double> t = [] {
      std::vector<double> v(kBins + 1, 0.0);
      for (int i = 1; i < kBins; ++i) v[i] = InverseNormalCdf(static_cast<double>(i) / kBins);
      return v;
    }();
    return t;
  }

  static double FromBits(uint32_t u) {
    const uint32_t i = u >> kFracBits;
    if (i == 0 || i == kBins - 1) return InverseNormalCdf((u + 0.5) * 0x1.0p-26);
    const double f = (u & ((1u << kFracBits) - 1)) * (1.0 / (1u << kFracBits));
    const std::vector<double>& t = Table();
    return t[i] + f * (t[i + 1] - t[i]);
  }

  Rng& rng_;
  bool has_spare_ = false;
  uint32_t spare_ = 0;
};

// maybe[u] = 1 where pixel (u, v) of the w x h depth image may have a neighbour (left, right,
// up, down) with depth more than edge_m away from its own: every pixel of the image's border,
// and inner pixels with depth where some neighbour with depth is that far
void MarkPossibleEdges(const float* depth, int w, int h, int v, float edge_m, uint8_t* maybe) {
  if (v == 0 || v == h - 1 || w < 3) {
    std::fill(maybe, maybe + w, uint8_t{1});
    return;
  }
  const float* row = depth + static_cast<size_t>(v) * w;
  const float* up = row - w;
  const float* down = row + w;
  maybe[0] = maybe[w - 1] = 1;
  for (int u = 1; u < w - 1; ++u) {
    const float z0 = row[u];
    auto far = [&](float n) { return (n > 0.0f) & (std::abs(n - z0) > edge_m); };
    const int any_far = far(row[u - 1]) | far(row[u + 1]) | far(up[u]) | far(down[u]);
    maybe[u] = static_cast<uint8_t>((z0 > 0.0f) & any_far);
  }
}

// the per-pixel part of the model
struct PixelNoise {
  bool axial;           // add the axial noise (deviates are drawn only then)
  double k_sigma;       // axial sigma / z^2, 1 / metre
  double fb_px_m;       // focal length times baseline, pixel metre
  bool quantise;
  double per_unit, depth_unit_m;
  double min_depth_m, max_depth_m;  // 0: no limit
  bool dead_band;
};

// One row: z_out[u] (the depth so far, flying pixels in) gets the axial noise (deviate[u], a
// standard normal), is rounded to the depth unit, and is 0 when out of range or in the dead band;
// pixels without true depth are left as they are. Branch-free so that it vectorises.
LEGI_TARGET_CLONES_AVX2 void NoiseRow(const PixelNoise& noise, int w,
                                      const float* __restrict z_true,
                                      const double* __restrict deviate,
                                      float* __restrict z_out) {
  const PixelNoise n = noise;
  for (int u = 0; u < w; ++u) {
    const double zt = z_true[u];
    double zi = z_out[u];
    zi = n.axial ? zi + n.k_sigma * zt * zt * deviate[u] : zi;
    // round half up (zi > 0 where it matters; negative values are invalid below anyway)
    const double rounded = std::trunc(zi * n.per_unit + 0.5) * n.depth_unit_m;
    zi = (n.quantise & (zi > 0)) ? rounded : zi;
    bool invalid = (n.min_depth_m > 0) & (zi < n.min_depth_m);
    invalid |= (n.max_depth_m > 0) & (zi > n.max_depth_m);
    invalid |= zi <= 0;
    // the right imager is B to the right: it cannot see left columns closer than f*B/z
    invalid |= n.dead_band & (u * zt < n.fb_px_m);
    const float out = invalid ? 0.0f : static_cast<float>(zi);
    z_out[u] = zt <= 0 ? z_out[u] : out;
  }
}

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

  // flying pixels on depth edges, from the ideal depth so that they do not cascade. Few pixels
  // lie on an edge: a branch-free pass over each row marks the ones that may (a superset), and
  // only those take the exact test and the random draws, in the same order as a plain scan.
  if (p.flying_pixels && p.flying_probability > 0) {
    std::vector<uint8_t> maybe(w);
    // a little below the threshold in float, so that the mark never misses a pixel
    const float edge_lo = static_cast<float>(p.flying_edge_m) * (1.0f - 1e-5f);
    for (int v = 0; v < h; ++v) {
      MarkPossibleEdges(ideal.data(), w, h, v, edge_lo, maybe.data());
      for (int u = 0; u < w; ++u) {
        if (!maybe[u]) continue;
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

  // axial noise, quantisation, range limits and the dead band, row by row: the row's deviates
  // first (one per pixel with depth, in order), then the arithmetic without branches
  FastNormal normal(rng);
  PixelNoise n;
  n.fb_px_m = FocalBaselinePxM(p, w);
  n.k_sigma = p.subpixel / n.fb_px_m;  // 1 / metre
  n.quantise = p.depth_unit_m > 0;
  n.per_unit = n.quantise ? 1 / p.depth_unit_m : 0;  // 1 / metre
  n.depth_unit_m = p.depth_unit_m;
  n.min_depth_m = p.min_depth_m;
  n.max_depth_m = p.max_depth_m;
  n.dead_band = p.dead_band;
  n.axial = p.axial && p.subpixel > 0;
  std::vector<double> deviate(w, 0.0);
  for (int v = 0; v < h; ++v) {
    const size_t row = static_cast<size_t>(v) * w;
    if (n.axial) {
      for (int u = 0; u < w; ++u) deviate[u] = ideal[row + u] <= 0 ? 0.0 : normal.Next();
    }
    NoiseRow(n, w, ideal.data() + row, deviate.data(), z.data() + row);
  }
}

}  // namespace legi::sensor
