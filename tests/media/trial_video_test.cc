// The trial video of the object2_carpet world: H.264 at the size and rate asked, a frame for
// every 1 / fps of simulation time, a picture that shows something, the overlay drawn, and the
// depth camera still right when both render in one process.
#include "legi/media/trial_video.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "legi/common/error.h"
#include "legi/scenario/robot_config.h"
#include "legi/scenario/scenario.h"
#include "legi/sensor/depth_camera.h"
#include "legi/sensor/image_io.h"
#include "media_test_util.h"
#include "test_util.h"

namespace legi::media {
namespace {

using test::Exists;

struct RobotWorld {
  scenario::Scenario s;
  std::unique_ptr<sim::Simulation> sim;
  explicit RobotWorld(const std::string& file = "scenarios/paper/object2_carpet.yaml")
      : s(scenario::LoadScenario(legi::test::Source(file))) {
    Rng rng(s.seed);
    auto w = sim::BuildWorld(s, sim::ModelFiles::Default(), rng);
    sim = std::make_unique<sim::Simulation>(
        w, scenario::LoadServoConfig(sim::ModelFiles::Default().servos));
  }
};

Eigen::Isometry3d WorldFromBody(const sim::Simulation& sim) {
  const int b = sim.robot().root_body;
  const mjData* d = sim.data();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = d->xmat[9 * b + 3 * i + j];
    t.translation()(i) = d->xpos[3 * b + i];
  }
  return t;
}

// what a trial would draw: the box where it truly is (slightly off, as a detection is), its
// five key points on the face towards the robot, and an arc from the front left tip (AL) to the
// centre one
Overlay BoxOverlay(const RobotWorld& rw) {
  const sim::Simulation& sim = *rw.sim;
  const Eigen::Isometry3d body_from_world = WorldFromBody(sim).inverse();
  const auto& placed = sim.world().objects[0];
  const auto& o = placed.spec;
  Overlay ov;
  ov.has_box = true;
  const Eigen::Vector3d c_world(placed.x_m, placed.y_m, o.Height() / 2);
  ov.box_center_m = body_from_world * c_world + Eigen::Vector3d(0.01, -0.005, 0);
  ov.box_size_m = Eigen::Vector3d(2 * o.HalfX(), 2 * o.HalfY(), o.Height()) * 1.03;
  ov.box_yaw_rad = placed.yaw_rad - sim.world().robot_yaw_rad + 0.03;
  const Eigen::Vector3d front = ov.box_center_m - Eigen::Vector3d(ov.box_size_m.x() / 2, 0, 0);
  const double hy = ov.box_size_m.y() / 2, hz = ov.box_size_m.z() / 2;
  ov.key_points_m = {front + Eigen::Vector3d(0, hy, hz), front + Eigen::Vector3d(0, -hy, hz),
                     front, front + Eigen::Vector3d(0, hy, 0), front + Eigen::Vector3d(0, -hy, 0)};
  ov.selected_key_point = 2;
  const mjData* d = sim.data();
  const int tip = sim.robot().tip_site[5];  // OpenSHC order: AR BR CR CL BL AL
  const Eigen::Vector3d start =
      body_from_world * Eigen::Vector3d(d->site_xpos[3 * tip], d->site_xpos[3 * tip + 1],
                                        d->site_xpos[3 * tip + 2]);
  for (int i = 0; i <= 50; ++i) {
    const double s = i / 50.0;
    Eigen::Vector3d p = (1 - s) * start + s * front;
    p.z() += 0.12 * std::sin(M_PI * s);  // lift on the way
    ov.planned_path_m.push_back(p);
  }
  ov.caption = "object2_carpet  (overlay test)";
  return ov;
}

double Variance(const std::vector<uint8_t>& rgb) {
  double sum = 0, sq = 0;
  for (uint8_t v : rgb) {
    sum += v;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(rgb.size());
  return sq / n - (sum / n) * (sum / n);
}

double MeanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += std::abs(static_cast<int>(a[i]) - b[i]);
  return s / static_cast<double>(a.size());
}

std::vector<uint8_t> Flipped(const std::vector<uint8_t>& rgb, int w, int h) {
  std::vector<uint8_t> out(rgb.size());
  const size_t row = static_cast<size_t>(w) * 3;
  for (int r = 0; r < h; ++r) {
    std::copy_n(rgb.data() + r * row, row, out.data() + (h - 1 - r) * row);
  }
  return out;
}

TEST(TrialVideo, Object2CarpetStandingForOneSecond) {
  RobotWorld rw;
  auto& sim = *rw.sim;
  const std::string dir = test::OutDir("standing");
  const std::string file = dir + "/object2_carpet.mp4";
  const Overlay overlay = BoxOverlay(rw);
  const int w = 1280, h = 720;
  {
    TrialVideo video(sim, file, w, h, 30);
    const int steps = static_cast<int>(std::lround(1.0 / sim.timestep()));
    int rendered = 0;
    for (int i = 0; i < steps; ++i) {
      rendered += video.MaybeFrame(sim, overlay);
      sim.Step();
    }
    EXPECT_EQ(rendered, 30);
    EXPECT_EQ(video.stats().frames_written, 30);
    EXPECT_FALSE(Exists(file));
    video.Finish();
    const auto& st = video.stats();
    std::cout << "[ video ] " << w << "x" << h << " on " << video.gl_info().renderer
              << ", per frame: render " << st.render_ms / st.frames_rendered << " ms wall, "
              << st.render_cpu_ms / st.frames_rendered << " ms CPU; to ffmpeg "
              << st.write_ms / st.frames_written << " ms wall; ffmpeg "
              << 1e3 * st.encoder_cpu_s / st.frames_written << " ms CPU\n";
    RecordProperty("render_ms_per_frame", std::to_string(st.render_ms / st.frames_rendered));

    // the last frame as a PNG for a person to look at; the video's last frame matches it
    const auto last = video.LastFrameRgb();
    sensor::WritePng(dir + "/last_frame.png", w, h, 3, last);
    const auto decoded = test::DecodeFrame(file, 29);
    ASSERT_EQ(decoded.size(), last.size());
    const double same = MeanAbsDiff(decoded, last);
    const double flipped = MeanAbsDiff(decoded, Flipped(last, w, h));
    EXPECT_LT(same, 4.0);
    EXPECT_LT(same * 3, flipped) << "rows upside down?";
  }
  ASSERT_TRUE(Exists(file));
  EXPECT_FALSE(Exists(file + ".part"));
  const std::string probe = test::Probe(file);
  EXPECT_EQ(test::ProbeField(probe, "codec_name"), "h264") << probe;
  EXPECT_EQ(test::ProbeField(probe, "width"), "1280");
  EXPECT_EQ(test::ProbeField(probe, "height"), "720");
  EXPECT_EQ(test::ProbeField(probe, "pix_fmt"), "yuv420p");
  EXPECT_EQ(test::ProbeField(probe, "avg_frame_rate"), "30/1");
  EXPECT_EQ(test::ProbeField(probe, "nb_read_frames"), "30");

  // not one colour
  const auto frame = test::DecodeFrame(file, 15);
  ASSERT_EQ(frame.size(), static_cast<size_t>(w) * h * 3);
  EXPECT_GT(Variance(frame), 100.0);
}

// pixels where the overlay is drawn differ from a frame without it
TEST(TrialVideo, OverlayIsDrawn) {
  RobotWorld rw;
  auto& sim = *rw.sim;
  const std::string dir = test::OutDir("overlay");
  TrialVideo video(sim, dir + "/v.mp4", 640, 480, 30);
  video.Render(sim.model(), sim.mutable_data(), sim.robot().root_body, Overlay{});
  const auto plain = video.LastFrameRgb();
  video.Render(sim.model(), sim.mutable_data(), sim.robot().root_body, BoxOverlay(rw));
  const auto drawn = video.LastFrameRgb();
  int changed = 0;
  for (size_t i = 0; i < plain.size(); i += 3) {
    changed += std::abs(plain[i] - drawn[i]) + std::abs(plain[i + 1] - drawn[i + 1]) +
                   std::abs(plain[i + 2] - drawn[i + 2]) > 30;
  }
  EXPECT_GT(changed, 2000);  // of 307200 pixels
  sensor::WritePng(dir + "/overlay.png", 640, 480, 3, drawn);

  // the torso's pose given explicitly draws the same
  Overlay fixed = BoxOverlay(rw);
  fixed.world_from_body = WorldFromBody(sim);
  video.Render(sim.model(), sim.mutable_data(), sim.robot().root_body, fixed);
  EXPECT_LT(MeanAbsDiff(video.LastFrameRgb(), drawn), 0.05);
  // a body frame 0.2 m to the left moves the drawing
  fixed.world_from_body->translate(Eigen::Vector3d(0, 0.2, 0));
  video.Render(sim.model(), sim.mutable_data(), sim.robot().root_body, fixed);
  EXPECT_GT(MeanAbsDiff(video.LastFrameRgb(), drawn), 1.0);
}

// The pixels a render changes against a reference render (any channel by more than 12 of 255:
// the translucent fill's tint is about 20 on the box's faces).
std::vector<bool> Changed(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  std::vector<bool> m(a.size() / 3);
  for (size_t i = 0; i < m.size(); ++i) {
    for (int c = 0; c < 3; ++c) m[i] = m[i] || std::abs(a[3 * i + c] - b[3 * i + c]) > 12;
  }
  return m;
}

// the share of `mask`'s pixels within `radius` pixels of one of `within`'s
double ShareNear(const std::vector<bool>& mask, const std::vector<bool>& within, int w, int h,
                 int radius) {
  int n = 0, near = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!mask[y * w + x]) continue;
      ++n;
      bool found = false;
      for (int dy = -radius; dy <= radius && !found; ++dy) {
        for (int dx = -radius; dx <= radius && !found; ++dx) {
          const int u = x + dx, v = y + dy;
          found = u >= 0 && v >= 0 && u < w && v < h && within[v * w + u];
        }
      }
      near += found;
    }
  }
  return n == 0 ? 0.0 : static_cast<double>(near) / n;
}

