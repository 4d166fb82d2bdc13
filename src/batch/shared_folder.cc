#include "legi/batch/shared_folder.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "legi/common/error.h"

namespace legi::batch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// a process of this machine as /proc/PID/stat shows it: its state (field 3) and its start time
// in clock ticks since boot (field 22); start 0 when there is no such process
struct ProcState {
  char state = 0;
  unsigned long long start_ticks = 0;
};
ProcState ReadProc(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t close = text.rfind(')');  // the command name may hold spaces and parentheses
  ProcState p;
  if (close == std::string::npos) return p;
  std::istringstream rest(text.substr(close + 1));
  std::string field;
  for (int i = 3; i <= 22 && (rest >> field); ++i) {
    if (i == 3) p.state = field[0];
    if (i == 22) p.start_ticks = std::strtoull(field.c_str(), nullptr, 10);
  }
  return p;
}

std::string PidNamespace() {
  std::error_code ec;
  return fs::read_symlink("/proc/self/ns/pid", ec).string();
}

double AgeSeconds(const struct stat& st) {
  auto now = std::chrono::system_clock::now().time_since_epoch();
  double mtime = st.st_mtim.tv_sec + st.st_mtim.tv_nsec * 1e-9;
  return std::chrono::duration<double>(now).count() - mtime;
}

}  // namespace

json Holder::ToJson() const {
  return {{"host", host}, {"boot_id", boot_id}, {"pid_ns", pid_ns}, {"pid", pid},
          {"start_ticks", start_ticks}, {"task", task}};
}

const Holder& Me() {
  static const Holder me = [] {
    Holder h;
    char name[256] = {};
    ::gethostname(name, sizeof(name) - 1);
    h.host = name;
    h.boot_id = FirstLine("/proc/sys/kernel/random/boot_id");
    h.pid_ns = PidNamespace();
    h.pid = ::getpid();
    h.start_ticks = ReadProc(h.pid).start_ticks;
    if (const char* job = std::getenv("SLURM_JOB_ID")) {
      h.task = job;
      if (const char* a = std::getenv("SLURM_ARRAY_JOB_ID")) {
        const char* t = std::getenv("SLURM_ARRAY_TASK_ID");
        h.task = std::string(a) + "_" + (t ? t : "?");
      }
    }
    return h;
  }();
  return me;
}

bool ReadRecord(const std::string& path, json* out) {
  std::ifstream in(path);
  if (!in) return false;
  try {
    *out = json::parse(in);
    return out->is_object() && out->contains("outcome");
  } catch (const json::exception&) {
    return false;
  }
}

TrialSlot::TrialSlot(std::string scenario_dir, int trial, double stale_after_s)
    : dir_(std::move(scenario_dir)), trial_(trial), stale_after_s_(stale_after_s) {
  const std::string k = std::to_string(trial);
  final_ = dir_ + "/" + k;
  staging_ = dir_ + "/." + k + ".run." + Me().host + "." + std::to_string(Me().pid);
}

std::string TrialSlot::ClaimPath(int generation) const {
  return dir_ + "/." + std::to_string(trial_) + ".claim." + std::to_string(generation);
}

bool TrialSlot::Published(json* record) const {
  return ReadRecord(final_ + "/result.json", record);
}

bool TrialSlot::Stale(const std::string& claim_path) const {
  struct stat st {};
  if (::stat(claim_path.c_str(), &st) != 0) return false;  // gone: its holder published or left
  json holder;
  {
    std::ifstream in(claim_path);
    try {
      holder = json::parse(in);
    } catch (const json::exception&) {
      holder = nullptr;  // being written, or its writer was killed: judged by its age alone
    }
  }
  if (holder.is_object() && holder.value("released", false)) return true;
  if (holder.is_object() && holder.value("host", "") == Me().host &&
      holder.value("boot_id", "") == Me().boot_id && holder.value("pid_ns", "") == Me().pid_ns) {
    // this machine since its last boot, the same pid namespace: the holder is gone when its pid
    // no longer runs with the start time it had, or is a zombie; a stopped one (^Z, SIGSTOP) is
    // judged by its heartbeat, as one elsewhere
    const ProcState p = ReadProc(holder.value("pid", 0L));
    if (p.start_ticks != holder.value("start_ticks", 0ULL) || p.state == 'Z' || p.state == 'X') {
      return true;
    }
    if (p.state != 'T' && p.state != 't') return false;
  }
  // another machine (or this one before a reboot, another container, a namesake): judged by the
  // heartbeat alone
  return AgeSeconds(st) > stale_after_s_;
}

