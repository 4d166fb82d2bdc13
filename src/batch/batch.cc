#include "legi/batch/batch.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "legi/batch/shared_folder.h"
#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/experiment/trial.h"
#include "internal.h"
#include "worker_pool.h"

namespace legi::batch {
namespace fs = std::filesystem;
using internal::CheckManifest;
using internal::FinishBatch;
using internal::Job;
using internal::LoadBaseline;
using internal::WriteManifest;
using nlohmann::json;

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
  // unique across the hosts that may share the folder, and across threads
  static std::atomic<unsigned> count{0};
  std::string tmp = path + ".tmp." + Me().host + "." + std::to_string(::getpid()) + "." +
                    std::to_string(count++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw RunError("cannot write " + tmp);
    out << text;
    out.flush();
    if (!out) throw RunError("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

std::vector<scenario::Scenario> ReadBatchScenarios(const BatchOptions& o) {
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
  return scenarios;
}

int RunBatch(const BatchOptions& given) {
  // every scenario is read and checked before anything is written
  BatchOptions o = given;
  std::vector<scenario::Scenario> scenarios = ReadBatchScenarios(o);
  if (o.resume && !o.collect && !o.validate_only) {
    // each scenario's own count from here on: the folder's, the options' or the larger
    scenarios = internal::ResumedScenarios(std::move(scenarios), o);
    o.trials = 0;
  }
  json baseline = LoadBaseline(o.baseline);

  // the work: every (scenario, trial) of this shard, minus what is already published there
  // (resumed, or run meanwhile by another writer)
  std::vector<std::unique_ptr<Job>> jobs;
  std::vector<Job*> todo;
  std::vector<json> records;
  std::vector<std::string> missing;  // collecting: the trials nobody published
  int resumed = 0;  // trials a resumed batch already had
  for (const auto& s : scenarios) {
    int n = o.trials > 0 ? o.trials : s.trials;
    for (int k = 0; k < n; ++k) {
      if (k % o.shard_count != o.shard_index) continue;
      jobs.push_back(std::make_unique<Job>(
          Job{&s, k, TrialSlot(o.out + "/trials/" + s.name, k, o.stale_after_s)}));
      json rec;
      if ((o.resume || o.collect) && jobs.back()->slot.Published(&rec)) {
        records.push_back(rec);
        ++resumed;
      } else if (o.collect) {
        missing.push_back(s.name + " #" + std::to_string(k));
      } else {
        todo.push_back(jobs.back().get());
      }
    }
  }
  if (o.collect) {
    if (o.validate_only) return 0;
    if (!missing.empty()) {
      std::fprintf(stderr, "%s: %zu trials missing (%s%s): no run has published them; run the "
                           "same command without --collect, or resubmit, to run them\n",
                   o.out.c_str(), missing.size(), missing.front().c_str(),
                   missing.size() > 1 ? ", ..." : "");
    }
    fs::create_directories(o.out);
    if (o.before_writing) o.before_writing(scenarios);  // a sweep's variants: their files
    int code = FinishBatch(scenarios, records, baseline, o.out, o.junit, 0.0, resumed, missing);
    return missing.empty() ? code : 1;
  }
  // every trial's world is built once here, so that a bad placement stops the batch first
  for (const Job* job : todo) {
    experiment::TrialOptions t;
    t.trial = job->trial;
    experiment::ValidateTrial(*job->scenario, t);
  }
  if (!o.resume && fs::exists(o.out + "/trials")) {
    throw InputError(o.out, "--out", "holds an earlier batch; pass --resume or another --out");
  }
  if (o.validate_only) {
    CheckManifest(scenarios, o);
    if (!o.prepare) return 0;
  }
  if (o.before_writing) o.before_writing(scenarios);
  fs::create_directories(o.out);
  WriteManifest(scenarios, o);
  if (o.validate_only) return 0;  // prepared

  auto wall0 = std::chrono::steady_clock::now();
  if (int stopped = internal::RunJobs(o, todo, &records)) return stopped;
  if (o.no_report) return 0;
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return FinishBatch(scenarios, records, baseline, o.out, o.junit, wall, resumed, {});
}

namespace {

// DIR/results.json of a batch folder being merged
json ReadResults(const std::string& dir) {
  std::string results = dir + "/results.json";
  std::ifstream in(results);
  if (!in) throw InputError(results, "", "no such file (not a batch folder?)");
  return internal::ParseListing(in, results);
}

// the scenarios of a results.json (read from `results`) not yet in `scenarios`, as much of
// them as the report needs: name, file and expectation
void AddScenarios(const json& r, const std::string& results,
                  std::vector<scenario::Scenario>* scenarios) {
  for (const auto& sc : r["scenarios"]) {
    std::string name = sc.value("name", "");
    if (std::find_if(scenarios->begin(), scenarios->end(),
                     [&](const auto& s) { return s.name == name; }) != scenarios->end()) {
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
    s.expect.judged = sc.value("judged", true);
    scenarios->push_back(s);
  }
}

// DIR/trials/<scenario>/<k>/result.json, sorted; the dot names are runs not published
// (shared_folder.h)
std::vector<fs::path> PublishedRecordFiles(const std::string& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir + "/trials")) return files;
  for (const auto& sc : fs::directory_iterator(dir + "/trials")) {
    if (!sc.is_directory()) continue;
    for (const auto& t : fs::directory_iterator(sc.path())) {
      if (t.path().filename().string().rfind('.', 0) == 0 || !t.is_directory()) continue;
      if (fs::exists(t.path() / "result.json")) files.push_back(t.path() / "result.json");
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// the records by (scenario, trial), each with the file it came from
using RecordsByTrial = std::map<std::pair<std::string, int>, std::pair<json, std::string>>;

// the record at `path` added to by_key; the same trial in two shards is fine when they agree
// (wall times aside)
void AddRecord(const fs::path& path, RecordsByTrial* by_key) {
  json rec;
  if (!ReadRecord(path.string(), &rec)) {
    throw InputError(path.string(), "", "not a trial record");
  }
  auto key = std::make_pair(rec.value("scenario", ""), rec.value("trial", -1));
  auto it = by_key->find(key);
  if (it == by_key->end()) {
    (*by_key)[key] = {rec, path.string()};
    return;
  }
  json a = it->second.first, b = rec;
  for (json* j : {&a, &b}) {
    j->erase("wall_time_s");
    j->erase("perception_hz");
    j->erase("cpu_ms");
  }
  if (a != b) {
    throw InputError(path.string(), key.first + " trial " + std::to_string(key.second),
                     "differs from " + it->second.second);
  }
}

}  // namespace

int Merge(const std::vector<std::string>& inputs, const std::string& out,
          const std::string& baseline_file, const std::string& junit) {
  // every input and the records in it, before anything is written
  if (inputs.empty()) throw InputError("merge", "", "no batch folder given");
  json baseline = LoadBaseline(baseline_file);
  std::vector<scenario::Scenario> scenarios;
  RecordsByTrial by_key;
  for (const auto& dir : inputs) {
    AddScenarios(ReadResults(dir), dir + "/results.json", &scenarios);
    for (const auto& path : PublishedRecordFiles(dir)) AddRecord(path, &by_key);
  }
  std::vector<json> records;
  for (auto& kv : by_key) records.push_back(kv.second.first);
  fs::create_directories(out);
  return FinishBatch(scenarios, records, baseline, out, junit, 0.0,
                     static_cast<int>(records.size()), {});
}

}  // namespace legi::batch