// The box seen from where the robot stood, drawn where it was seen (world_from_body at the
// look), lies on the box after the robot has moved on: its pixels are the box's pixels. Drawn
// in the torso's frame instead (no world_from_body), it leaves the box. The drawing depends on
// the poses alone, so the robot is moved as a walk would have moved it (back, aside and
// turned), its joints as they were.
TEST(TrialVideo, ALookOverlayStaysOnTheBoxAfterTheRobotHasMoved) {
  RobotWorld rw;
  auto& sim = *rw.sim;
  const int w = 640, h = 480;
  VideoOptions options;
  options.width_px = w;
  options.height_px = h;
  options.shadow_map_px = 0;  // no shadow: the box's pixels are the box's alone
  const std::string dir = test::OutDir("overlay_world");
  TrialVideo video(sim, dir + "/v.mp4", options);
  Overlay look = BoxOverlay(rw);  // the box as a detection at the start pose has it
  look.planned_path_m.clear();
  look.key_points_m.clear();
  look.selected_key_point = -1;
  look.caption.clear();  // the text is drawn over the picture, not in the world
  look.world_from_body = WorldFromBody(sim);
  Overlay riding = look;
  riding.world_from_body.reset();  // the same drawing, carried by the torso

  // the robot 0.20 m back, 0.12 m to its left and turned 12 degrees left
  const mjModel* m = sim.model();
  mjData* d = sim.mutable_data();
  const int root = m->jnt_qposadr[m->body_jntadr[sim.robot().root_body]];
  d->qpos[root] -= 0.20;
  d->qpos[root + 1] += 0.12;
  Eigen::Quaterniond q(d->qpos[root + 3], d->qpos[root + 4], d->qpos[root + 5], d->qpos[root + 6]);
  q = Eigen::AngleAxisd(12 * M_PI / 180, Eigen::Vector3d::UnitZ()) * q;
  d->qpos[root + 3] = q.w();
  d->qpos[root + 4] = q.x();
  d->qpos[root + 5] = q.y();
  d->qpos[root + 6] = q.z();
  mj_forward(m, d);

  video.Render(m, d, sim.robot().root_body, Overlay{});
  const auto plain = video.LastFrameRgb();
  video.Render(m, d, sim.robot().root_body, look);
  const auto with_look = video.LastFrameRgb();
  sensor::WritePng(dir + "/look_after_moving.png", w, h, 3, with_look);
  video.Render(m, d, sim.robot().root_body, riding);
  const auto with_riding = video.LastFrameRgb();
  // the box's own pixels: the same view with the box taken away
  const int box = m->jnt_qposadr[m->body_jntadr[sim.object_bodies().at(0)]];
  const std::vector<double> saved(d->qpos + box, d->qpos + box + 3);
  d->qpos[box] += 50;
  mj_forward(m, d);
  video.Render(m, d, sim.robot().root_body, Overlay{});
  const auto no_box = video.LastFrameRgb();
  std::copy(saved.begin(), saved.end(), d->qpos + box);
  mj_forward(m, d);

  const std::vector<bool> box_px = Changed(plain, no_box);
  const std::vector<bool> look_px = Changed(plain, with_look);
  const std::vector<bool> riding_px = Changed(plain, with_riding);
  ASSERT_GT(std::count(box_px.begin(), box_px.end(), true), 2000) << "the box is in view";
  ASSERT_GT(std::count(look_px.begin(), look_px.end(), true), 1000) << "the overlay is drawn";
  // How near is on the box: the drawn box is BoxOverlay's detection, 1.1 cm off the true one,
  // 3 % larger (0.5 cm at a corner) and turned 0.03 rad (0.5 cm at a corner), drawn with the
  // fill's 4 mm margin and the edges' 3 mm radius: at most 2.5 cm from the box's silhouette. In
  // pixels at the camera's distance from the point it looks at (the box is about as far).
  const double px_per_m = h / (2 * options.distance_m * std::tan(m->vis.global.fovy * M_PI / 360));
  const int kNearPx = static_cast<int>(std::ceil(0.025 * px_per_m));
  // the overlay lies on the box: nearly all of its pixels, and it covers nearly all of the box
  EXPECT_GT(ShareNear(look_px, box_px, w, h, kNearPx), 0.9);
  EXPECT_GT(ShareNear(box_px, look_px, w, h, kNearPx), 0.9);
  // carried by the torso, it is drawn where the box is not
  EXPECT_LT(ShareNear(riding_px, box_px, w, h, kNearPx), 0.5);
}

