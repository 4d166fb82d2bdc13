// The batch's worker pool (worker_pool.h): spawning the workers, reaping them, and what a
// signal to the batch does to them.
#include "worker_pool.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "legi/common/error.h"

extern char** environ;

namespace legi::batch::internal {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Running {
  pid_t pid;
  Job* job;
  std::chrono::steady_clock::time_point start;
};

pid_t Spawn(const BatchOptions& o, const Job& job) {
  const std::string dir = job.slot.Staging();
  fs::create_directories(dir);
  std::vector<std::string> args = {o.executable, "run", job.scenario->file, "--trial",
                                   std::to_string(job.trial), "--out", dir};
  if (o.bags) {
    args.push_back("--bag");
    args.push_back(dir + "/trial.bag");
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  std::string log = dir + "/log.txt";
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // one rendering thread per worker (llvmpipe starts one per core otherwise)
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    if (std::string(*e).rfind("LP_NUM_THREADS=", 0) != 0) env.emplace_back(*e);
  }
  env.emplace_back("LP_NUM_THREADS=1");
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  int rc = posix_spawn(&pid, o.executable.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw RunError("cannot start " + o.executable + ": " + std::strerror(rc));
  return pid;
}

std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// a trial that did not produce a record: an error of its own, not a failure of the scenario
json ErrorRecord(const Job& job, const std::string& why) {
  return {{"scenario", job.scenario->name}, {"file", job.scenario->file}, {"trial", job.trial},
          {"seed", job.scenario->seed + job.trial},
          {"expected_outcome", scenario::OutcomeName(job.scenario->expect.outcome)},
          {"outcome", scenario::OutcomeName(scenario::Outcome::kError)},
          {"success", false}, {"note", why}};
}


// SIGTERM (Slurm's preemption, scancel, requeue), SIGINT (^C) and SIGHUP while a batch runs: the
// batch kills its workers, gives their trials up (TrialSlot::Release) and exits 128 + the signal
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int sig) { g_stop_signal = sig; }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < kCount; ++i) ::sigaction(kSignals[i], &sa, &old_[i]);
  }
  ~StopSignals() {
    for (int i = 0; i < kCount; ++i) ::sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr int kCount = 3;
  static constexpr int kSignals[kCount] = {SIGTERM, SIGINT, SIGHUP};
  struct sigaction old_[kCount];
};

// a worker killed from outside by a signal that stops processes, not one a bug raises (SIGKILL:
// the OOM killer, or a task's processes killed one by one; SIGTERM, SIGINT, SIGHUP: a scheduler
// or a terminal): its trial did not fail, it was not let finish, and it is run again
bool KilledFromOutside(int status) {
  if (!WIFSIGNALED(status)) return false;
  const int sig = WTERMSIG(status);
  return sig == SIGKILL || sig == SIGTERM || sig == SIGINT || sig == SIGHUP;
}
constexpr int kMaxInterruptions = 2;


// The trials of one batch process: J workers at a time, each trial claimed before it runs and
// published when it is done (shared_folder.h); the trials another live process holds wait, and
// are taken over when their holder is gone.
class Runner {
 public:
  Runner(const BatchOptions& o, std::vector<Job*> todo, std::vector<json>* records)
      : o_(o), pending_(todo.begin(), todo.end()), total_(todo.size()), records_(records),
        tty_(::isatty(2)) {}

  // 0, or 128 + the signal that stopped it
  int Run() {
    StopSignals stop_signals;
    auto last_beat = std::chrono::steady_clock::now();
    while (!pending_.empty() || !running_.empty() || !held_elsewhere_.empty()) {
      if (g_stop_signal) return Stop();
      StartWorkers();
      const bool reaped = Reap();
      const auto now = std::chrono::steady_clock::now();
      if (now - last_beat > std::chrono::seconds(5)) {
        last_beat = now;
        for (const auto& r : running_) r.job->slot.Heartbeat();
        LookElsewhere();
      }
      if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return 0;
  }

 private:
  // who ran the trial whose record this is
  enum class By { kThis, kThisButACopyWasKept, kAnother };
  void Progress(const Job& job, const json& rec, By by) {
    records_->push_back(rec);
    ++done_;
    std::string outcome = rec.value("outcome", "error");
    tally_[outcome]++;
    if (tty_) {
      int width = 30, filled = total_ ? static_cast<int>(width * done_ / total_) : width;
      std::string tallies;
      for (const auto& kv : tally_) tallies += " " + kv.first + ":" + std::to_string(kv.second);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu%s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done_, total_, tallies.c_str());
      if (done_ == total_) std::fprintf(stderr, "\n");
    } else {
      static const char* kBy[] = {"", " (run here; another run's copy was published first)",
                                  " (published by another run)"};
      std::fprintf(stderr, "[%zu/%zu] %s #%d %s%s\n", done_, total_, job.scenario->name.c_str(),
                   job.trial, outcome.c_str(), kBy[static_cast<int>(by)]);
    }
  }

