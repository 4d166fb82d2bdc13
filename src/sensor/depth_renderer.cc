#include "legi/sensor/depth_renderer.h"

#include <cmath>
#include <cstring>
#include <string>

#include "legi/common/error.h"

namespace legi::sensor {
namespace {

constexpr int kMaxGeoms = 4000;  // scene capacity: the robot and a few objects need ~200

// the scene of camera `camera_id` at width x height; with sensor settings an offscreen buffer of
// exactly the image's size, not multisampled, else the model's (grown to the image)
OffscreenSpec SceneSpec(const mjModel* m, int camera_id, int width_px, int height_px,
                        RenderOptions options) {
  if (camera_id < 0 || camera_id >= m->ncam) {
    throw RunError("depth renderer: model has no camera " + std::to_string(camera_id));
  }
  if (width_px <= 0 || height_px <= 0) throw RunError("depth renderer: empty image size");
  OffscreenSpec spec;
  spec.width_px = width_px;
  spec.height_px = height_px;
  spec.exact_size = options.sensor_settings;
  spec.multisamples = options.sensor_settings ? 0 : -1;
  spec.font_scale = mjFONTSCALE_50;
  spec.max_geoms = kMaxGeoms;
  return spec;
}

}  // namespace

DepthRenderer::DepthRenderer(const mjModel* m, int camera_id, int width_px, int height_px,
                             RenderOptions options)
    : scene_(m, SceneSpec(m, camera_id, width_px, height_px, options), "depth renderer"),
      camera_id_(camera_id), options_(options),
      rendering_("rendering camera " + std::to_string(camera_id)) {
  // the fixed camera (the scene hides sites: a real camera does not see them)
  mjvCamera& camera = scene_.camera();
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = camera_id;
  if (options_.sensor_settings) {
    mjvScene& scn = scene_.scene();
    scn.flags[mjRND_SHADOW] = 0;
    scn.flags[mjRND_REFLECTION] = 0;
    scn.flags[mjRND_SKYBOX] = 0;
    scn.flags[mjRND_FOG] = 0;
    scn.flags[mjRND_HAZE] = 0;
  }

  // intrinsics: square pixels, symmetric frustum with the model's vertical field of view
  const double fovy_rad = m->cam_fovy[camera_id] * M_PI / 180.0;
  intrinsics_.width = width_px;
  intrinsics_.height = height_px;
  intrinsics_.fy = (height_px / 2.0) / std::tan(fovy_rad / 2);
  intrinsics_.fx = intrinsics_.fy;
  intrinsics_.cx = width_px / 2.0 - 0.5;
  intrinsics_.cy = height_px / 2.0 - 0.5;
}

void DepthRenderer::Render(const mjModel* m, mjData* d, std::vector<float>* depth_m,
                           std::vector<uint8_t>* rgb) {
  // scene from the state (no decor: a camera does not see sites, frames or labels), then the GL
  // render of the camera's viewport. Depth alone: segmentation colours (no lighting, textures,
  // skybox, reflections or shadows to shade), the same geometry and so the same depth buffer.
  scene_.Update(m, d, options_.sensor_settings ? mjCAT_STATIC | mjCAT_DYNAMIC : mjCAT_ALL);
  mjvScene& scn = scene_.scene();
  if (options_.sensor_settings) {
    scn.flags[mjRND_SHADOW] = 0;
    scn.flags[mjRND_REFLECTION] = 0;
    scn.flags[mjRND_SEGMENT] = rgb ? 0 : 1;
  }
  scene_.Draw();
  scene_.Read(rgb != nullptr, true, rendering_);

  // clip planes as this render used them (they scale with the model's extent)
  near_m_ = scn.camera[0].frustum_near;
  far_m_ = scn.camera[0].frustum_far;

  // linear metres, rows flipped to top-down, in the one pass over the read back buffer:
  // z = n / ((1 - d) + d n / f), in float (1 - d is exact for d in [0.5, 1], so no cancellation
  // near the far plane), vectorised
  const int h = scene_.height_px();
  const size_t w = static_cast<size_t>(scene_.width_px());
  const float* raw = scene_.depth();
  depth_m->resize(w * h);
  const float n = static_cast<float>(near_m_);
  const float nf = static_cast<float>(near_m_ / far_m_);
  for (int r = 0; r < h; ++r) {
    const float* __restrict src = raw + static_cast<size_t>(r) * w;
    float* __restrict dst = depth_m->data() + static_cast<size_t>(h - 1 - r) * w;
    for (size_t u = 0; u < w; ++u) {
      const float dv = src[u];
      const float z = n / ((1.0f - dv) + dv * nf);
      dst[u] = dv < 1.0f ? z : 0.0f;
    }
  }
  // colour likewise, rows flipped
  if (rgb) {
    const uint8_t* raw_rgb = scene_.rgb();
    rgb->resize(w * h * 3);
    for (int r = 0; r < h; ++r) {
      std::memcpy(rgb->data() + static_cast<size_t>(h - 1 - r) * w * 3,
                  raw_rgb + static_cast<size_t>(r) * w * 3, w * 3);
    }
  }
}

}  // namespace legi::sensor