// the depth camera and the video, each with its own GL context, rendering in turns
TEST(TrialVideo, DepthCameraStaysRightBesideTheVideo) {
  RobotWorld rw;
  auto& sim = *rw.sim;
  scenario::CameraParams ideal;
  ideal.noise.enabled = false;
  sensor::DepthCamera cam(sim, ideal, 1);
  const DepthImage alone = cam.Capture(sim.model(), sim.mutable_data());
  const int cu = alone.intrinsics.width / 2, cv = alone.intrinsics.height / 2;
  ASSERT_GT(alone.at(cu, cv), 0.2f);

  auto max_diff = [&](const DepthImage& im) {
    double worst = 0;
    for (size_t i = 0; i < im.depth_m.size(); ++i) {
      worst = std::max(worst, static_cast<double>(std::abs(im.depth_m[i] - alone.depth_m[i])));
    }
    return worst;
  };
  const std::string dir = test::OutDir("alternate");
  const Overlay overlay = BoxOverlay(rw);
  {
    TrialVideo video(sim, dir + "/v.mp4", 640, 480, 30);
    EXPECT_TRUE(video.MaybeFrame(sim, overlay));
    EXPECT_LT(max_diff(cam.Capture(sim.model(), sim.mutable_data())), 1e-4);
    for (int i = 0; i < 3; ++i) {
      video.Render(sim.model(), sim.mutable_data(), sim.robot().root_body, overlay);
      const DepthImage im = cam.Capture(sim.model(), sim.mutable_data());
      EXPECT_NEAR(im.at(cu, cv), alone.at(cu, cv), 1e-4) << "turn " << i;
      EXPECT_LT(max_diff(im), 1e-4) << "turn " << i;
    }
    // a depth camera made while the video's context is current works too
    sensor::DepthCamera second(sim, ideal, 1);
    video.Render(sim.model(), sim.mutable_data(), sim.robot().root_body, overlay);
    EXPECT_LT(max_diff(second.Capture(sim.model(), sim.mutable_data())), 1e-4);
    EXPECT_GT(Variance(video.LastFrameRgb()), 100.0);  // the video still renders
    video.Finish();
  }
  // and after the video is gone
  EXPECT_LT(max_diff(cam.Capture(sim.model(), sim.mutable_data())), 1e-4);
}

