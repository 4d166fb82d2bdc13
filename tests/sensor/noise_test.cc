// The D435 noise model: axial noise statistics, seeding, min depth, dead band, flying pixels.
#include "legi/sensor/d435_noise.h"

#include <gtest/gtest.h>

#include <cmath>

#include "legi/sensor/depth_camera.h"
#include "sensor_test_util.h"

namespace legi::sensor {
namespace {

constexpr int kW = 848, kH = 480;

// only the named artefact on, everything else off
scenario::CameraParams Only(const std::string& part) {
  scenario::CameraParams c;
  auto& n = c.noise;
  n.axial = part == "axial";
  n.dead_band = part == "dead_band";
  n.flying_pixels = part == "flying";
  n.min_depth_m = part == "min_depth" ? 0.195 : 0;
  n.max_depth_m = 0;
  n.depth_unit_m = 0;
  return c;
}

DepthImage Frame(double height_m, const scenario::CameraParams& c, uint64_t seed,
                 const std::string& extra = "") {
  test::World w(test::DownWorld(height_m, extra));
  DepthCamera cam(w.model.get(), w.camera, 0, c, seed);
  return cam.Capture(w.model.get(), w.data.get());
}

// mean and standard deviation of the valid pixels in the middle of the image
std::pair<double, double> CentreStats(const DepthImage& im) {
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int v = kH / 4; v < 3 * kH / 4; ++v) {
    for (int u = kW / 4; u < 3 * kW / 4; ++u) {
      double z = im.at(u, v);
      if (z <= 0) continue;
      sum += z, sum2 += z * z, ++n;
    }
  }
  double mean = sum / n;
  return {mean, std::sqrt(sum2 / n - mean * mean)};
}

TEST(Noise, AxialSigmaFormula) {
  scenario::DepthNoiseParams p;
  // Z^2 s / (f B): 0.08 / 21.2 px m at 1 m is 3.77 mm (docs/robot.md: 3.8 mm), 0.5 mm at 0.36 m
  EXPECT_NEAR(AxialSigmaM(p, 1.0, 848), 0.08 / 21.2, 1e-12);
  EXPECT_NEAR(AxialSigmaM(p, 0.36, 848), 0.49e-3, 0.01e-3);
  EXPECT_NEAR(AxialSigmaM(p, 2.0, 848), 4 * 0.08 / 21.2, 1e-12);
  // f scales with the width at the same field of view
  EXPECT_NEAR(AxialSigmaM(p, 1.0, 424), 2 * 0.08 / 21.2, 1e-12);
}

TEST(Noise, StdOnAFlatPlaneAtOneMetreFollowsTheFormula) {
  scenario::CameraParams c = Only("axial");
  DepthImage im = Frame(1.0, c, 7);
  auto [mean, sd] = CentreStats(im);
  const double expected = AxialSigmaM(c.noise, 1.0, kW);  // 3.77 mm
  EXPECT_NEAR(mean, 1.0, 1e-4);
  EXPECT_NEAR(sd, expected, 0.03 * expected);  // ~100k samples: sampling error ~0.2 %
  // the defaults (quantisation to 1 mm, dead band, range limits) keep it within a few percent
  DepthImage d = Frame(1.0, scenario::CameraParams{}, 7);
  auto [mean_d, sd_d] = CentreStats(d);
  EXPECT_NEAR(mean_d, 1.0, 1e-4);
  EXPECT_NEAR(sd_d, expected, 0.05 * expected);
  for (float z : d.depth_m) ASSERT_EQ(z, z == 0 ? 0.0f : std::round(z * 1000) / 1000.0f);
}

TEST(Noise, SameSeedSameFrameOtherSeedOther) {
  scenario::CameraParams c;  // every artefact on
  std::string box = "<geom type=\"box\" pos=\"0.1 0 0.1\" size=\"0.1 0.1 0.1\"/>";
  DepthImage a = Frame(1.0, c, 11, box), b = Frame(1.0, c, 11, box), o = Frame(1.0, c, 12, box);
  ASSERT_EQ(a.depth_m.size(), b.depth_m.size());
  // rendering may differ in the last bit: compare within a tolerance, never bit for bit
  double same = 0, other = 0;
  for (size_t i = 0; i < a.depth_m.size(); ++i) {
    same += std::abs(a.depth_m[i] - b.depth_m[i]);
    other += std::abs(a.depth_m[i] - o.depth_m[i]);
  }
  same /= a.depth_m.size();
  other /= a.depth_m.size();
  EXPECT_LT(same, 1e-5);
  EXPECT_GT(other, 1e-3);

  // the noise itself, on one ideal image, is exactly reproducible
  DepthImage ideal = Frame(1.0, Only("none"), 0, box);
  DepthImage x = ideal, y = ideal, z = ideal;
  Rng rx(5), ry(5), rz(6);
  ApplyD435Noise(c.noise, rx, &x);
  ApplyD435Noise(c.noise, ry, &y);
  ApplyD435Noise(c.noise, rz, &z);
  EXPECT_EQ(x.depth_m, y.depth_m);
  EXPECT_NE(x.depth_m, z.depth_m);
}

TEST(Noise, SuccessiveFramesHaveFreshNoise) {
  test::World w(test::DownWorld(1.0));
  DepthCamera cam(w.model.get(), w.camera, 0, Only("axial"), 3);
  w.data->time = 0;
  DepthImage a = cam.Capture(w.model.get(), w.data.get());
  w.data->time = 1.0 / 30;  // the next frame's tick (the camera's rate)
  DepthImage b = cam.Capture(w.model.get(), w.data.get());
  EXPECT_NE(a.depth_m, b.depth_m);
  // a frame's noise is that of its tick: the same tick again draws the same
  DepthImage b2 = cam.Capture(w.model.get(), w.data.get());
  EXPECT_EQ(b.depth_m, b2.depth_m);
  // and a reset replays them
  cam.Reset(3);
  w.data->time = 0;
  DepthImage c = cam.Capture(w.model.get(), w.data.get());
  double diff = 0;
  for (size_t i = 0; i < a.depth_m.size(); ++i) diff += std::abs(a.depth_m[i] - c.depth_m[i]);
  EXPECT_LT(diff / a.depth_m.size(), 1e-5);
}

TEST(Noise, DeadBandAtTheLeftEdge) {
  scenario::CameraParams c = Only("dead_band");
  for (double h : {1.0, 0.5}) {
    DepthImage im = Frame(h, c, 1);
    // columns u < f B / z are invalid: 21.2 px at 1 m, 42.4 px at 0.5 m
    const double band = FocalBaselinePxM(c.noise, kW) / h;
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < 60; ++u) {
        if (u < band - 0.5) {
          ASSERT_EQ(im.at(u, v), 0.0f) << u << " " << v << " at " << h;
        }
        if (u > band + 0.5) {
          ASSERT_GT(im.at(u, v), 0.0f) << u << " " << v << " at " << h;
        }
      }
      ASSERT_GT(im.at(kW - 1, v), 0.0f);  // not on the right edge
    }
  }
  // switched off: no band
  DepthImage off = Frame(1.0, Only("none"), 1);
  for (int v = 0; v < kH; ++v) ASSERT_GT(off.at(0, v), 0.0f);
}

