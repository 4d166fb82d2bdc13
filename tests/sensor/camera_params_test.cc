// The camera's settings: D435 defaults, YAML over them, strict errors naming the key.
#include "legi/scenario/camera_params.h"

#include <gtest/gtest.h>

#include "legi/common/error.h"

namespace legi::scenario {
namespace {

TEST(CameraParams, DefaultsAreTheD435) {
  CameraParams c;
  EXPECT_EQ(c.width_px, 848);
  EXPECT_EQ(c.height_px, 480);
  EXPECT_DOUBLE_EQ(c.rate_hz, 30);
  EXPECT_TRUE(c.noise.enabled);
  EXPECT_DOUBLE_EQ(c.noise.subpixel, 0.08);
  EXPECT_DOUBLE_EQ(c.noise.focal_baseline_px_mm, 21200);
  EXPECT_DOUBLE_EQ(c.noise.min_depth_m, 0.195);
  // a file without camera: the defaults
  CameraParams d = ParseCameraParams("name: x\n", "s.yaml");
  EXPECT_EQ(d.width_px, 848);
  EXPECT_TRUE(d.noise.dead_band);
}

TEST(CameraParams, YamlOverDefaultsInSiUnits) {
  CameraParams c = ParseCameraParams(
      "camera:\n  rate_hz: 15\n  rgb: true\n  width_px: 640\n"
      "  noise: {subpixel: 0.2, min_depth_mm: 280, dead_band: false, flying_edge_mm: 25,\n"
      "          flying_probability: 0.5, depth_unit_mm: 0, axial: false}\n",
      "s.yaml");
  EXPECT_DOUBLE_EQ(c.rate_hz, 15);
  EXPECT_TRUE(c.rgb);
  EXPECT_EQ(c.width_px, 640);
  EXPECT_EQ(c.height_px, 480);
  EXPECT_DOUBLE_EQ(c.noise.subpixel, 0.2);
  EXPECT_NEAR(c.noise.min_depth_m, 0.28, 1e-12);
  EXPECT_FALSE(c.noise.dead_band);
  EXPECT_FALSE(c.noise.axial);
  EXPECT_NEAR(c.noise.flying_edge_m, 0.025, 1e-12);
  EXPECT_DOUBLE_EQ(c.noise.flying_probability, 0.5);
  EXPECT_DOUBLE_EQ(c.noise.depth_unit_m, 0);
  EXPECT_TRUE(c.noise.flying_pixels);  // untouched default
}

void ExpectError(const std::string& yaml, const std::string& key) {
  SCOPED_TRACE(yaml);
  try {
    ParseCameraParams(yaml, "s.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

TEST(CameraParams, StrictErrorsNameTheKey) {
  ExpectError("camera: {fps: 30}\n", "camera.fps");
  ExpectError("camera: {rate_hz: fast}\n", "camera.rate_hz");
  ExpectError("camera: {rate_hz: 0}\n", "camera.rate_hz");
  ExpectError("camera: {width_px: 2.5}\n", "camera.width_px");
  ExpectError("camera: {width_px: 4}\n", "camera.width_px");
  ExpectError("camera: {rgb: maybe}\n", "camera.rgb");
  ExpectError("camera: {noise: {sigma: 1}}\n", "camera.noise.sigma");
  ExpectError("camera: {noise: {subpixel: -1}}\n", "camera.noise.subpixel");
  ExpectError("camera: {noise: {flying_probability: 2}}\n", "camera.noise.flying_probability");
  ExpectError("camera: {noise: {min_depth_mm: 500, max_depth_m: 0.4}}\n",
              "camera.noise.max_depth_m");
  ExpectError("camera: {noise: {focal_baseline_px_mm: 0}}\n", "camera.noise.focal_baseline_px_mm");
  ExpectError("camera: [1, 2]\n", "camera");
  ExpectError("camera: {noise: 3}\n", "camera.noise");
}

TEST(CameraParams, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadCameraParams("/nonexistent/camera.yaml"), InputError);
}

}  // namespace
}  // namespace legi::scenario
