#include "legi/media/trial_video.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "legi/common/error.h"

namespace legi::media {
namespace {

constexpr int kMaxGeoms = 6000;      // the world needs ~200; the rest is for the overlay
constexpr int kMaxPathSegments = 400;  // a longer planned path is drawn with a stride
constexpr double kTickEps = 1e-9;    // frame-clock slack against round-off (frames)

// overlay colours (rgba) and sizes (metre)
constexpr float kBoxFill[4] = {0.2f, 0.95f, 0.3f, 0.15f};
constexpr float kBoxEdge[4] = {0.1f, 0.85f, 0.2f, 1.0f};
constexpr float kPath[4] = {1.0f, 0.55f, 0.0f, 1.0f};
constexpr float kKeyPoint[4] = {0.9f, 0.1f, 0.15f, 1.0f};
constexpr float kSelected[4] = {1.0f, 0.9f, 0.0f, 1.0f};
constexpr double kBoxEdgeRadiusM = 0.003;
constexpr double kBoxFillMarginM = 0.004;  // the fill just outside the box: no z-fighting
constexpr double kPathRadiusM = 0.005;
constexpr double kKeyPointRadiusM = 0.012, kSelectedRadiusM = 0.018;

double NowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

double CpuMs() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}

Eigen::Isometry3d Pose(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = mat[3 * i + j];
    t.translation()(i) = pos[i];
  }
  return t;
}

VideoOptions WithSize(int width_px, int height_px, double fps) {
  VideoOptions o;
  o.width_px = width_px;
  o.height_px = height_px;
  o.fps = fps;
  return o;
}

int FontScale(int height_px) {
  if (height_px >= 1000) return mjFONTSCALE_200;
  if (height_px >= 700) return mjFONTSCALE_150;
  return mjFONTSCALE_100;
}

}  // namespace

TrialVideo::TrialVideo(const sim::Simulation& sim, const std::string& mp4_path, int width_px,
                       int height_px, double fps)
    : TrialVideo(sim, mp4_path, WithSize(width_px, height_px, fps)) {}

TrialVideo::TrialVideo(const sim::Simulation& sim, const std::string& mp4_path,
                       const VideoOptions& options)
    : gl_(options.width_px, options.height_px), options_(options) {
  const int w = options.width_px, h = options.height_px;
  if (w <= 0 || h <= 0 || w % 2 || h % 2) {
    throw RunError("video: width and height must be positive and even, got " +
                   std::to_string(w) + " x " + std::to_string(h));
  }
  if (!(options.fps > 0)) throw RunError("video: fps must be positive");
  const mjModel* m = sim.model();

  // the render context from a copy of the model with the video's buffer, samples and shadows
  std::unique_ptr<mjModel, sim::ModelDeleter> for_context(mj_copyModel(nullptr, m));
  if (!for_context) throw RunError("video: cannot copy the model");
  for_context->vis.global.offwidth = std::max(w, m->vis.global.offwidth);
  for_context->vis.global.offheight = std::max(h, m->vis.global.offheight);
  for_context->vis.quality.offsamples = std::max(0, options.multisamples);
  for_context->vis.quality.shadowsize = std::max(0, options.shadow_map_px);

  mjv_defaultScene(&scene_);
  mjr_defaultContext(&context_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&camera_);
  mjv_defaultPerturb(&perturb_);
  mjv_makeScene(m, &scene_, kMaxGeoms);
  mjr_makeContext(for_context.get(), &context_, FontScale(h));
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  auto free_gl = [&] {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
  };
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    free_gl();
    throw RunError("video: MuJoCo has no offscreen framebuffer in this GL context");
  }
  try {
    sensor::CheckGlErrors("creating the video's render context");
  } catch (const RunError&) {
    free_gl();
    throw;
  }
  for (int g = 0; g < mjNGROUP; ++g) option_.sitegroup[g] = 0;  // tip sites and markers: off

  // a free camera from the side-front, looking between the torso and the first object
  const sim::WorldSpec& world = sim.world();
  const Eigen::Vector2d robot(world.robot_x_m, world.robot_y_m);
  const Eigen::Vector2d ahead(std::cos(world.robot_yaw_rad), std::sin(world.robot_yaw_rad));
  // nearer the robot than the object: the robot is the larger of the two
  const Eigen::Vector2d look =
      world.objects.empty()
          ? Eigen::Vector2d(robot + 0.3 * ahead)
          : Eigen::Vector2d(robot + 0.4 * (Eigen::Vector2d(world.objects[0].x_m,
                                                           world.objects[0].y_m) - robot));
  camera_.type = mjCAMERA_FREE;
  camera_.lookat[0] = look.x();
  camera_.lookat[1] = look.y();
  camera_.lookat[2] = 0.1;
  camera_.distance = options.distance_m;
  camera_.elevation = options.elevation_deg;
  // mujoco's azimuth is where the camera looks: opposite to where it stands from the look-at
  camera_.azimuth = world.robot_yaw_rad * 180.0 / M_PI + options.view_azimuth_deg + 180.0;

  rgb_.assign(static_cast<size_t>(w) * h * 3, 0);
  try {
    writer_ = std::make_unique<FfmpegWriter>(mp4_path, w, h, options.fps, options.encoder);
  } catch (...) {
    free_gl();
    throw;
  }
}

