// H.264 MP4 from raw RGB frames, encoded by the `ffmpeg` program through a pipe to its stdin.
//
// The video goes to a temporary file next to the target ("<path>.part") and is renamed to the
// target only when ffmpeg succeeded: a failed or interrupted encode leaves no half-written file.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace legi::media {

struct EncoderOptions {
  std::string program = "ffmpeg";  // name on PATH or a path
  std::string preset = "veryfast";  // libx264 speed / size trade-off
  int crf = 20;                     // libx264 constant rate factor (0 lossless .. 51 worst)
};

class FfmpegWriter {
 public:
  // starts ffmpeg for width x height (both even: yuv420p) RGB8 frames at fps frames per second.
  // Throws legi::RunError when the target's folder is not writable or ffmpeg cannot be started.
  FfmpegWriter(const std::string& mp4_path, int width_px, int height_px, double fps,
               const EncoderOptions& options = {});
  // finishes like Finish() when that was not called, but never throws (a failed encode leaves
  // no file)
  ~FfmpegWriter();
  FfmpegWriter(const FfmpegWriter&) = delete;
  FfmpegWriter& operator=(const FfmpegWriter&) = delete;

  // one frame, width * height * 3 bytes, rows bottom first (OpenGL's order: ffmpeg flips them).
  // false once ffmpeg has gone (the reason comes from Finish); never throws.
  bool Write(const uint8_t* rgb_bottom_up);

  // closes ffmpeg's input, waits for it and renames the video into place. Throws legi::RunError
  // with ffmpeg's last message when it failed or no frame was written. Once only.
  void Finish();

  int64_t frames() const { return frames_; }
  const std::string& path() const { return path_; }
  bool failed() const { return failed_; }
  // CPU time ffmpeg used (user + system, seconds), known after Finish
  double encoder_cpu_s() const { return encoder_cpu_s_; }

 private:
  // waits for ffmpeg; "" on success, else why not
  std::string Close();

  std::string path_, part_path_;
  size_t frame_bytes_ = 0;
  int fd_ = -1;             // our end of ffmpeg's stdin (a socket: no SIGPIPE with MSG_NOSIGNAL)
  pid_t pid_ = -1;
  std::FILE* log_ = nullptr;  // ffmpeg's stderr (an unlinked temporary file)
  int64_t frames_ = 0;
  bool failed_ = false;
  bool finished_ = false;
  double encoder_cpu_s_ = 0;
};

}  // namespace legi::media
