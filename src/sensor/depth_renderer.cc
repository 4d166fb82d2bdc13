#include "legi/sensor/depth_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "legi/common/error.h"

namespace legi::sensor {
namespace {

constexpr int kMaxGeoms = 4000;  // scene capacity: the robot and a few objects need ~200

struct ModelCopyDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

}  // namespace

DepthRenderer::DepthRenderer(const mjModel* m, int camera_id, int width_px, int height_px,
                             RenderOptions options)
    : gl_(width_px, height_px), camera_id_(camera_id), width_px_(width_px),
      height_px_(height_px), options_(options) {
  if (camera_id < 0 || camera_id >= m->ncam) {
    throw RunError("depth renderer: model has no camera " + std::to_string(camera_id));
  }
  if (width_px <= 0 || height_px <= 0) throw RunError("depth renderer: empty image size");

  // the context's offscreen buffer follows the model's <visual>; adjust a copy where needed
  // (sensor settings: a buffer of exactly the image's size, not multisampled)
  const bool too_small = m->vis.global.offwidth < width_px || m->vis.global.offheight < height_px;
  const bool other_size = m->vis.global.offwidth != width_px || m->vis.global.offheight != height_px;
  const bool multisampled = m->vis.quality.offsamples != 0;
  std::unique_ptr<mjModel, ModelCopyDeleter> adjusted;
  const mjModel* for_context = m;
  if (too_small || (options_.sensor_settings && (multisampled || other_size))) {
    adjusted.reset(mj_copyModel(nullptr, m));
    if (!adjusted) throw RunError("depth renderer: cannot copy the model");
    adjusted->vis.global.offwidth = std::max(width_px, m->vis.global.offwidth);
    adjusted->vis.global.offheight = std::max(height_px, m->vis.global.offheight);
    if (options_.sensor_settings) {
      adjusted->vis.global.offwidth = width_px;
      adjusted->vis.global.offheight = height_px;
      adjusted->vis.quality.offsamples = 0;
    }
    for_context = adjusted.get();
  }

  // mujoco's abstract scene and its GL resources, offscreen
  mjv_defaultScene(&scene_);
  mjr_defaultContext(&context_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&camera_);
  mjv_defaultPerturb(&perturb_);
  mjv_makeScene(m, &scene_, kMaxGeoms);
  mjr_makeContext(for_context, &context_, mjFONTSCALE_50);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    throw RunError("depth renderer: MuJoCo has no offscreen framebuffer in this GL context");
  }

  // the fixed camera; sites, joints and other decorations are not seen by a real camera
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = camera_id;
  for (int g = 0; g < mjNGROUP; ++g) option_.sitegroup[g] = 0;
  if (options_.sensor_settings) {
    scene_.flags[mjRND_SHADOW] = 0;
    scene_.flags[mjRND_REFLECTION] = 0;
    scene_.flags[mjRND_SKYBOX] = 0;
    scene_.flags[mjRND_FOG] = 0;
    scene_.flags[mjRND_HAZE] = 0;
  }

  // intrinsics: square pixels, symmetric frustum with the model's vertical field of view
  const double fovy_rad = m->cam_fovy[camera_id] * M_PI / 180.0;
  intrinsics_.width = width_px;
  intrinsics_.height = height_px;
  intrinsics_.fy = (height_px / 2.0) / std::tan(fovy_rad / 2);
  intrinsics_.fx = intrinsics_.fy;
  intrinsics_.cx = width_px / 2.0 - 0.5;
  intrinsics_.cy = height_px / 2.0 - 0.5;

  raw_depth_.resize(static_cast<size_t>(width_px) * height_px);
  raw_rgb_.resize(static_cast<size_t>(width_px) * height_px * 3);
  try {
    CheckGlErrors("creating MuJoCo's render context");
  } catch (const RunError&) {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    throw;
  }
}

DepthRenderer::~DepthRenderer() {
  // mujoco's GL resources with our context current, then the scene; gl_ goes last
  try {
    gl_.MakeCurrent();
  } catch (const RunError&) {
    // nothing better to do in a destructor; freeing below may then leak GL objects
  }
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

void DepthRenderer::Render(const mjModel* m, mjData* d, std::vector<float>* depth_m,
                           std::vector<uint8_t>* rgb) {
  gl_.MakeCurrent();
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);

  // scene from the state (no decor: a camera does not see sites, frames or labels), then the GL
  // render of the camera's viewport. Depth alone: segmentation colours (no lighting, textures,
  // skybox, reflections or shadows to shade), the same geometry and so the same depth buffer.
  mjv_updateScene(m, d, &option_, &perturb_, &camera_,
                  options_.sensor_settings ? mjCAT_STATIC | mjCAT_DYNAMIC : mjCAT_ALL, &scene_);
  if (options_.sensor_settings) {
    scene_.flags[mjRND_SHADOW] = 0;
    scene_.flags[mjRND_REFLECTION] = 0;
    scene_.flags[mjRND_SEGMENT] = rgb ? 0 : 1;
  }
  mjrRect viewport = {0, 0, width_px_, height_px_};
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(rgb ? raw_rgb_.data() : nullptr, raw_depth_.data(), viewport, &context_);
  CheckGlErrors("rendering camera " + std::to_string(camera_id_));

  // clip planes as this render used them (they scale with the model's extent)
  near_m_ = scene_.camera[0].frustum_near;
  far_m_ = scene_.camera[0].frustum_far;

  // linear metres, rows flipped to top-down: z = n / ((1 - d) + d n / f), in float (1 - d is
  // exact for d in [0.5, 1], so no cancellation near the far plane), vectorised
  const size_t w = static_cast<size_t>(width_px_);
  depth_m->resize(w * height_px_);
  const float n = static_cast<float>(near_m_);
  const float nf = static_cast<float>(near_m_ / far_m_);
  for (int r = 0; r < height_px_; ++r) {
    const float* __restrict src = raw_depth_.data() + static_cast<size_t>(r) * w;
    float* __restrict dst = depth_m->data() + static_cast<size_t>(height_px_ - 1 - r) * w;
    for (size_t u = 0; u < w; ++u) {
      const float dv = src[u];
      const float z = n / ((1.0f - dv) + dv * nf);
      dst[u] = dv < 1.0f ? z : 0.0f;
    }
  }
  if (rgb) {
    rgb->resize(w * height_px_ * 3);
    for (int r = 0; r < height_px_; ++r) {
      std::memcpy(rgb->data() + static_cast<size_t>(height_px_ - 1 - r) * w * 3,
                  raw_rgb_.data() + static_cast<size_t>(r) * w * 3, w * 3);
    }
  }
}

}  // namespace legi::sensor
