// The optimiser's plan, its folder and a generation's batch (history.h).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "history.h"
#include "legi/batch/batch.h"
#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/scenario/behaviour_spec.h"
#include "legi/scenario/scenario.h"

namespace legi::optimize {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string GenerationDir(const Plan& plan, int g) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/gen_%03d", g);
  return plan.o.out + buf;
}

std::string CandidateName(int c, const std::string& scenario) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "c%02d_", c);
  return buf + scenario;
}

void CheckOptions(const OptimizeOptions& o) {
  if (o.algorithm != "cmaes" && o.algorithm != "xnes") {
    throw InputError("--algorithm", "", "'" + o.algorithm + "' is not cmaes or xnes");
  }
  const int min_population = o.algorithm == "cmaes" ? 5 : 4;  // pagmo's own minimum
  if (o.population < min_population) {
    throw InputError("--population", "", o.algorithm + " needs at least " +
                                             std::to_string(min_population) + " candidates");
  }
  if (o.generations < 1) throw InputError("--generations", "", "must be at least 1");
  if (o.trials < 1) throw InputError("--trials", "", "must be at least 1");
  if (o.jobs < 1) throw InputError("--jobs", "", "must be at least 1");
  if (!(o.sigma0 > 0 && o.sigma0 <= 1)) throw InputError("--sigma", "", "must be in (0, 1]");
}

// the scenario reader and the behaviours file's reader on every training variant at x
void CheckVariants(const Plan& plan, const std::vector<double>& x, const std::string& where) {
  const auto entries = ModelEntries(plan.behaviours_file, plan.o.behaviour, plan.params,
                                    Values(plan.params, x));
  for (const Training& t : plan.training) {
    const std::string file = t.file + " (with --vary at " + where + ")";
    scenario::Scenario s = scenario::ParseScenario(
        VariantText(t.text, t.file, CandidateName(0, t.name), plan.o.behaviour, entries), file);
    scenario::LoadBehaviours(plan.behaviours_file, s.model);
  }
}

}  // namespace

Plan MakePlan(const OptimizeOptions& o) {
  CheckOptions(o);
  Plan plan;
  plan.o = o;
  plan.behaviours_file = ProjectPath("models/behaviours.yaml");
  plan.params = ParseParameters(plan.behaviours_file, o.behaviour, o.vary);
  for (const std::string& f : scenario::ScenarioFiles(o.scenarios)) {
    scenario::Scenario s = scenario::LoadScenario(f);
    plan.training.push_back({fs::absolute(f).lexically_normal().string(), s.name, ReadText(f)});
  }
  for (const Parameter& p : plan.params) {
    plan.base_x.push_back(std::clamp((p.base - p.lo) / (p.hi - p.lo), 0.0, 1.0));
  }
  const size_t n = plan.params.size();
  CheckVariants(plan, std::vector<double>(n, 0.0), "LO");
  CheckVariants(plan, std::vector<double>(n, 1.0), "HI");
  CheckVariants(plan, plan.base_x, "the behaviour's own values");
  json vary = json::array(), files = json::array();
  for (const Parameter& p : plan.params) {
    vary.push_back({{"key", p.key}, {"lo", p.lo}, {"hi", p.hi}, {"base", p.base}});
  }
  for (const Training& t : plan.training) files.push_back(t.file);
  plan.options = {{"version", 1}, {"behaviour", o.behaviour}, {"vary", vary},
                  {"training", files}, {"population", o.population}, {"trials", o.trials},
                  {"seed", o.seed}, {"algorithm", o.algorithm}, {"sigma0", o.sigma0},
                  {"fitness", {{"effort_penalty", kEffortPenalty}, {"peak_scale", kPeakScale},
                               {"ruled_out", kRuledOut}}}};
  return plan;
}

void PrepareFolder(const Plan& plan) {
  const std::string path = plan.o.out + "/optimize.json";
  if (fs::exists(path)) {
    if (!plan.o.resume) {
      throw InputError(plan.o.out, "--out", "holds an optimisation; pass --resume or another --out");
    }
    json was;
    try {
      was = json::parse(ReadText(path));
    } catch (const json::exception& e) {
      throw InputError(path, "", std::string("not JSON: ") + e.what());
    }
    const json diff = json::diff(was, plan.options);
    if (!diff.empty()) {
      throw InputError(path, diff[0].value("path", ""),
                       "the folder was made with other options; give them again or another --out");
    }
    return;
  }
  fs::create_directories(plan.o.out);
  batch::WriteFileAtomic(path, plan.options.dump(2) + "\n");
}

std::vector<double> EvaluateGeneration(const Plan& plan, int g,
                                       const std::vector<std::vector<double>>& xs,
                                       History* history) {
  const auto start = std::chrono::steady_clock::now();
  const std::string dir = GenerationDir(plan, g);
  // the candidates, written before their trials (a resumed run must draw the same)
  json cands = json::array();
  for (size_t c = 0; c < xs.size(); ++c) {
    cands.push_back({{"index", c}, {"x", xs[c]}, {"values", Values(plan.params, xs[c])}});
  }
  const std::string listed = json({{"generation", g}, {"candidates", cands}}).dump(2) + "\n";
  const std::string list_file = dir + "/candidates.json";
  if (fs::exists(list_file) && ReadText(list_file) != listed) {
    throw InputError(list_file, "", "differs from the candidates this run draws (another seed, "
                                    "options or build?)");
  }
  fs::create_directories(dir + "/scenarios");
  if (!fs::exists(list_file)) batch::WriteFileAtomic(list_file, listed);
  // every candidate on every training scenario: one batch
  batch::BatchOptions b;
  for (size_t c = 0; c < xs.size(); ++c) {
    const auto entries = ModelEntries(plan.behaviours_file, plan.o.behaviour, plan.params,
                                      Values(plan.params, xs[c]));
    for (const Training& t : plan.training) {
      const std::string name = CandidateName(static_cast<int>(c), t.name);
      const std::string file = dir + "/scenarios/" + name + ".yaml";
      const std::string text = VariantText(t.text, t.file, name, plan.o.behaviour, entries);
      if (!fs::exists(file)) batch::WriteFileAtomic(file, text);
      b.scenarios.push_back(scenario::ParseScenario(text, file));
    }
  }
  b.trials = plan.o.trials;
  b.jobs = plan.o.jobs;
  b.out = dir + "/batch";
  b.resume = true;
  b.executable = plan.o.executable;
  b.trial_timeout_s = plan.o.trial_timeout_s;
  const int code = batch::RunBatch(b);
  // a batch stopped by a signal (128 + it): its trials are given back, to run on --resume
  if (code >= 128) throw Stopped{code};
  // each candidate's records, its fitness
  const json results = json::parse(ReadText(b.out + "/results.json"));
  std::vector<std::vector<json>> records(xs.size());
  for (const json& r : results["trials"]) {
    const std::string name = r.value("scenario", "");
    const size_t c = std::stoul(name.substr(1, name.find('_') - 1));
    if (c < xs.size()) records[c].push_back(r);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<double> f;
  for (size_t c = 0; c < xs.size(); ++c) {
    json score;
    f.push_back(Fitness(records[c], &score));
    history->Add(g, static_cast<int>(c), xs[c], score);
  }
  history->EndGeneration(g, wall, results.value("trials_run", 0));
  history->Write();
  return f;
}

}  // namespace legi::optimize
