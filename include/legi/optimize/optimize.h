// `legipulate optimize`: a behaviour's figures found by CMA-ES (pagmo2) on a benchmark's training
// scenarios, each generation one batch through the batch runner (docs/benchmark.md).
//
// DIR/optimize.json   the options the folder was made with (--resume checks them)
// DIR/gen_NNN/        generation NNN: candidates.json (the candidates' values, written before
//                     their trials), scenarios/ (each training scenario with each candidate's
//                     values under `model:`), batch/ (a batch folder: resumed as `batch` resumes)
// DIR/history.json    every candidate's values and scores, generation by generation
// DIR/best.yaml       models/behaviours.yaml with the behaviour set to the best candidate's values
//                     (`run --behaviours DIR/best.yaml`); DIR/best_model.yaml: the same figures as
//                     a scenario's `model:` block
// Generation 0 is the behaviour as it is (its values clamped into the ranges): the reference, and
// CMA-ES's starting mean.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace legi::optimize {

// A varied figure of the behaviour: `--vary KEY=LO:HI`.
struct Parameter {
  std::string key;                 // as given: points.final.offset[0]
  std::string model_key;           // behaviours.<B>.points.final.offset (a scenario's model: key)
  int index = -1;                  // the list entry, or -1 for a single value
  double lo = 0, hi = 0;           // the range searched
  bool integer = false;            // a whole number in the file (key_point): rounded
  double base = 0;                 // the behaviour's own value
};

// The parameters of `--vary` arguments, checked against the behaviours file's `behaviour`: a key
// it does not have, a list without its [i], an entry out of range, a key given twice, a range
// that is not LO:HI with LO < HI. Throws legi::InputError naming --vary and the key.
std::vector<Parameter> ParseParameters(const std::string& behaviours_file,
                                       const std::string& behaviour,
                                       const std::vector<std::string>& vary);

// A candidate's figures as a scenario's model: entries (key -> YAML text), from values in the
// parameters' own units (rounded: 6 significant digits, integers whole).
std::vector<std::pair<std::string, std::string>> ModelEntries(
    const std::string& behaviours_file, const std::string& behaviour,
    const std::vector<Parameter>& params, const std::vector<double>& values);

// A training scenario's text with `behaviour` run and the model entries set, named `name`.
// Throws legi::InputError naming `file` when its own `model:` sets one of the entries.
std::string VariantText(const std::string& text, const std::string& file, const std::string& name,
                        const std::string& behaviour,
                        const std::vector<std::pair<std::string, std::string>>& entries);

struct OptimizeOptions {
  std::string behaviour;
  std::string scenarios;             // the training scenarios: a folder or a file
  std::vector<std::string> vary;     // KEY=LO:HI
  int generations = 10;
  int population = 8;
  int trials = 1;                    // trials of each training scenario per candidate
  int jobs = 1;
  std::string out = "results/optimize";
  bool resume = false;
  uint64_t seed = 1;
  std::string algorithm = "cmaes";   // cmaes | xnes (pagmo2)
  double sigma0 = 0.3;               // the first step, a fraction of each range
  std::string executable;            // the legipulate binary that runs one trial
  double trial_timeout_s = 600;
};

// The fitness of a candidate's trial records (docs/benchmark.md): the clear rate less
// kEffortPenalty * mean peak / kPeakScale; kRuledOut when any trial shut a servo down, fell or
// ended in error. Fills `score` with its parts.
inline constexpr double kEffortPenalty = 0.1;
inline constexpr double kPeakScale = 3200;  // the paper's overload threshold (effort counts)
inline constexpr double kRuledOut = -1;
double Fitness(const std::vector<nlohmann::json>& records, nlohmann::json* score);

// Runs (or with resume goes on with) the optimisation. Returns 0, or 128 + the signal when a
// SIGTERM, SIGINT or SIGHUP stopped it (its trials given back, to run on --resume). Throws legi::InputError for bad
// input, before anything is written.
int RunOptimize(const OptimizeOptions& options);

}  // namespace legi::optimize