  // a record made here (a timeout, a crash) goes where a worker's would; then the run folder is
  // published, and the record counted is the published one (the same trial when a copy came first)
  void Publish(Job& job, const json* made) {
    if (made) WriteFileAtomic(job.slot.Staging() + "/result.json", made->dump(2) + "\n");
    const By by = job.slot.Publish() ? By::kThis : By::kThisButACopyWasKept;
    json rec;
    if (!job.slot.Published(&rec)) {
      // its copy dropped (taken over meanwhile) and the taker's not there yet: it comes later
      held_elsewhere_.push_back(&job);
      return;
    }
    Progress(job, rec, by);
  }

  void StartWorkers() {
    while (!pending_.empty() && static_cast<int>(running_.size()) < o_.jobs) {
      Job* job = pending_.front();
      pending_.pop_front();
      json rec;
      if (job->slot.Published(&rec)) {
        Progress(*job, rec, By::kAnother);  // run meanwhile by another writer
      } else if (!job->slot.Claim()) {
        held_elsewhere_.push_back(job);
      } else if (job->slot.Published(&rec)) {
        job->slot.Release();  // published between the look and the claim
        Progress(*job, rec, By::kAnother);
      } else {
        running_.push_back({Spawn(o_, *job), job, std::chrono::steady_clock::now()});
      }
    }
  }

  // the workers that ended; true when one did
  bool Reap() {
    bool reaped = false;
    for (size_t i = 0; i < running_.size(); ++i) {
      Running& r = running_[i];
      Job& job = *r.job;
      int status = 0;
      pid_t w = ::waitpid(r.pid, &status, WNOHANG);
      double age = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
      if (w == 0 && age > o_.trial_timeout_s) {
        ::kill(r.pid, SIGKILL);
        ::waitpid(r.pid, &status, 0);
        json rec = ErrorRecord(job, "timed out after " + std::to_string(o_.trial_timeout_s) + " s");
        Publish(job, &rec);
      } else if (w == r.pid) {
        if (g_stop_signal && WIFSIGNALED(status)) {
          job.slot.Release();  // killed with the batch: given up, not failed
        } else if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {
          BadInput(r);
        } else if (KilledFromOutside(status) && job.interrupted < kMaxInterruptions) {
          ++job.interrupted;
          std::fprintf(stderr, "%s #%d: worker killed by signal %d; running it again\n",
                       job.scenario->name.c_str(), job.trial, WTERMSIG(status));
          std::error_code ec;
          fs::remove_all(job.slot.Staging(), ec);
          r = {Spawn(o_, job), &job, std::chrono::steady_clock::now()};
          continue;
        } else {
          Finished(job, status);
        }
      } else {
        continue;
      }
      running_.erase(running_.begin() + i);
      --i;
      reaped = true;
    }
    return reaped;
  }

  void Finished(Job& job, int status) {
    json rec;
    if (ReadRecord(job.slot.Staging() + "/result.json", &rec)) {
      Publish(job, nullptr);
      return;
    }
    std::string why = WIFSIGNALED(status)
                          ? "crashed (signal " + std::to_string(WTERMSIG(status)) + ")"
                          : "exited " + std::to_string(WEXITSTATUS(status)) + " without a record";
    std::string last = LastLine(job.slot.Staging() + "/log.txt");
    rec = ErrorRecord(job, why + (last.empty() ? "" : ": " + last));
    Publish(job, &rec);
  }

  // bad input found only when building a trial's world (for example a randomised placement that
  // overlaps the robot): the batch stops with the trial's message, its trials given up
  [[noreturn]] void BadInput(const Running& bad) {
    const std::string why = LastLine(bad.job->slot.Staging() + "/log.txt");
    for (auto& other : running_) {
      if (other.pid != bad.pid) {
        int status = 0;
        ::kill(other.pid, SIGKILL);
        ::waitpid(other.pid, &status, 0);
      }
      other.job->slot.Release();
    }
    throw InputError(bad.job->scenario->file, "", why);
  }

  // the trials held elsewhere: published since, or free to take over
  void LookElsewhere() {
    for (size_t i = 0; i < held_elsewhere_.size(); ++i) {
      json rec;
      Job* job = held_elsewhere_[i];
      if (job->slot.Published(&rec)) {
        Progress(*job, rec, By::kAnother);
      } else if (job->slot.LiveHolder().empty()) {
        pending_.push_back(job);
      } else {
        continue;
      }
      held_elsewhere_.erase(held_elsewhere_.begin() + i);
      --i;
    }
  }

  int Stop() {
    const int sig = g_stop_signal;
    for (auto& r : running_) ::kill(r.pid, SIGKILL);
    for (auto& r : running_) {
      int status = 0;
      ::waitpid(r.pid, &status, 0);
      r.job->slot.Release();
    }
    std::fprintf(stderr, "%s: stopped by signal %d; %zu trials given up, to run on resume\n",
                 o_.out.c_str(), sig, running_.size());
    return 128 + sig;
  }

  const BatchOptions& o_;
  std::deque<Job*> pending_;
  std::vector<Job*> held_elsewhere_;
  std::vector<Running> running_;
  size_t total_, done_ = 0;
  std::map<std::string, int> tally_;
  std::vector<json>* records_;
  bool tty_;
};

}  // namespace

int RunJobs(const BatchOptions& o, const std::vector<Job*>& todo, std::vector<json>* records) {
  return Runner(o, todo, records).Run();
}

}  // namespace legi::batch::internal
