// Batches of trials: worker processes, shards, resume, statistics, JUnit.
//
// Each trial runs in its own process (`legipulate run`), so a crash or a hang is recorded as an
// error of that trial and the batch goes on; each trial is claimed before it runs and published
// whole when it is done (shared_folder.h), so that a killed batch resumes where it stopped and
// several batch processes (the shards of a job array, on several hosts) can share one folder.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "legi/scenario/scenario.h"

namespace legi::batch {

struct BatchOptions {
  std::vector<std::string> inputs;  // scenario files or folders
  // scenarios already read (a sweep's variants), run before those of `inputs`; `run` reads each
  // trial's scenario from its `file`
  std::vector<scenario::Scenario> scenarios;
  // called once every input is checked, just before the first file is written, with all the
  // scenarios (a sweep writes its variants there and points their `file` at them); an
  // InputError it throws is bad input as any other
  std::function<void(std::vector<scenario::Scenario>&)> before_writing;
  int trials = 0;                   // 0: each scenario's own
  int jobs = 1;
  std::string out = "results/batch";
  std::string baseline;             // results.json to compare with; "" for none
  int shard_index = 0, shard_count = 1;
  bool resume = false;
  // with resume: the scenarios or trial counts given may differ from the folder's batch.json;
  // the batch then runs both, and its reports keep every trial the folder holds
  bool add = false;
  std::string junit;                // JUnit XML path; "" for none
  std::string executable;           // the legipulate binary that runs one trial
  double trial_timeout_s = 600;     // second: a trial running longer is killed and an error
  bool bags = false;                // each trial writes a ROS 1 bag into its folder (trial.bag)
  // run no trial: summarise what `out` holds (the merge step of a job array); a trial nobody
  // published is listed in results.json's trials_missing and makes the exit code 1
  bool collect = false;
  // check everything as a run would, then return 0 without writing anything; also refuses an
  // `out` whose batch.json lists other scenarios or trial counts (a job array resumes blindly)
  bool validate_only = false;
  // with validate_only: then create `out` with its batch.json (and a sweep's variants), running
  // nothing: a job array's submission, so that `status` reads the folder before its first task
  bool prepare = false;
  // run the trials only: no results.json, trials.csv (nor a sweep's sweep.json), exit code 0
  // unless stopped (the tasks of a job array: the merge step writes the folder's report)
  bool no_report = false;
  // seconds without a heartbeat after which another host's claim on a trial is taken over
  // (shared_folder.h)
  double stale_after_s = 120;
  std::string kind = "batch";       // what DIR/batch.json says made the folder: batch or sweep
};

// The scenarios of a batch (its inputs after `scenarios`), read and checked; names unique.
// Throws legi::InputError.
std::vector<scenario::Scenario> ReadBatchScenarios(const BatchOptions& options);

// Wilson score interval (95%) of k successes in n trials.
std::pair<double, double> Wilson95(int successes, int trials);

// The regression gate against a baseline's counts (docs/ci.md): a one-sided exact binomial
// test of k successes in n trials against the rate p0 = min(kb / nb, kBaselineRateCap) of the
// baseline's kb in nb; below the baseline when P(K <= k | n, p0) <= kBaselineAlpha. The cap keeps
// a perfect baseline from failing a batch on one miss; alpha bounds a scenario's false alarm
// at its baseline's rate.
inline constexpr double kBaselineRateCap = 0.97;
inline constexpr double kBaselineAlpha = 0.01;
struct BaselineTest {
  double p0 = 0;       // the rate tested against
  double p_value = 1;  // P(K <= k | n, p0)
  bool below = false;  // p_value <= kBaselineAlpha
};
BaselineTest TestAgainstBaseline(int k, int n, int kb, int nb);

// P(K <= k) for K ~ Binomial(n, p), exact (log-space terms; n up to a few thousand).
double BinomialLowerTail(int k, int n, double p);

// "K/N" -> (K, N). Throws legi::InputError naming the option.
std::pair<int, int> ParseShard(const std::string& text);

// Runs the batch and writes DIR/results.json and DIR/trials.csv. Returns the exit code:
// 0 when every scenario meets its expectation (and the baseline), 1 otherwise. A scenario is
// below the baseline by TestAgainstBaseline on the two batches' counts.
// Throws legi::InputError for bad input, before anything is written.
int RunBatch(const BatchOptions& options);

// Merges the trial records of batch folders (shards run apart, for example one per machine
// of a job array) into out/results.json and out/trials.csv; a trial found in two folders must
// be the same record (wall times aside). Returns the exit code as RunBatch does. Throws
// legi::InputError for a missing or unreadable folder, before anything is written.
int Merge(const std::vector<std::string>& inputs, const std::string& out,
          const std::string& baseline, const std::string& junit);

// Summarises trial records (aggregated per scenario) into a results.json document.
nlohmann::json Summarise(const std::vector<scenario::Scenario>& scenarios,
                         const std::vector<nlohmann::json>& records);

// Writes text to path atomically (write a temporary file beside it, then rename).
void WriteFileAtomic(const std::string& path, const std::string& text);

// The environment block of results.json.
nlohmann::json Environment();

}  // namespace legi::batch
