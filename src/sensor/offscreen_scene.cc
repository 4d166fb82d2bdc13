#include "legi/sensor/offscreen_scene.h"

#include <algorithm>
#include <memory>

#include "legi/common/error.h"
#include "legi/sim/world.h"

namespace legi::sensor {
namespace {

// spec, when its image is not empty (checked before the GL context is made)
const OffscreenSpec& NotEmpty(const OffscreenSpec& spec, const std::string& what) {
  if (spec.width_px <= 0 || spec.height_px <= 0) throw RunError(what + ": empty image size");
  return spec;
}

}  // namespace

OffscreenScene::OffscreenScene(const mjModel* m, const OffscreenSpec& spec,
                               const std::string& what)
    : gl_(NotEmpty(spec, what).width_px, spec.height_px), width_px_(spec.width_px),
      height_px_(spec.height_px) {
  const int w = spec.width_px, h = spec.height_px;

  // the context's offscreen buffer, samples and shadow map come from the model's <visual>: a
  // copy of the model where the spec wants others
  const mjVisual& vis = m->vis;
  const int offwidth = spec.exact_size ? w : std::max(w, vis.global.offwidth);
  const int offheight = spec.exact_size ? h : std::max(h, vis.global.offheight);
  const int samples = spec.multisamples < 0 ? vis.quality.offsamples : spec.multisamples;
  const int shadow = spec.shadow_map_px < 0 ? vis.quality.shadowsize : spec.shadow_map_px;
  std::unique_ptr<mjModel, sim::ModelDeleter> adjusted;
  const mjModel* for_context = m;
  if (offwidth != vis.global.offwidth || offheight != vis.global.offheight ||
      samples != vis.quality.offsamples || shadow != vis.quality.shadowsize) {
    adjusted.reset(mj_copyModel(nullptr, m));
    if (!adjusted) throw RunError(what + ": cannot copy the model");
    adjusted->vis.global.offwidth = offwidth;
    adjusted->vis.global.offheight = offheight;
    adjusted->vis.quality.offsamples = samples;
    adjusted->vis.quality.shadowsize = shadow;
    for_context = adjusted.get();
  }

  // mujoco's abstract scene and its GL resources, offscreen
  mjv_defaultScene(&scene_);
  mjr_defaultContext(&context_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&camera_);
  mjv_defaultPerturb(&perturb_);
  mjv_makeScene(m, &scene_, spec.max_geoms);
  mjr_makeContext(for_context, &context_, spec.font_scale);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  auto free_gl = [&] {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
  };
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    free_gl();
    throw RunError(what + ": MuJoCo has no offscreen framebuffer in this GL context");
  }
  try {
    CheckGlErrors("creating the " + what + "'s render context");
  } catch (const RunError&) {
    free_gl();
    throw;
  }

  // sites (the tips, markers) are not part of what is filmed
  for (int g = 0; g < mjNGROUP; ++g) option_.sitegroup[g] = 0;
}

OffscreenScene::~OffscreenScene() {
  // mujoco's GL resources with our context current, then the scene; gl_ goes last
  try {
    gl_.MakeCurrent();
  } catch (const RunError&) {
    // nothing better to do in a destructor; freeing below may then leak GL objects
  }
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void OffscreenScene::Update(const mjModel* m, mjData* d, int catmask) {
  gl_.MakeCurrent();
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  mjv_updateScene(m, d, &option_, &perturb_, &camera_, catmask, &scene_);
}

void OffscreenScene::Draw() { mjr_render(viewport(), &scene_, &context_); }

void OffscreenScene::Read(bool rgb, bool depth, const std::string& where) {
  const size_t pixels = static_cast<size_t>(width_px_) * height_px_;
  if (rgb && rgb_.empty()) rgb_.resize(pixels * 3);
  if (depth && depth_.empty()) depth_.resize(pixels);
  mjr_readPixels(rgb ? rgb_.data() : nullptr, depth ? depth_.data() : nullptr, viewport(),
                 &context_);
  CheckGlErrors(where);
}

}  // namespace legi::sensor
