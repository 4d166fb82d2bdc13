// The video of a trial: a third-person view of the robot and its objects, rendered offscreen
// with its own OSMesa context, with what the robot believes drawn into the scene (the detected
// box, the planned tip path, the key points), encoded to H.264 MP4 by ffmpeg.
//
// Frames come from simulation time: one is due at t0 + k / fps (t0: the first MaybeFrame call),
// so the video plays in real time whatever the physics or control rate. A GL context belongs to
// one thread: create, use and destroy a TrialVideo on one thread.
//
// Use in a trial:
//   media::TrialVideo video(sim, "run.mp4");            // after the world is built
//   media::Overlay overlay;                              // filled in as perception and planning go
//   for (...) { sim.Step(); video.MaybeFrame(sim, overlay); }
//   video.Finish();                                      // throws legi::RunError if ffmpeg failed
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "legi/media/ffmpeg_writer.h"
#include "legi/sensor/gl_context.h"
#include "legi/sensor/offscreen_scene.h"
#include "legi/sim/world.h"

namespace legi::media {

// What to draw beyond the world itself; all in the robot torso's body frame (base_link), metre.
struct Overlay {
  bool has_box = false;  // the detected box (perception::Box): centre, full size, yaw about z
  Eigen::Vector3d box_center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();
  double box_yaw_rad = 0;
  std::vector<Eigen::Vector3d> planned_path_m;  // the planned tip trajectory (polyline)
  std::vector<Eigen::Vector3d> key_points_m;    // the five key points
  int selected_key_point = -1;                  // index drawn larger and yellow; -1: none
  std::string caption;                          // text after the time, top left ("phase B")
  // the body frame in the world; empty: the torso's pose at each frame. Give the pose at
  // perception time to keep the drawing fixed in the world while the torso sways.
  std::optional<Eigen::Isometry3d> world_from_body;
};

struct VideoOptions {
  int width_px = 1280, height_px = 720;  // even (yuv420p)
  double fps = 30;
  // a free camera with the model's field of view (45 deg by default): it looks at the point 40%
  // of the way from the torso to the first object (0.3 m ahead of the torso without objects),
  // and follows the torso across the floor when it walks; from this far, this much above
  // (negative elevation: from above), from this direction in the robot's frame (0: from the
  // front, 90: from the left)
  double distance_m = 1.2;
  double elevation_deg = -35;
  double view_azimuth_deg = 70;
  // costs on llvmpipe at 1280 x 720, CPU time per frame: ~16 ms plain, ~42 ms with 1024 px
  // shadows, ~110 ms with shadows and 4 samples
  int multisamples = 0;      // anti-aliasing samples per pixel; 0: none
  int shadow_map_px = 1024;  // shadow map size (square); 0: no shadows
  EncoderOptions encoder;
};

struct VideoStats {
  int64_t frames_rendered = 0;  // renders (a late call renders once for several due frames)
  int64_t frames_written = 0;   // frames in the video
  double render_ms = 0;         // wall time in total: scene update, GL render, read back
  double render_cpu_ms = 0;     // the process's CPU time in those (llvmpipe's threads too)
  double write_ms = 0;          // wall time in total: frames to ffmpeg (blocks when it lags)
  double encoder_cpu_s = 0;     // ffmpeg's CPU time, after Finish
};

class TrialVideo {
 public:
  // one per run; the camera is placed from sim's world (robot and object placement). Throws
  // legi::RunError (GL context, ffmpeg missing, folder not writable).
  TrialVideo(const sim::Simulation& sim, const std::string& mp4_path, int width_px = 1280,
             int height_px = 720, double fps = 30);
  TrialVideo(const sim::Simulation& sim, const std::string& mp4_path, const VideoOptions& options);
  // closes the video like Finish() when that was not called (keeping what ffmpeg wrote when it
  // succeeded), never throws; then frees the scene (OffscreenScene)
  ~TrialVideo();
  TrialVideo(const TrialVideo&) = delete;
  TrialVideo& operator=(const TrialVideo&) = delete;

  // renders and writes a frame when one is due at the simulation's time (call it every physics
  // step or control cycle); when calls are further apart than 1 / fps the frame is repeated so
  // that the video keeps real time. A time earlier than the last call (a reset) restarts the
  // clock. Returns whether it rendered. Throws legi::RunError only on a GL error; an ffmpeg
  // failure stops the frames and is reported by Finish.
  bool MaybeFrame(sim::Simulation& sim, const Overlay& overlay);

  // renders d's state now, whatever the clock, without writing it (for pictures and tests)
  void Render(const mjModel* m, mjData* d, int torso_body, const Overlay& overlay);

  // flushes and closes the video; throws legi::RunError when ffmpeg failed (no file is left)
  void Finish();

  // the last rendered frame, RGB8, rows top first, width x height
  std::vector<uint8_t> LastFrameRgb() const;
  const VideoStats& stats() const { return stats_; }
  const VideoOptions& options() const { return options_; }
  const sensor::GlInfo& gl_info() const { return scene_.gl_info(); }
  const mjvCamera& camera() const { return scene_.camera(); }

 private:
  void AddOverlay(const mjData* d, int torso_body, const Overlay& overlay);

  sensor::OffscreenScene scene_;  // holds the last frame, rows bottom first
  VideoOptions options_;
  bool follow_started_ = false;
  double look_from_torso_[2] = {0, 0};  // the look-at point from the torso, horizontally
  std::unique_ptr<FfmpegWriter> writer_;
  bool started_ = false;
  double t0_s_ = 0, last_t_s_ = 0;
  int64_t next_tick_ = 0;
  VideoStats stats_;
};

}  // namespace legi::media
