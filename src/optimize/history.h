// The optimiser's pieces between the command and pagmo (optimize.cc): the checked plan, the
// folder, a generation's batch, the history and the best candidate's files.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "legi/optimize/optimize.h"

namespace legi::optimize {

// A training scenario: its file and text as read.
struct Training {
  std::string file, name, text;
};

struct Plan {
  OptimizeOptions o;
  std::string behaviours_file;  // models/behaviours.yaml
  std::vector<Parameter> params;
  std::vector<Training> training;
  std::vector<double> base_x;   // the behaviour's own values on [0, 1] (clamped into the ranges)
  nlohmann::json options;       // DIR/optimize.json
};

// The parameters' values (their units, rounded as the scenario gets them) at x in [0, 1]^n.
std::vector<double> Values(const std::vector<Parameter>& params, const std::vector<double>& x);

// Every option, key, range and training scenario checked, and the scenario reader run on the
// variants at each range's ends. Throws legi::InputError before anything is written.
Plan MakePlan(const OptimizeOptions& o);

// DIR/optimize.json written, or with resume checked against the plan. Throws legi::InputError.
void PrepareFolder(const Plan& plan);

class History {
 public:
  explicit History(const Plan& plan);
  void Add(int generation, int index, const std::vector<double>& x, const nlohmann::json& score);
  // the generation's wall time and the trials it ran (none when all were read back, resumed) go
  // to DIR/timing.json (history.json stays the same with any --jobs)
  void EndGeneration(int generation, double wall_s, int trials_run);
  double BestFitness() const { return best_fitness_; }
  const nlohmann::json& Best() const { return best_; }
  void Write() const;  // DIR/history.json

 private:
  const Plan& plan_;
  nlohmann::json doc_;
  nlohmann::json best_;
  nlohmann::json timing_;
  double best_fitness_ = -1e300;
};

// A generation's batch stopped by SIGTERM, SIGINT or SIGHUP: RunOptimize exits with its code.
struct Stopped {
  int code;
};

// Generation g's candidates run as one batch in DIR/gen_NNN/batch (resumed when it is there);
// their fitness, in the order of xs, added to the history. Throws Stopped.
std::vector<double> EvaluateGeneration(const Plan& plan, int generation,
                                       const std::vector<std::vector<double>>& xs,
                                       History* history);

// DIR/best.yaml and DIR/best_model.yaml from the history's best candidate.
void WriteBest(const Plan& plan, const History& history);

}  // namespace legi::optimize
