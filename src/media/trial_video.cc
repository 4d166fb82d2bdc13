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

// the video's scene: a buffer of at least the frame's size, its samples and shadow map. Throws
// legi::RunError for a frame size the encoder cannot take or no frame rate.
sensor::OffscreenSpec SceneSpec(const VideoOptions& options) {
  const int w = options.width_px, h = options.height_px;
  if (w <= 0 || h <= 0 || w % 2 || h % 2) {
    throw RunError("video: width and height must be positive and even, got " +
                   std::to_string(w) + " x " + std::to_string(h));
  }
  if (!(options.fps > 0)) throw RunError("video: fps must be positive");
  sensor::OffscreenSpec spec;
  spec.width_px = w;
  spec.height_px = h;
  spec.multisamples = std::max(0, options.multisamples);
  spec.shadow_map_px = std::max(0, options.shadow_map_px);
  spec.font_scale = FontScale(h);
  spec.max_geoms = kMaxGeoms;
  return spec;
}

}  // namespace

TrialVideo::TrialVideo(const sim::Simulation& sim, const std::string& mp4_path, int width_px,
                       int height_px, double fps)
    : TrialVideo(sim, mp4_path, WithSize(width_px, height_px, fps)) {}

TrialVideo::TrialVideo(const sim::Simulation& sim, const std::string& mp4_path,
                       const VideoOptions& options)
    : scene_(sim.model(), SceneSpec(options), "video"), options_(options) {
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
  mjvCamera& camera = scene_.camera();
  camera.type = mjCAMERA_FREE;
  camera.lookat[0] = look.x();
  camera.lookat[1] = look.y();
  camera.lookat[2] = 0.1;
  camera.distance = options.distance_m;
  camera.elevation = options.elevation_deg;
  // mujoco's azimuth is where the camera looks: opposite to where it stands from the look-at
  camera.azimuth = world.robot_yaw_rad * 180.0 / M_PI + options.view_azimuth_deg + 180.0;

  writer_ = std::make_unique<FfmpegWriter>(mp4_path, options.width_px, options.height_px,
                                           options.fps, options.encoder);
}

TrialVideo::~TrialVideo() {
  writer_.reset();  // finishes the video when Finish was not called; never throws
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
    if (!writer_->Write(scene_.rgb())) break;
    ++stats_.frames_written;
  }
  stats_.write_ms += NowMs() - t_write;
  return true;
}

void TrialVideo::Render(const mjModel* m, mjData* d, int torso_body, const Overlay& overlay) {
  const double t_start = NowMs(), cpu_start = CpuMs();
  // the camera follows the torso across the floor (a walk), at the height and angle it has
  mjvCamera& camera = scene_.camera();
  const double* torso = d->xpos + 3 * torso_body;
  if (!follow_started_) {
    follow_started_ = true;
    for (int i = 0; i < 2; ++i) look_from_torso_[i] = camera.lookat[i] - torso[i];
  }
  for (int i = 0; i < 2; ++i) camera.lookat[i] = torso[i] + look_from_torso_[i];
  scene_.Update(m, d, mjCAT_ALL);
  // the model's lights cast no shadows (the depth camera needs none): these do
  mjvScene& scn = scene_.scene();
  for (int i = 0; i < scn.nlight; ++i) {
    scn.lights[i].castshadow = options_.shadow_map_px > 0 && !scn.lights[i].headlight;
  }
  scn.flags[mjRND_SHADOW] = options_.shadow_map_px > 0;
  AddOverlay(d, torso_body, overlay);

  // the render, the time and caption over it, the frame read back (sent to ffmpeg as it is)
  scene_.Draw();
  char text[256];
  std::snprintf(text, sizeof(text), "t = %.2f s%s%s", d->time, overlay.caption.empty() ? "" : "   ",
                overlay.caption.c_str());
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, scene_.viewport(), text, nullptr, &scene_.context());
  static const std::string kRendering = "rendering a video frame";
  scene_.Read(true, false, kRendering);
  ++stats_.frames_rendered;
  stats_.render_ms += NowMs() - t_start;
  stats_.render_cpu_ms += CpuMs() - cpu_start;
}

void TrialVideo::AddOverlay(const mjData* d, int torso_body, const Overlay& overlay) {
  const Eigen::Isometry3d world_from_body =
      overlay.world_from_body ? *overlay.world_from_body
                              : Pose(d->xpos + 3 * torso_body, d->xmat + 9 * torso_body);
  mjvScene& scn = scene_.scene();
  const Eigen::Vector3d eye(scn.camera[0].pos[0], scn.camera[0].pos[1], scn.camera[0].pos[2]);

  auto next = [&](int type, const mjtNum* size, const mjtNum* pos, const mjtNum* mat,
                  const float* rgba) -> mjvGeom* {
    if (scn.ngeom >= scn.maxgeom) return nullptr;  // full: draw what fits
    mjvGeom* g = scn.geoms + scn.ngeom++;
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
  std::vector<uint8_t> out(row * options_.height_px, 0);
  const uint8_t* rgb = scene_.rgb();
  if (!rgb) return out;  // nothing rendered yet: black
  for (int r = 0; r < options_.height_px; ++r) {
    std::memcpy(out.data() + static_cast<size_t>(options_.height_px - 1 - r) * row,
                rgb + static_cast<size_t>(r) * row, row);
  }
  return out;
}

}  // namespace legi::media