TEST(TrialVideo, SparseCallsRepeatFramesAndResetRestartsTheClock) {
  RobotWorld rw;
  auto& sim = *rw.sim;
  const std::string dir = test::OutDir("sparse");
  const std::string file = dir + "/v.mp4";
  TrialVideo video(sim, file, 160, 120, 30);
  // calls at 10 Hz for 1 s: 10 renders, 30 frames
  const int per_call = static_cast<int>(std::lround(0.1 / sim.timestep()));
  for (int k = 0; k < 10; ++k) {
    EXPECT_TRUE(video.MaybeFrame(sim, Overlay{}));
    EXPECT_FALSE(video.MaybeFrame(sim, Overlay{}));  // not twice at one time
    for (int i = 0; i < per_call; ++i) sim.Step();
  }
  EXPECT_EQ(video.stats().frames_rendered, 10);
  EXPECT_EQ(video.stats().frames_written, 28);  // 0 .. 0.9 s: frames 0 .. 27 are due
  // a reset takes the time back: the clock restarts, one frame now
  sim.Reset(1);
  EXPECT_TRUE(video.MaybeFrame(sim, Overlay{}));
  EXPECT_EQ(video.stats().frames_written, 29);
  video.Finish();
  EXPECT_EQ(test::ProbeField(test::Probe(file), "nb_read_frames"), "29");
  EXPECT_THROW(video.Finish(), RunError);
}

