#include "legi/media/ffmpeg_writer.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "legi/common/error.h"

extern char** environ;

namespace legi::media {
namespace {

std::string Number(double x) {
  char s[32];
  std::snprintf(s, sizeof(s), "%.6g", x);
  return s;
}

// the last non-empty lines of ffmpeg's stderr, joined by " | "
std::string Tail(std::FILE* log, size_t max_chars = 400) {
  if (!log) return "";
  std::fflush(log);
  std::fseek(log, 0, SEEK_SET);
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), log)) > 0) text.append(buf, n);
  std::string out;
  size_t end = text.size();
  while (end > 0 && out.size() < max_chars) {
    size_t begin = text.rfind('\n', end - 1);
    begin = begin == std::string::npos ? 0 : begin + 1;
    std::string line = text.substr(begin, end - begin);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) out = out.empty() ? line : line + " | " + out;
    if (begin == 0) break;
    end = begin - 1;
  }
  if (out.size() > max_chars) out = "..." + out.substr(out.size() - max_chars);
  return out;
}

}  // namespace

FfmpegWriter::FfmpegWriter(const std::string& mp4_path, int width_px, int height_px, double fps,
                           const EncoderOptions& options)
    : path_(mp4_path), part_path_(mp4_path + ".part") {
  if (width_px <= 0 || height_px <= 0 || width_px % 2 || height_px % 2) {
    throw RunError("video: width and height must be positive and even (yuv420p), got " +
                   std::to_string(width_px) + " x " + std::to_string(height_px));
  }
  if (!(fps > 0)) throw RunError("video: fps must be positive");
  frame_bytes_ = static_cast<size_t>(width_px) * height_px * 3;

  // the folder must take the file: find out now, not after the run
  const int probe = ::open(part_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (probe < 0) {
    throw RunError("video: cannot write " + part_path_ + ": " + std::strerror(errno));
  }
  ::close(probe);

  log_ = std::tmpfile();
  int sv[2] = {-1, -1};
  if (!log_ || ::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
    const std::string why = std::strerror(errno);
    if (log_) std::fclose(log_);
    ::unlink(part_path_.c_str());
    throw RunError("video: cannot set up the pipe to ffmpeg: " + why);
  }

  // raw RGB in, rows flipped (OpenGL's are bottom first), H.264 in yuv420p for players
  const std::string size = std::to_string(width_px) + "x" + std::to_string(height_px);
  std::vector<std::string> args = {options.program, "-hide_banner", "-loglevel", "error",
                                   "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
                                   "-s", size, "-r", Number(fps), "-i", "pipe:0",
                                   "-vf", "vflip", "-c:v", "libx264",
                                   "-preset", options.preset, "-crf", std::to_string(options.crf),
                                   "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                                   "-f", "mp4", part_path_};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fileno(log_), 2);
  const int rc = posix_spawnp(&pid_, options.program.c_str(), &actions, nullptr, argv.data(),
                              environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(sv[1]);
  if (rc != 0) {
    ::close(sv[0]);
    std::fclose(log_);
    log_ = nullptr;
    ::unlink(part_path_.c_str());
    throw RunError("video: cannot start '" + options.program + "' (" + std::strerror(rc) +
                   "); install ffmpeg with libx264 (Debian: apt-get install ffmpeg)");
  }
  fd_ = sv[0];
}

FfmpegWriter::~FfmpegWriter() {
  if (finished_) return;
  try {
    Finish();
  } catch (...) {
    // a destructor does not throw; Finish has removed the partial file
  }
}

bool FfmpegWriter::Write(const uint8_t* rgb_bottom_up) {
  if (failed_ || finished_) return false;
  const uint8_t* p = rgb_bottom_up;
  size_t left = frame_bytes_;
  while (left > 0) {
    const ssize_t n = ::send(fd_, p, left, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      failed_ = true;  // EPIPE: ffmpeg has exited; Finish says why
      return false;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  ++frames_;
  return true;
}

std::string FfmpegWriter::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  int status = 0;
  struct rusage usage {};
  pid_t w;
  do {
    w = ::wait4(pid_, &status, 0, &usage);
  } while (w < 0 && errno == EINTR);
  if (w >= 0) {
    encoder_cpu_s_ = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                     1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }
  std::string why;
  if (w < 0) {
    why = std::string("wait4: ") + std::strerror(errno);
  } else if (WIFSIGNALED(status)) {
    why = "killed by signal " + std::to_string(WTERMSIG(status));
  } else if (WEXITSTATUS(status) == 127) {
    why = "exit status 127 (program not found?)";
  } else if (WEXITSTATUS(status) != 0) {
    why = "exit status " + std::to_string(WEXITSTATUS(status));
  }
  if (!why.empty()) {
    const std::string tail = Tail(log_);
    if (!tail.empty()) why += ": " + tail;
  }
  if (log_) std::fclose(log_);
  log_ = nullptr;
  return why;
}

void FfmpegWriter::Finish() {
  if (finished_) throw RunError("video: " + path_ + " was already finished");
  finished_ = true;
  std::string why = Close();
  if (why.empty() && frames_ == 0) why = "no frame was written";
  if (why.empty() && std::rename(part_path_.c_str(), path_.c_str()) != 0) {
    why = std::string("cannot rename ") + part_path_ + ": " + std::strerror(errno);
  }
  if (!why.empty()) {
    ::unlink(part_path_.c_str());
    throw RunError("video: ffmpeg failed writing " + path_ + ": " + why);
  }
}

}  // namespace legi::media