TrialVideo::~TrialVideo() {
  writer_.reset();  // finishes the video when Finish was not called; never throws
  try {
    gl_.MakeCurrent();
  } catch (const RunError&) {
    // nothing better to do in a destructor; freeing below may then leak GL objects
  }
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

bool TrialVideo::MaybeFrame(sim::Simulation& sim, const Overlay& overlay) {
  const double t = sim.time();
  if (!started_ || t < last_t_s_) {
    // the first call, or the simulation was reset: the clock starts here
    started_ = true;
    t0_s_ = t;
    next_tick_ = 0;
  }
  last_t_s_ = t;
  const double ticks = (t - t0_s_) * options_.fps + kTickEps;
  if (ticks < static_cast<double>(next_tick_)) return false;
  // every frame due up to now; more than one when the calls are sparser than the frames
  const int64_t due = static_cast<int64_t>(std::floor(ticks)) + 1;
  const int64_t copies = due - next_tick_;
  next_tick_ = due;
  if (!writer_ || writer_->failed()) return false;

  Render(sim.model(), sim.mutable_data(), sim.robot().root_body, overlay);
  const double t_write = NowMs();
  for (int64_t i = 0; i < copies; ++i) {
    if (!writer_->Write(rgb_.data())) break;
    ++stats_.frames_written;
  }
  stats_.write_ms += NowMs() - t_write;
  return true;
}

void TrialVideo::Render(const mjModel* m, mjData* d, int torso_body, const Overlay& overlay) {
  const double t_start = NowMs(), cpu_start = CpuMs();
  gl_.MakeCurrent();
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  // the camera follows the torso across the floor (a walk), at the height and angle it has
  const double* torso = d->xpos + 3 * torso_body;
  if (!follow_started_) {
    follow_started_ = true;
    for (int i = 0; i < 2; ++i) look_from_torso_[i] = camera_.lookat[i] - torso[i];
  }
  for (int i = 0; i < 2; ++i) camera_.lookat[i] = torso[i] + look_from_torso_[i];
  mjv_updateScene(m, d, &option_, &perturb_, &camera_, mjCAT_ALL, &scene_);
  // the model's lights cast no shadows (the depth camera needs none): these do
  for (int i = 0; i < scene_.nlight; ++i) {
    scene_.lights[i].castshadow = options_.shadow_map_px > 0 && !scene_.lights[i].headlight;
  }
  scene_.flags[mjRND_SHADOW] = options_.shadow_map_px > 0;
  AddOverlay(d, torso_body, overlay);

  const mjrRect viewport = {0, 0, options_.width_px, options_.height_px};
  mjr_render(viewport, &scene_, &context_);
  char text[256];
  std::snprintf(text, sizeof(text), "t = %.2f s%s%s", d->time, overlay.caption.empty() ? "" : "   ",
                overlay.caption.c_str());
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, text, nullptr, &context_);
  mjr_readPixels(rgb_.data(), nullptr, viewport, &context_);
  sensor::CheckGlErrors("rendering a video frame");
  ++stats_.frames_rendered;
  stats_.render_ms += NowMs() - t_start;
  stats_.render_cpu_ms += CpuMs() - cpu_start;
}