TEST(TrialVideo, ManyVideosMadeAndFreedBesideADepthCamera) {
  RobotWorld rw;
  auto& sim = *rw.sim;
  scenario::CameraParams ideal;
  ideal.noise.enabled = false;
  sensor::DepthCamera cam(sim, ideal, 1);
  const DepthImage first = cam.Capture(sim.model(), sim.mutable_data());
  const std::string dir = test::OutDir("many");
  for (int i = 0; i < 5; ++i) {
    TrialVideo video(sim, dir + "/v" + std::to_string(i) + ".mp4", 160, 120, 30);
    video.MaybeFrame(sim, Overlay{});
    if (i % 2) video.Finish();  // the others close in the destructor
  }
  const DepthImage again = cam.Capture(sim.model(), sim.mutable_data());
  EXPECT_NEAR(again.at(424, 240), first.at(424, 240), 1e-4);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(Exists(dir + "/v" + std::to_string(i) + ".mp4"));
}

TEST(TrialVideo, MissingFfmpegIsAClearError) {
  RobotWorld rw;
  VideoOptions o;
  o.width_px = 160;
  o.height_px = 120;
  o.encoder.program = "no-such-ffmpeg-program";
  const std::string dir = test::OutDir("noffmpeg");
  try {
    TrialVideo video(*rw.sim, dir + "/v.mp4", o);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("install ffmpeg"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(Exists(dir + "/v.mp4.part"));
  EXPECT_THROW(TrialVideo(*rw.sim, dir + "/v.mp4", 161, 120, 30), RunError);
}

}  // namespace
}  // namespace legi::media
