// The offscreen scene shared by the depth camera and the video: the buffer it makes, the read
// back buffers, the errors.
#include "legi/sensor/offscreen_scene.h"

#include <gtest/gtest.h>

#include "legi/common/error.h"
#include "sensor_test_util.h"

namespace legi::sensor {
namespace {

OffscreenSpec Spec(int width_px, int height_px) {
  OffscreenSpec spec;
  spec.width_px = width_px;
  spec.height_px = height_px;
  return spec;
}

TEST(OffscreenScene, BufferIsTheModelsGrownToTheImage) {
  // MuJoCo's defaults: a 640 x 480 buffer, 4 samples, a 4096 px shadow map
  test::World w(test::DownWorld(1.0));
  const mjModel* m = w.model.get();
  {
    OffscreenScene small(m, Spec(320, 240), "test");
    EXPECT_EQ(small.context().offWidth, m->vis.global.offwidth);
    EXPECT_EQ(small.context().offHeight, m->vis.global.offheight);
    EXPECT_EQ(small.context().offSamples, m->vis.quality.offsamples);
    EXPECT_EQ(small.context().shadowSize, m->vis.quality.shadowsize);
  }
  OffscreenScene wide(m, Spec(848, 240), "test");
  EXPECT_EQ(wide.context().offWidth, 848);
  EXPECT_EQ(wide.context().offHeight, m->vis.global.offheight);
  // the model itself is left as it was (the context is made from a copy)
  EXPECT_EQ(m->vis.global.offwidth, 640);
}

TEST(OffscreenScene, BufferAsTheSpecSays) {
  test::World w(test::DownWorld(1.0));
  OffscreenSpec spec = Spec(320, 240);
  spec.exact_size = true;
  spec.multisamples = 0;
  spec.shadow_map_px = 512;
  OffscreenScene s(w.model.get(), spec, "test");
  EXPECT_EQ(s.context().offWidth, 320);
  EXPECT_EQ(s.context().offHeight, 240);
  EXPECT_EQ(s.context().offSamples, 0);
  EXPECT_EQ(s.context().shadowSize, 512);
  const mjrRect v = s.viewport();
  EXPECT_EQ(v.width, 320);
  EXPECT_EQ(v.height, 240);
}

TEST(OffscreenScene, ReadsBackIntoBuffersMadeOnce) {
  test::World w(test::DownWorld(1.0));
  OffscreenScene s(w.model.get(), Spec(320, 240), "test");
  s.camera().type = mjCAMERA_FIXED;
  s.camera().fixedcamid = w.camera;
  EXPECT_EQ(s.rgb(), nullptr);
  EXPECT_EQ(s.depth(), nullptr);

  // depth alone: no colour buffer; the plane fills the image, in front of the far plane
  s.Update(w.model.get(), w.data.get(), mjCAT_ALL);
  s.Draw();
  s.Read(false, true, "a test");
  EXPECT_EQ(s.rgb(), nullptr);
  const float* depth = s.depth();
  ASSERT_NE(depth, nullptr);
  EXPECT_GT(depth[120 * 320 + 160], 0.0f);
  EXPECT_LT(depth[120 * 320 + 160], 1.0f);

  // later frames read into the same buffers
  s.Update(w.model.get(), w.data.get(), mjCAT_ALL);
  s.Draw();
  s.Read(true, true, "a test");
  const uint8_t* rgb = s.rgb();
  ASSERT_NE(rgb, nullptr);
  EXPECT_EQ(s.depth(), depth);
  for (int i = 0; i < 3; ++i) {
    s.Update(w.model.get(), w.data.get(), mjCAT_ALL);
    s.Draw();
    s.Read(true, true, "a test");
    EXPECT_EQ(s.rgb(), rgb);
    EXPECT_EQ(s.depth(), depth);
  }
}

TEST(OffscreenScene, EmptyImageThrowsWithItsName) {
  test::World w(test::DownWorld(1.0));
  try {
    OffscreenScene s(w.model.get(), Spec(0, 240), "the test's scene");
    FAIL() << "no error for an empty image";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("the test's scene"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace legi::sensor
