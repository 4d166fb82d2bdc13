// Running the real `legipulate` program from a test, as a user's shell would.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

namespace legi::test {

struct Result {
  int code;            // the exit code (-1 when the program did not exit normally)
  std::string output;  // stdout and stderr
};

// a shell command line, its stdout and stderr together
inline Result Shell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// `env`: what goes before the program on its command line, e.g. "LEGI_ROOT=/tmp/x" or
// "cd DIR &&"
inline Result Legipulate(const std::string& args, const std::string& env = "") {
  return Shell((env.empty() ? "" : env + " ") + std::string(LEGI_BINARY_DIR) + "/legipulate " +
               args);
}

// a folder of this test process's own, empty (two test runs at once must not share folders)
inline std::string TempDir(const std::string& prefix, const std::string& name) {
  std::string d = ::testing::TempDir() + "/" + prefix + "_" + std::to_string(::getpid()) + "_" +
                  name;
  std::filesystem::remove_all(d);
  return d;
}

// a file's whole text
inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// a copy of a project file at `to` with the first `what` replaced by `with`
inline void WriteEdited(const std::string& from, const std::string& to, const std::string& what,
                        const std::string& with) {
  std::string text = ReadText(from);
  text.replace(text.find(what), what.size(), with);
  std::ofstream(to) << text;
}

// a batch's results.json without what depends on the clock or on how the batch was split into
// runs: wall times, the perception rate measured on the wall clock, CPU times, resumed/run counts
inline nlohmann::json ComparableResults(nlohmann::json j) {
  for (const char* k : {"wall_time_s", "trial_wall_time_s", "trials_resumed", "trials_run"}) {
    j.erase(k);
  }
  for (auto& t : j["trials"]) {
    t.erase("wall_time_s");
    t.erase("perception_hz");
    t.erase("cpu_ms");
  }
  return j;
}

}  // namespace legi::test
