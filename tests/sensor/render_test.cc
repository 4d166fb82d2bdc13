// The offscreen renderer: metric depth, intrinsics, no-hit pixels, teardown, GL errors.
#include <algorithm>
#include <cmath>
#include "legi/sensor/depth_renderer.h"

#include <GL/gl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "legi/common/error.h"
#include "sensor_test_util.h"

namespace legi::sensor {
namespace {

constexpr int kW = 848, kH = 480;

class PlaneDepth : public ::testing::TestWithParam<double> {};

TEST_P(PlaneDepth, MetricDepthOfAPlaneAtAKnownDistance) {
  const double h = GetParam();
  test::World w(test::DownWorld(h));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth;
  r.Render(w.model.get(), w.data.get(), &depth);
  ASSERT_EQ(depth.size(), static_cast<size_t>(kW * kH));
  // the clip planes scale with the model's extent (3 here)
  EXPECT_NEAR(r.near_m(), 0.01 * 3, 1e-6);
  EXPECT_NEAR(r.far_m(), 50 * 3, 1e-4);
  // planar depth: the same in every pixel, within 24-bit depth buffer precision
  double max_error = 0;
  for (float z : depth) max_error = std::max(max_error, std::abs(z - h));
  EXPECT_LT(max_error, 1e-3 * h) << "height " << h;
}

INSTANTIATE_TEST_SUITE_P(Heights, PlaneDepth, ::testing::Values(0.3, 1.0, 2.5));

TEST(Render, IntrinsicsFromTheFieldOfView) {
  test::World w(test::DownWorld(1.0));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  const Intrinsics& k = r.intrinsics();
  EXPECT_EQ(k.width, kW);
  EXPECT_EQ(k.height, kH);
  EXPECT_NEAR(k.fy, 240 / std::tan(29 * M_PI / 180), 1e-9);
  EXPECT_DOUBLE_EQ(k.fx, k.fy);
  EXPECT_DOUBLE_EQ(k.cx, 423.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  // the horizontal field of view follows, close to the D435's 87 deg
  double hfov_deg = 2 * std::atan(kW / 2.0 / k.fx) * 180 / M_PI;
  EXPECT_NEAR(hfov_deg, 87, 2.5);
}

TEST(Render, BoxDeprojectsToItsPositionThroughTheIntrinsics) {
  // box top at z = 0.3 (depth 0.7 from the camera at 1 m), off the optical axis on both axes
  const double bx = 0.1337, by = -0.0713, hx = 0.1, hy = 0.05, top = 0.3;
  test::World w(test::DownWorld(1.0, "<geom type=\"box\" pos=\"" + std::to_string(bx) + " " +
                                         std::to_string(by) + " 0.25\" size=\"0.1 0.05 0.05\"/>"));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth;
  r.Render(w.model.get(), w.data.get(), &depth);
  const Intrinsics& k = r.intrinsics();

  // the pixels of the top face, deprojected to the optical frame (x right = world x,
  // y down = world -y, z forward = world -z for this camera)
  int umin = kW, umax = -1, vmin = kH, vmax = -1;
  int count = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      float z = depth[static_cast<size_t>(v) * kW + u];
      if (std::abs(z - (1 - top)) > 2e-3) continue;
      ++count;
      double x = (u - k.cx) * z / k.fx, y = (v - k.cy) * z / k.fy;
      EXPECT_LE(std::abs(x - bx), hx + 2.5e-3);
      EXPECT_LE(std::abs(-y - by), hy + 2.5e-3);
      umin = std::min(umin, u), umax = std::max(umax, u);
      vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    }
  }
  ASSERT_GT(count, 1000);
  // the box's extent in pixels: its edges within a pixel
  const double z = 1 - top;
  EXPECT_NEAR(umin, k.cx + k.fx * (bx - hx) / z, 1.0);
  EXPECT_NEAR(umax, k.cx + k.fx * (bx + hx) / z, 1.0);
  EXPECT_NEAR(vmin, k.cy + k.fy * (-by - hy) / z, 1.0);
  EXPECT_NEAR(vmax, k.cy + k.fy * (-by + hy) / z, 1.0);
  // half-pixel convention: the centre of the hit columns is the projected centre, within half a
  // pixel (cx = W / 2 would put it half a pixel off)
  EXPECT_NEAR((umin + umax) / 2.0, k.cx + k.fx * bx / z, 0.5);
  EXPECT_NEAR((vmin + vmax) / 2.0, k.cy - k.fy * by / z, 0.5);
}

TEST(Render, HalfPixelConventionOnACentredBox) {
  // a box centred on the optical axis covers columns symmetric about cx = W / 2 - 0.5
  test::World w(
      test::DownWorld(1.0, "<geom type=\"box\" pos=\"0 0 0.25\" size=\"0.1 0.05 0.05\"/>"));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth;
  r.Render(w.model.get(), w.data.get(), &depth);
  int v = kH / 2, first = -1, last = -1;
  for (int u = 0; u < kW; ++u) {
    if (std::abs(depth[static_cast<size_t>(v) * kW + u] - 0.7f) < 2e-3) {
      if (first < 0) first = u;
      last = u;
    }
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(first + last, kW - 1);
  EXPECT_DOUBLE_EQ((first + last) / 2.0, r.intrinsics().cx);
}

TEST(Render, NoHitPixelsAreInvalid) {
  // no floor: only a small box under the camera
  test::World w(test::DownWorld(1.0, "<geom type=\"box\" pos=\"0 0 0.25\" size=\"0.1 0.1 0.05\"/>",
                                /*floor=*/false));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth;
  r.Render(w.model.get(), w.data.get(), &depth);
  EXPECT_EQ(depth[0], 0.0f);
  EXPECT_EQ(depth[kW - 1], 0.0f);
  EXPECT_EQ(depth[static_cast<size_t>(kH - 1) * kW], 0.0f);
  EXPECT_NEAR(depth[static_cast<size_t>(kH / 2) * kW + kW / 2], 0.7, 1e-3);
  int invalid = 0;
  for (float z : depth) invalid += z == 0.0f;
  EXPECT_GT(invalid, kW * kH / 2);
  for (float z : depth) ASSERT_TRUE(z == 0.0f || std::abs(z - 0.7f) < 0.35f);
}

TEST(Render, RgbReadback) {
  test::World w(test::DownWorld(1.0, "<geom type=\"box\" pos=\"0 0 0.25\" size=\"0.1 0.1 0.05\" "
                                     "rgba=\"1 0 0 1\"/>"));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth;
  std::vector<uint8_t> rgb;
  r.Render(w.model.get(), w.data.get(), &depth, &rgb);
  ASSERT_EQ(rgb.size(), static_cast<size_t>(kW * kH * 3));
  // the red box in the middle is redder than it is green
  size_t c = (static_cast<size_t>(kH / 2) * kW + kW / 2) * 3;
  EXPECT_GT(rgb[c], 60);
  EXPECT_GT(rgb[c], 2 * rgb[c + 1]);
}

// a depth-only render (segmentation shading, no decor) sees the same depth as a colour render
TEST(Render, DepthOnlyMatchesTheColourRender) {
  test::World w(test::DownWorld(1.0, "<geom type=\"box\" pos=\"0.1 0 0.25\" size=\"0.1 0.1 0.05\"/>"
                                     "<geom type=\"sphere\" pos=\"-0.15 0.1 0.1\" size=\"0.08\"/>"));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth_only, with_rgb;
  std::vector<uint8_t> rgb;
  r.Render(w.model.get(), w.data.get(), &depth_only);
  r.Render(w.model.get(), w.data.get(), &with_rgb, &rgb);
  ASSERT_EQ(depth_only.size(), with_rgb.size());
  double worst = 0;
  for (size_t i = 0; i < depth_only.size(); ++i) {
    worst = std::max(worst, static_cast<double>(std::abs(depth_only[i] - with_rgb[i])));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Render, CreateAndDestroyManyTimes) {
  // teardown order (mjr_freeContext, mjv_freeScene, OSMesa) exercised 20 times, and two
  // renderers alive at once, rendering in turns
  test::World w(test::DownWorld(1.0));
  std::vector<float> depth;
  for (int i = 0; i < 20; ++i) {
    DepthRenderer r(w.model.get(), w.camera, kW, kH);
    r.Render(w.model.get(), w.data.get(), &depth);
    ASSERT_NEAR(depth[depth.size() / 2], 1.0, 1e-3) << "round " << i;
  }
  DepthRenderer a(w.model.get(), w.camera, kW, kH);
  {
    DepthRenderer b(w.model.get(), w.camera, 320, 240);
    std::vector<float> other;
    for (int i = 0; i < 3; ++i) {
      a.Render(w.model.get(), w.data.get(), &depth);
      b.Render(w.model.get(), w.data.get(), &other);
      ASSERT_EQ(other.size(), 320u * 240u);
      ASSERT_NEAR(other[other.size() / 2], 1.0, 1e-3);
    }
  }
  a.Render(w.model.get(), w.data.get(), &depth);
  EXPECT_NEAR(depth[depth.size() / 2], 1.0, 1e-3);
}

TEST(Render, RenderingAgainReusesTheCallersImages) {
  test::World w(test::DownWorld(1.0));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  std::vector<float> depth;
  std::vector<uint8_t> rgb;
  r.Render(w.model.get(), w.data.get(), &depth, &rgb);
  ASSERT_EQ(rgb.size(), static_cast<size_t>(kW * kH * 3));
  const float* depth_data = depth.data();
  const uint8_t* rgb_data = rgb.data();
  for (int i = 0; i < 3; ++i) {
    r.Render(w.model.get(), w.data.get(), &depth, i % 2 ? &rgb : nullptr);
    EXPECT_EQ(depth.data(), depth_data);
    EXPECT_EQ(rgb.data(), rgb_data);
  }
}

TEST(Render, GlInfoIsRecorded) {
  test::World w(test::DownWorld(1.0));
  DepthRenderer r(w.model.get(), w.camera, kW, kH);
  EXPECT_FALSE(r.gl_info().vendor.empty());
  EXPECT_FALSE(r.gl_info().renderer.empty());
  EXPECT_FALSE(r.gl_info().version.empty());
  std::cout << "GL: " << r.gl_info().vendor << " | " << r.gl_info().renderer << " | "
            << r.gl_info().version << "\n";
}

TEST(Render, GlErrorsAreReported) {
  OsMesaContext gl(16, 16);
  glEnable(0x7fff);  // no such capability: GL_INVALID_ENUM
  EXPECT_THROW(CheckGlErrors("a test"), RunError);
  EXPECT_NO_THROW(CheckGlErrors("a test"));  // reading the error cleared it
}

TEST(Render, BadCameraIdThrows) {
  test::World w(test::DownWorld(1.0));
  EXPECT_THROW(DepthRenderer(w.model.get(), 5, kW, kH), RunError);
}

}  // namespace
}  // namespace legi::sensor
