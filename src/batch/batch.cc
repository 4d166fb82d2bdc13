#include "legi/batch/batch.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/experiment/trial.h"

extern char** environ;

namespace legi::batch {
namespace fs = std::filesystem;
using nlohmann::json;

std::pair<double, double> Wilson95(int k, int n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054;
  double p = static_cast<double>(k) / n;
  double denom = 1 + z * z / n;
  double centre = (p + z * z / (2.0 * n)) / denom;
  double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::pair<int, int> ParseShard(const std::string& text) {
  int k = -1, n = -1;
  char slash = 0, extra = 0;
  std::istringstream is(text);
  if (!(is >> k >> slash >> n) || slash != '/' || (is >> extra) || n < 1 || k < 0 || k >= n) {
    throw InputError("--shard", "", "expected K/N with 0 <= K < N, got '" + text + "'");
  }
  return {k, n};
}

void WriteFileAtomic(const std::string& path, const std::string& text) {
  fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw RunError("cannot write " + tmp);
    out << text;
    out.flush();
    if (!out) throw RunError("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

json Environment() {
  std::string cpu = "unknown";
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  int v = mj_version();
  std::string mujoco = std::to_string(v / 100) + "." + std::to_string(v / 10 % 10) + "." +
                       std::to_string(v % 10);
#if defined(__clang__)
  std::string compiler = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  std::string compiler = std::string("gcc ") + __VERSION__;
#else
  std::string compiler = "unknown";
#endif
  // the renderer is the trials' (each records the one that drew its frames): Summarise fills it
  return {{"legipulate", Version()}, {"mujoco", mujoco}, {"gl_renderer", nullptr},
          {"compiler", compiler}, {"cpu", cpu},
          {"cpu_threads", static_cast<int>(std::thread::hardware_concurrency())}};
}

json Summarise(const std::vector<scenario::Scenario>& scenarios, const std::vector<json>& records) {
  json out;
  out["version"] = 1;
  out["environment"] = Environment();
  for (const auto& r : records) {
    if (r.contains("gl_renderer") && r["gl_renderer"].is_string()) {
      out["environment"]["gl_renderer"] = r["gl_renderer"];
      break;
    }
  }
  out["scenarios"] = json::array();
  for (const auto& s : scenarios) {
    int n = 0, k = 0, first = 0;
    std::map<std::string, int> outcomes;
    for (const auto& r : records) {
      if (r.value("scenario", "") != s.name) continue;
      ++n;
      if (r.value("success", false)) ++k;
      if (r.value("first_attempt_success", false)) ++first;
      outcomes[r.value("outcome", "error")]++;
    }
    auto [lo, hi] = Wilson95(k, n);
    out["scenarios"].push_back({{"name", s.name}, {"file", s.file}, {"trials", n},
                                {"successes", k},
                                {"success_rate", n ? static_cast<double>(k) / n : 0.0},
                                {"wilson95", {lo, hi}},
                                {"expected_outcome", scenario::OutcomeName(s.expect.outcome)},
                                {"min_success_rate", s.expect.min_success_rate},
                                {"outcomes", outcomes},
                                {"first_attempt_successes", first},
                                {"first_attempt_success_rate",
                                 n ? static_cast<double>(first) / n : 0.0}});
  }
  out["trials"] = records;
  return out;
}

namespace {

struct Job {
  const scenario::Scenario* scenario;
  int trial;
  std::string dir;
};

struct Running {
  pid_t pid;
  Job job;
  std::chrono::steady_clock::time_point start;
};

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

pid_t Spawn(const BatchOptions& o, const Job& job) {
  fs::create_directories(job.dir);
  std::vector<std::string> args = {o.executable, "run", job.scenario->file, "--trial",
                                   std::to_string(job.trial), "--out", job.dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  std::string log = job.dir + "/log.txt";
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

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string Num(const json& v) {
  if (v.is_null()) return "";
  std::ostringstream os;
  os.precision(6);
  if (v.is_number()) os << v.get<double>();
  else if (v.is_boolean()) os << (v.get<bool>() ? "true" : "false");
  else os << v.dump();
  return os.str();
}

std::string XmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// sorted records -> results.json, trials.csv and JUnit, with expectations and the baseline;
// the exit code
int FinishBatch(const std::vector<scenario::Scenario>& scenarios, std::vector<json> records,
                const json& baseline, const std::string& out, const std::string& junit,
                double wall_time_s, int resumed) {
  // records in a fixed order, whatever the order they finished in
  std::sort(records.begin(), records.end(), [&](const json& a, const json& b) {
    auto ia = std::find_if(scenarios.begin(), scenarios.end(),
                           [&](const auto& s) { return s.name == a.value("scenario", ""); });
    auto ib = std::find_if(scenarios.begin(), scenarios.end(),
                           [&](const auto& s) { return s.name == b.value("scenario", ""); });
    if (ia != ib) return ia < ib;
    return a.value("trial", 0) < b.value("trial", 0);
  });
  json results = Summarise(scenarios, records);
  results["wall_time_s"] = wall_time_s;
  results["trials_resumed"] = resumed;
  results["trials_run"] = static_cast<int>(records.size()) - resumed;
  double trial_wall = 0;
  for (const auto& r : records) trial_wall += r.value("wall_time_s", 0.0);
  results["trial_wall_time_s"] = trial_wall;
  int name_width = 24;  // the summary's first column: the longest scenario name
  for (const auto& s : scenarios) name_width = std::max(name_width, static_cast<int>(s.name.size()));

  // expectations and baseline
  int code = 0;
  for (auto& sc : results["scenarios"]) {
    std::string why;
    if (sc["success_rate"].get<double>() < sc["min_success_rate"].get<double>()) {
      why = "success rate below " + Num(sc["min_success_rate"]);
    }
    if (!baseline.is_null()) {
      for (const auto& b : baseline["scenarios"]) {
        if (b.value("name", "") != sc["name"].get<std::string>() || !b.contains("wilson95")) continue;
        // below the baseline: this batch's whole interval under the baseline's, so that a
        // small CI batch fails on a real drop and not on one unlucky trial
        double lo = b["wilson95"][0].get<double>();
        if (sc["wilson95"][1].get<double>() < lo) {
          why += std::string(why.empty() ? "" : "; ") + "below the baseline's interval (" +
                 Num(sc["wilson95"][1]) + " < " + Num(lo) + ")";
        }
      }
    }
    sc["passed"] = why.empty();
    if (!why.empty()) {
      sc["failure"] = why;
      code = 1;
    }
    std::fprintf(stderr, "%-*s %3d/%-3d success %.2f [%.2f, %.2f] expected %s%s\n",
                 name_width, sc["name"].get<std::string>().c_str(), sc["successes"].get<int>(),
                 sc["trials"].get<int>(), sc["success_rate"].get<double>(),
                 sc["wilson95"][0].get<double>(), sc["wilson95"][1].get<double>(),
                 sc["expected_outcome"].get<std::string>().c_str(),
                 why.empty() ? "" : ("  FAIL: " + why).c_str());
  }
  WriteFileAtomic(out + "/results.json", results.dump(2) + "\n");

  // trials.csv: one row per trial
  std::ostringstream csv;
  csv << "scenario,trial,seed,expected_outcome,outcome,success,leg,key_point_error_m,"
         "tip_rms_error_m,tip_max_error_m,overload_triggered,shutdown,robot_fell,"
         "perception_hz,sim_time_s,wall_time_s,attempts,first_attempt_outcome,"
         "manipulating_leg_peak_effort\n";
  for (const auto& r : records) {
    // the manipulating leg's (both front legs' for "both") largest effort over the trial
    std::string peak;
    if (r.contains("peak_abs_effort") && r["peak_abs_effort"].is_object() && r.contains("leg") &&
        r["leg"].is_string() && !r["leg"].get<std::string>().empty()) {
      const std::string leg = r["leg"].get<std::string>();
      double m = 0;
      for (const auto& [joint, value] : r["peak_abs_effort"].items()) {
        const std::string of = joint.substr(0, 2);
        if ((leg == "both" ? (of == "AL" || of == "AR") : of == leg) && value.is_number()) {
          m = std::max(m, value.get<double>());
        }
      }
      peak = Num(json(m));
    }
    auto f = [&](const char* k) { return r.contains(k) ? Num(r[k]) : std::string(); };
    auto s = [&](const char* k) {
      return r.contains(k) && r[k].is_string() ? Csv(r[k].get<std::string>()) : std::string();
    };
    csv << s("scenario") << "," << f("trial") << "," << f("seed") << "," << s("expected_outcome")
        << "," << s("outcome") << "," << f("success") << "," << s("leg") << ","
        << f("key_point_error_m") << "," << f("tip_rms_error_m") << "," << f("tip_max_error_m")
        << "," << f("overload_triggered") << "," << f("shutdown") << "," << f("robot_fell") << ","
        << f("perception_hz") << "," << f("sim_time_s") << "," << f("wall_time_s") << ","
        << f("attempts") << "," << s("first_attempt_outcome") << "," << peak << "\n";
  }
  WriteFileAtomic(out + "/trials.csv", csv.str());

  // JUnit: a test case per scenario
  if (!junit.empty()) {
    std::ostringstream x;
    int failures = 0;
    for (const auto& sc : results["scenarios"]) failures += sc["passed"].get<bool>() ? 0 : 1;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"legipulate\" tests=\""
      << results["scenarios"].size() << "\" failures=\"" << failures << "\">\n";
    for (const auto& sc : results["scenarios"]) {
      x << "  <testcase classname=\"legipulate\" name=\"" << XmlEscape(sc["name"]) << "\">\n";
      if (!sc["passed"].get<bool>()) {
        x << "    <failure message=\"" << XmlEscape(sc["failure"]) << "\">outcomes "
          << XmlEscape(sc["outcomes"].dump()) << "</failure>\n";
      }
      x << "  </testcase>\n";
    }
    x << "</testsuite>\n";
    WriteFileAtomic(junit, x.str());
  }
  return code;
}

json LoadBaseline(const std::string& path) {
  json baseline;
  if (path.empty()) return baseline;
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "no such file");
  try {
    baseline = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path, "", std::string("not JSON: ") + e.what());
  }
  if (!baseline.is_object() || !baseline.contains("scenarios") ||
      !baseline["scenarios"].is_array()) {
    throw InputError(path, "scenarios", "missing or not a list");
  }
  return baseline;
}

}  // namespace

int RunBatch(const BatchOptions& o) {
  // every scenario is read and checked before anything is written
  if (o.inputs.empty() && o.scenarios.empty()) throw InputError("batch", "", "no scenario given");
  if (o.jobs < 1) throw InputError("--jobs", "", "must be at least 1");
  if (o.trials < 0) throw InputError("--trials", "", "must be at least 1");
  std::vector<scenario::Scenario> scenarios;
  std::set<std::string> names;
  for (const auto& s : o.scenarios) {
    scenarios.push_back(s);
    if (!names.insert(s.name).second) {
      throw InputError(s.file, "name", "'" + s.name + "' is used by another scenario");
    }
  }
  for (const auto& in : o.inputs) {
    for (const auto& f : scenario::ScenarioFiles(in)) {
      scenarios.push_back(scenario::LoadScenario(f));
      if (!names.insert(scenarios.back().name).second) {
        throw InputError(f, "name", "'" + scenarios.back().name + "' is used by another scenario");
      }
    }
  }
  json baseline = LoadBaseline(o.baseline);

  // the work: every (scenario, trial) of this shard, minus what a resumed batch already has
  std::vector<Job> todo;
  std::vector<json> records;
  int resumed = 0;  // trials a resumed batch already had
  for (const auto& s : scenarios) {
    int n = o.trials > 0 ? o.trials : s.trials;
    for (int k = 0; k < n; ++k) {
      if (k % o.shard_count != o.shard_index) continue;
      Job job{&s, k, o.out + "/trials/" + s.name + "/" + std::to_string(k)};
      json rec;
      if (o.resume && ReadRecord(job.dir + "/result.json", &rec)) {
        records.push_back(rec);
        ++resumed;
        continue;
      }
      todo.push_back(job);
    }
  }
  // every trial's world is built once here, so that a bad placement stops the batch first
  for (const Job& job : todo) {
    experiment::TrialOptions t;
    t.trial = job.trial;
    experiment::ValidateTrial(*job.scenario, t);
  }
  if (!o.resume && fs::exists(o.out + "/trials")) {
    throw InputError(o.out, "--out", "holds an earlier batch; pass --resume or another --out");
  }
  if (o.before_writing) o.before_writing(scenarios);
  fs::create_directories(o.out);

  // J workers at a time
  const bool tty = ::isatty(2);
  const size_t total = todo.size();
  size_t next = 0, done = 0;
  std::vector<Running> running;
  std::map<std::string, int> tally;
  auto wall0 = std::chrono::steady_clock::now();
  auto progress = [&](const Job& job, const json& rec) {
    ++done;
    std::string outcome = rec.value("outcome", "error");
    tally[outcome]++;
    if (tty) {
      int width = 30, filled = total ? static_cast<int>(width * done / total) : width;
      std::string tallies;
      for (const auto& kv : tally) tallies += " " + kv.first + ":" + std::to_string(kv.second);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu%s   ", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), done, total, tallies.c_str());
      if (done == total) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "[%zu/%zu] %s #%d %s\n", done, total, job.scenario->name.c_str(),
                   job.trial, outcome.c_str());
    }
  };
  while (next < total || !running.empty()) {
    while (next < total && static_cast<int>(running.size()) < o.jobs) {
      const Job& job = todo[next++];
      running.push_back({Spawn(o, job), job, std::chrono::steady_clock::now()});
    }
    bool reaped = false;
    for (size_t i = 0; i < running.size(); ++i) {
      Running& r = running[i];
      int status = 0;
      pid_t w = ::waitpid(r.pid, &status, WNOHANG);
      double age = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
      if (w == 0 && age > o.trial_timeout_s) {
        ::kill(r.pid, SIGKILL);
        ::waitpid(r.pid, &status, 0);
        json rec = ErrorRecord(r.job, "timed out after " + std::to_string(o.trial_timeout_s) + " s");
        WriteFileAtomic(r.job.dir + "/result.json", rec.dump(2) + "\n");
        records.push_back(rec);
        progress(r.job, rec);
      } else if (w == r.pid) {
        json rec;
        if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {
          // bad input found only when building a trial's world (for example a randomised
          // placement that overlaps the robot): the batch stops with the trial's message
          for (auto& other : running) {
            if (other.pid != r.pid) ::kill(other.pid, SIGKILL);
          }
          throw InputError(r.job.scenario->file, "", LastLine(r.job.dir + "/log.txt"));
        }
        if (!ReadRecord(r.job.dir + "/result.json", &rec)) {
          std::string why = WIFSIGNALED(status)
                                ? "crashed (signal " + std::to_string(WTERMSIG(status)) + ")"
                                : "exited " + std::to_string(WEXITSTATUS(status)) +
                                      " without a record";
          std::string last = LastLine(r.job.dir + "/log.txt");
          rec = ErrorRecord(r.job, why + (last.empty() ? "" : ": " + last));
          WriteFileAtomic(r.job.dir + "/result.json", rec.dump(2) + "\n");
        }
        records.push_back(rec);
        progress(r.job, rec);
      } else {
        continue;
      }
      running.erase(running.begin() + i);
      --i;
      reaped = true;
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return FinishBatch(scenarios, records, baseline, o.out, o.junit, wall, resumed);
}

int Merge(const std::vector<std::string>& inputs, const std::string& out,
          const std::string& baseline_file, const std::string& junit) {
  // every input and the records in it, before anything is written
  if (inputs.empty()) throw InputError("merge", "", "no batch folder given");
  json baseline = LoadBaseline(baseline_file);
  std::vector<scenario::Scenario> scenarios;
  std::map<std::pair<std::string, int>, std::pair<json, std::string>> by_key;
  for (const auto& dir : inputs) {
    std::string results = dir + "/results.json";
    std::ifstream in(results);
    if (!in) throw InputError(results, "", "no such file (not a batch folder?)");
    json r;
    try {
      r = json::parse(in);
    } catch (const json::exception& e) {
      throw InputError(results, "", std::string("not JSON: ") + e.what());
    }
    if (!r.contains("scenarios") || !r["scenarios"].is_array()) {
      throw InputError(results, "scenarios", "missing or not a list");
    }
    for (const auto& sc : r["scenarios"]) {
      std::string name = sc.value("name", "");
      if (std::find_if(scenarios.begin(), scenarios.end(),
                       [&](const auto& s) { return s.name == name; }) != scenarios.end()) {
        continue;
      }
      scenario::Scenario s;
      s.name = name;
      s.file = sc.value("file", "");
      const std::string expected = sc.value("expected_outcome", "");
      try {
        s.expect.outcome = scenario::OutcomeFromName(expected);
      } catch (const std::invalid_argument&) {
        throw InputError(results, "scenarios." + name + ".expected_outcome",
                         "'" + expected + "' is not an outcome");
      }
      s.expect.min_success_rate = sc.value("min_success_rate", 0.9);
      scenarios.push_back(s);
    }
    if (!fs::is_directory(dir + "/trials")) continue;
    for (const auto& e : fs::recursive_directory_iterator(dir + "/trials")) {
      if (e.path().filename() != "result.json") continue;
      json rec;
      if (!ReadRecord(e.path().string(), &rec)) {
        throw InputError(e.path().string(), "", "not a trial record");
      }
      auto key = std::make_pair(rec.value("scenario", ""), rec.value("trial", -1));
      auto it = by_key.find(key);
      if (it == by_key.end()) {
        by_key[key] = {rec, e.path().string()};
        continue;
      }
      // the same trial in two shards: fine when they agree (wall times aside)
      json a = it->second.first, b = rec;
      for (json* j : {&a, &b}) {
        j->erase("wall_time_s");
        j->erase("perception_hz");
        j->erase("cpu_ms");
      }
      if (a != b) {
        throw InputError(e.path().string(), key.first + " trial " + std::to_string(key.second),
                         "differs from " + it->second.second);
      }
    }
  }
  std::vector<json> records;
  for (auto& kv : by_key) records.push_back(kv.second.first);
  fs::create_directories(out);
  return FinishBatch(scenarios, records, baseline, out, junit, 0.0,
                     static_cast<int>(records.size()));
}

}  // namespace legi::batch
