// MuJoCo's offscreen rendering set-up, once: an OSMesa context, the abstract scene (mjvScene,
// mjvOption, mjvCamera, mjvPerturb), its GL resources (mjrContext) with the offscreen buffer
// sized for the image, and the image's read-back buffers. The depth camera (DepthRenderer) and
// the trial's video (media::TrialVideo) render through it.
//
// A frame: Update (binds the context and the offscreen buffer, builds the scene from the state),
// then the caller's changes to scene(), Draw, the caller's overlays on context(), Read. The GL
// resources are freed in the order MuJoCo needs (mjr_freeContext, mjv_freeScene, then the GL
// context) with the context current; create, use and destroy an OffscreenScene on one thread.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <string>
#include <vector>

#include "legi/sensor/gl_context.h"

namespace legi::sensor {

// How the offscreen buffer and the scene are made; -1: as the model's <visual> says.
struct OffscreenSpec {
  int width_px = 0, height_px = 0;  // the rendered image
  // the offscreen buffer: exactly the image's size (true) or at least it (false: the model's
  // offwidth x offheight where larger)
  bool exact_size = false;
  int multisamples = -1;   // samples per pixel (vis.quality.offsamples); 0: none
  int shadow_map_px = -1;  // shadow map size, square (vis.quality.shadowsize)
  int font_scale = mjFONTSCALE_100;  // mjtFontScale of mjr_overlay's text
  int max_geoms = 1000;              // scene capacity
};

class OffscreenScene {
 public:
  // the scene of m as `spec` says; `what` names the user in errors ("video"). The camera is
  // MuJoCo's default and sites are hidden (option().sitegroup). Throws legi::RunError (GL
  // context, no offscreen framebuffer, GL errors).
  OffscreenScene(const mjModel* m, const OffscreenSpec& spec, const std::string& what);
  ~OffscreenScene();
  OffscreenScene(const OffscreenScene&) = delete;
  OffscreenScene& operator=(const OffscreenScene&) = delete;

  // binds the GL context and the offscreen buffer to this thread, then builds the scene from d's
  // state as camera() sees it, with the objects of `catmask` (mjtCatBit). d is not changed except
  // MuJoCo's warning counters.
  void Update(const mjModel* m, mjData* d, int catmask);
  // the GL render of scene() to the whole image (viewport())
  void Draw();
  // reads the image back, rows bottom first as GL has them, into rgb() (RGB8) when `rgb` and
  // depth() (depth buffer values in [0, 1]) when `depth`: one GL read each into buffers sized
  // once. Throws legi::RunError naming `where` on a GL error.
  void Read(bool rgb, bool depth, const std::string& where);

  // the last read back images, rows bottom first; nullptr before the first Read that asked
  const uint8_t* rgb() const { return rgb_.empty() ? nullptr : rgb_.data(); }
  const float* depth() const { return depth_.empty() ? nullptr : depth_.data(); }

  mjvScene& scene() { return scene_; }
  const mjvScene& scene() const { return scene_; }
  mjrContext& context() { return context_; }
  mjvCamera& camera() { return camera_; }
  const mjvCamera& camera() const { return camera_; }
  mjrRect viewport() const { return {0, 0, width_px_, height_px_}; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  const GlInfo& gl_info() const { return gl_.info(); }

 private:
  OsMesaContext gl_;  // first member: destroyed last
  mjvScene scene_;
  mjrContext context_;
  mjvOption option_;
  mjvCamera camera_;
  mjvPerturb perturb_;
  int width_px_ = 0, height_px_ = 0;
  std::vector<uint8_t> rgb_;  // bottom row first, sized at the first Read that asks for it
  std::vector<float> depth_;  // bottom row first, [0, 1], likewise
};

}  // namespace legi::sensor