TEST(Noise, BelowMinimumDepthIsInvalid) {
  scenario::CameraParams c = Only("min_depth");
  DepthImage near = Frame(0.15, c, 1);
  for (float z : near.depth_m) ASSERT_EQ(z, 0.0f);
  DepthImage ok = Frame(0.25, c, 1);
  for (float z : ok.depth_m) ASSERT_NEAR(z, 0.25, 1e-3);
  // a box top 0.12 m under the camera invalid, the floor around it valid
  DepthImage box =
      Frame(0.4, c, 1, "<geom type=\"box\" pos=\"0 0 0.14\" size=\"0.03 0.03 0.14\"/>");
  EXPECT_EQ(box.at(kW / 2, kH / 2), 0.0f);
  EXPECT_NEAR(box.at(10, 10), 0.4, 1e-3);
  // switched off: valid again
  DepthImage off = Frame(0.15, Only("none"), 1);
  for (float z : off.depth_m) ASSERT_NEAR(z, 0.15, 1e-3);
}

TEST(Noise, FlyingPixelsAtDepthEdges) {
  std::string box = "<geom type=\"box\" pos=\"0 0 0.15\" size=\"0.15 0.1 0.15\"/>";
  DepthImage ideal = Frame(1.0, Only("none"), 1, box);
  scenario::CameraParams c = Only("flying");
  c.noise.flying_probability = 1;
  DepthImage fly = Frame(1.0, c, 1, box);
  // every changed pixel lies on an edge (a neighbour's ideal depth jumps) and between its sides
  int changed = 0;
  for (int v = 1; v < kH - 1; ++v) {
    for (int u = 1; u < kW - 1; ++u) {
      float z0 = ideal.at(u, v), z = fly.at(u, v);
      float lo = z0, hi = z0;
      for (auto [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
        lo = std::min(lo, ideal.at(u + du, v + dv));
        hi = std::max(hi, ideal.at(u + du, v + dv));
      }
      if (std::abs(z - z0) < 1e-6) continue;
      ++changed;
      ASSERT_GT(hi - lo, c.noise.flying_edge_m) << u << " " << v;
      ASSERT_GE(z, lo - 1e-6);
      ASSERT_LE(z, hi + 1e-6);
    }
  }
  // the box top's outline (0.7 m against the floor at 1 m): a few hundred pixels on each side
  EXPECT_GT(changed, 500);
  EXPECT_LT(changed, 6000);
  // probability 0: none
  c.noise.flying_probability = 0;
  DepthImage none = Frame(1.0, c, 1, box);
  double diff = 0;
  for (size_t i = 0; i < none.depth_m.size(); ++i) {
    diff += std::abs(none.depth_m[i] - ideal.depth_m[i]);
  }
  EXPECT_LT(diff, 1e-3);
}

TEST(Noise, DisabledIsTheIdealDepth) {
  scenario::CameraParams c;
  c.noise.enabled = false;
  DepthImage im = Frame(1.0, c, 1);
  for (float z : im.depth_m) ASSERT_NEAR(z, 1.0, 1e-3);
}

}  // namespace
}  // namespace legi::sensor