int TrialSlot::Generations() const {
  int g = 0;
  while (fs::exists(ClaimPath(g))) ++g;
  return g;
}

std::string TrialSlot::LiveHolder() const {
  const int g = Generations();
  if (g == 0) return "";
  const std::string path = ClaimPath(g - 1);
  if (Stale(path)) return "";
  std::ifstream in(path);
  try {
    json h = json::parse(in);
    return h.value("host", "?") + " pid " + std::to_string(h.value("pid", 0L)) +
           (h.value("task", "").empty() ? "" : " (Slurm " + h.value("task", "") + ")");
  } catch (const json::exception&) {
    return "?";
  }
}

bool TrialSlot::Claim() {
  fs::create_directories(dir_);
  const int g = Generations();
  json previous;
  if (g > 0) {
    const std::string newest = ClaimPath(g - 1);
    if (!Stale(newest)) return false;
    std::ifstream in(newest);
    try {
      previous = json::parse(in);
    } catch (const json::exception&) {
    }
  }
  const std::string mine = ClaimPath(g);
  int fd = ::open(mine.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return false;  // another process took it first
    throw RunError("cannot create " + mine + ": " + std::strerror(errno));
  }
  const std::string text = Me().ToJson().dump() + "\n";
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!written) {
    fs::remove(mine);
    throw RunError("cannot write " + mine);
  }
  generation_ = g;
  // what the holder taken over left behind
  if (previous.is_object()) {
    std::error_code ec;
    fs::remove_all(dir_ + "/." + std::to_string(trial_) + ".run." + previous.value("host", "") +
                       "." + std::to_string(previous.value("pid", 0L)),
                   ec);
  }
  fs::remove_all(staging_);
  return true;
}

void TrialSlot::Heartbeat() const {
  if (generation_ >= 0) ::utimensat(AT_FDCWD, ClaimPath(generation_).c_str(), nullptr, 0);
}

bool TrialSlot::StillHeld() const {
  if (generation_ < 0 || fs::exists(ClaimPath(generation_ + 1))) return false;
  std::ifstream in(ClaimPath(generation_));
  try {
    const json h = json::parse(in);
    return h.value("host", "") == Me().host && h.value("pid", 0L) == Me().pid &&
           !h.value("released", false);
  } catch (const json::exception&) {
    return false;
  }
}

bool TrialSlot::Publish() {
  std::error_code ec;
  bool published = false;
  // taken over while this process was silent (stopped, a node paused): the taker's copy is the
  // one to keep; this one is dropped, never published over it
  const bool held = StillHeld();
  for (int attempt = 0; held && attempt < 2 && !published; ++attempt) {
    if (::rename(staging_.c_str(), final_.c_str()) == 0) {
      published = true;
      break;
    }
    if (errno != EEXIST && errno != ENOTEMPTY) {
      throw RunError("cannot publish " + staging_ + " as " + final_ + ": " + std::strerror(errno));
    }
    // a copy came first: it stays, readable now or not
    if (fs::exists(final_ + "/result.json")) break;
    // a folder without a record: an older legipulate's killed run, moved aside and removed
    const std::string aside = dir_ + "/." + std::to_string(trial_) + ".stale." + Me().host + "." +
                              std::to_string(Me().pid);
    if (::rename(final_.c_str(), aside.c_str()) == 0) fs::remove_all(aside, ec);
  }
  if (!published) fs::remove_all(staging_, ec);
  if (held) {
    for (int g = Generations() - 1; g >= 0; --g) fs::remove(ClaimPath(g), ec);
  }
  generation_ = -1;
  return published;
}

void TrialSlot::Release() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (generation_ < 0) return;
  // the claim stays, marked given up, so that the generations have no gap (Claim finds the
  // newest by counting up); a taker judges it stale at once
  const std::string path = ClaimPath(generation_);
  json record;
  if (Published(&record)) {
    fs::remove(path, ec);  // a copy came first: nobody will claim the trial again
  } else {
    json given_up = Me().ToJson();
    given_up["released"] = true;
    std::ofstream(path, std::ios::trunc) << given_up.dump() << "\n";
  }
  generation_ = -1;
}

}  // namespace legi::batch
