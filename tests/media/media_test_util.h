// Helpers for the video tests: running ffprobe / ffmpeg on a written file.
#pragma once

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace legi::media::test {

// a command's stdout ("" when it fails to start)
inline std::string Run(const std::string& command) {
  std::string out;
  std::FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

// value of key=value in ffprobe's default output, "" when absent
inline std::string ProbeField(const std::string& probe, const std::string& key) {
  const std::string k = key + "=";
  size_t at = probe.find(k);
  if (at == std::string::npos || (at > 0 && probe[at - 1] != '\n')) return "";
  size_t end = probe.find('\n', at);
  return probe.substr(at + k.size(), end == std::string::npos ? end : end - at - k.size());
}

// codec_name, width, height, pix_fmt, avg_frame_rate and nb_read_frames of the first video stream
inline std::string Probe(const std::string& file) {
  return Run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
             "stream=codec_name,width,height,pix_fmt,avg_frame_rate,nb_read_frames "
             "-of default=noprint_wrappers=1 '" + file + "'");
}

// frame n of the video decoded to RGB8, rows top first (empty on failure)
inline std::vector<uint8_t> DecodeFrame(const std::string& file, int n) {
  const std::string s = Run("ffmpeg -v error -i '" + file + "' -vf 'select=eq(n\\," +
                            std::to_string(n) + ")' -vsync 0 -frames:v 1 -f rawvideo "
                            "-pix_fmt rgb24 pipe:1");
  return std::vector<uint8_t>(s.begin(), s.end());
}

inline bool Exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// a fresh folder for a test's files under the build tree
inline std::string OutDir(const std::string& name) {
  const std::string dir = std::string(LEGI_BINARY_DIR) + "/test_out/media/" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  return dir;
}

}  // namespace legi::media::test