void TrialVideo::AddOverlay(const mjData* d, int torso_body, const Overlay& overlay) {
  const Eigen::Isometry3d world_from_body =
      overlay.world_from_body ? *overlay.world_from_body
                              : Pose(d->xpos + 3 * torso_body, d->xmat + 9 * torso_body);
  const Eigen::Vector3d eye(scene_.camera[0].pos[0], scene_.camera[0].pos[1],
                            scene_.camera[0].pos[2]);

  auto next = [&](int type, const mjtNum* size, const mjtNum* pos, const mjtNum* mat,
                  const float* rgba) -> mjvGeom* {
    if (scene_.ngeom >= scene_.maxgeom) return nullptr;  // full: draw what fits
    mjvGeom* g = scene_.geoms + scene_.ngeom++;
    mjv_initGeom(g, type, size, pos, mat, rgba);
    g->category = mjCAT_DECOR;
    g->transparent = rgba[3] < 1.0f;
    return g;
  };
  auto finish = [&](mjvGeom* g) {
    g->camdist = static_cast<float>(
        (Eigen::Vector3d(g->pos[0], g->pos[1], g->pos[2]) - eye).norm());
  };
  auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius_m,
                     const float* rgba) {
    if ((b - a).norm() < 1e-6) return;
    mjvGeom* g = next(mjGEOM_CAPSULE, nullptr, nullptr, nullptr, rgba);
    if (!g) return;
    mjv_makeConnector(g, mjGEOM_CAPSULE, radius_m, a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
    finish(g);
  };
  auto sphere = [&](const Eigen::Vector3d& p, double radius_m, const float* rgba) {
    const mjtNum size[3] = {radius_m, radius_m, radius_m};
    const mjtNum pos[3] = {p.x(), p.y(), p.z()};
    if (mjvGeom* g = next(mjGEOM_SPHERE, size, pos, nullptr, rgba)) finish(g);
  };

  if (overlay.has_box) {
    const Eigen::Matrix3d r =
        world_from_body.linear() *
        Eigen::AngleAxisd(overlay.box_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d c = world_from_body * overlay.box_center_m;
    const Eigen::Vector3d half = 0.5 * overlay.box_size_m.cwiseAbs();
    // the translucent fill
    const mjtNum size[3] = {half.x() + kBoxFillMarginM, half.y() + kBoxFillMarginM,
                            half.z() + kBoxFillMarginM};
    const mjtNum pos[3] = {c.x(), c.y(), c.z()};
    mjtNum mat[9];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) mat[3 * i + j] = r(i, j);
    }
    if (mjvGeom* g = next(mjGEOM_BOX, size, pos, mat, kBoxFill)) finish(g);
    // the 12 edges: corners that differ in one coordinate
    auto corner = [&](int k) {
      const Eigen::Vector3d s((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
      return Eigen::Vector3d(c + r * half.cwiseProduct(s));
    };
    for (int k = 0; k < 8; ++k) {
      for (int bit : {1, 2, 4}) {
        if (!(k & bit)) segment(corner(k), corner(k | bit), kBoxEdgeRadiusM, kBoxEdge);
      }
    }
  }

  const auto& path = overlay.planned_path_m;
  if (path.size() >= 2) {
    const size_t stride = (path.size() - 1 + kMaxPathSegments - 1) / kMaxPathSegments;
    Eigen::Vector3d prev = world_from_body * path.front();
    for (size_t i = stride; ; i += stride) {
      const size_t j = std::min(i, path.size() - 1);
      const Eigen::Vector3d p = world_from_body * path[j];
      segment(prev, p, kPathRadiusM, kPath);
      prev = p;
      if (j == path.size() - 1) break;
    }
  }

  for (size_t i = 0; i < overlay.key_points_m.size(); ++i) {
    const bool selected = static_cast<int>(i) == overlay.selected_key_point;
    sphere(world_from_body * overlay.key_points_m[i],
           selected ? kSelectedRadiusM : kKeyPointRadiusM, selected ? kSelected : kKeyPoint);
  }
}

void TrialVideo::Finish() {
  if (!writer_) throw RunError("video: already finished");
  std::unique_ptr<FfmpegWriter> writer = std::move(writer_);
  try {
    writer->Finish();
  } catch (const RunError&) {
    stats_.encoder_cpu_s = writer->encoder_cpu_s();
    throw;
  }
  stats_.encoder_cpu_s = writer->encoder_cpu_s();
}

std::vector<uint8_t> TrialVideo::LastFrameRgb() const {
  const size_t row = static_cast<size_t>(options_.width_px) * 3;
  std::vector<uint8_t> out(rgb_.size());
  for (int r = 0; r < options_.height_px; ++r) {
    std::memcpy(out.data() + static_cast<size_t>(options_.height_px - 1 - r) * row,
                rgb_.data() + static_cast<size_t>(r) * row, row);
  }
  return out;
}

}  // namespace legi::media
