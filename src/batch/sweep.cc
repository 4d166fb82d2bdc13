// A sweep (sweep.h): its variants (made by sweep_variants.cc) run as one batch, and the summary
// of their outcomes, sweep.json.
#include "legi/batch/sweep.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "internal.h"
#include "legi/batch/batch.h"
#include "legi/batch/sweep_stats.h"
#include "legi/common/error.h"

namespace legi::batch {
namespace fs = std::filesystem;
using internal::ReadText;
using nlohmann::json;

namespace {

json ValueJson(const SweepValue& v) { return v.numeric ? json(v.number) : json(v.text); }

std::string Shown(const std::optional<double>& v) {
  if (!v) return "unbounded";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", *v);
  return buf;
}

json Optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// the keys varied, with their values
json KeysJson(const std::vector<SweepAxis>& axes) {
  json keys = json::array();
  for (const auto& a : axes) {
    json values = json::array();
    for (const auto& v : a.values) values.push_back(ValueJson(v));
    keys.push_back({{"key", a.key}, {"values", values}, {"numeric", a.Numeric()}});
  }
  return keys;
}

// a variant's trials that ended with an outcome of the physics, and the overload aborts in them
struct Counts {
  int decided = 0, overloads = 0;
};

// a variant's values and counts, from its scenario's entry in results.json
json VariantJson(const Variant& v, const std::vector<SweepAxis>& axes, const json& results,
                 Counts* counts) {
  json sc;
  if (results.contains("scenarios")) {
    for (const auto& s : results["scenarios"]) {
      if (s.value("name", "") == v.name) sc = s;
    }
  }
  json outcomes = sc.value("outcomes", json::object());
  int trials = sc.value("trials", 0), successes = sc.value("successes", 0);
  int errors = outcomes.value("error", 0), overloads = outcomes.value("overload_abort", 0);
  int decided = trials - errors;  // trials that ended with an outcome of the physics
  *counts = {decided, overloads};
  json values = json::object();
  for (size_t a = 0; a < axes.size(); ++a) values[axes[a].key] = ValueJson(v.values[a]);
  auto [lo, hi] = Wilson95(successes, trials);
  auto [olo, ohi] = Wilson95(overloads, decided);
  return {{"name", v.name}, {"file", v.file}, {"values", values}, {"trials", trials},
          {"outcomes", outcomes}, {"expected_outcome", scenario::OutcomeName(v.scenario.expect.outcome)},
          {"successes", successes},
          {"success_rate", trials ? json(static_cast<double>(successes) / trials) : json(nullptr)},
          {"wilson95", {lo, hi}}, {"errors", errors}, {"overload_aborts", overloads},
          {"overload_abort_rate",
           decided ? json(static_cast<double>(overloads) / decided) : json(nullptr)},
          {"overload_abort_wilson95", {olo, ohi}}};
}

// the fit of the rate of overload_abort against `key`, over the variants `names` (the other
// keys' values: `given`)
json FitJson(const LogisticFit& f, const std::string& key, const json& given,
             const std::vector<std::string>& names) {
  json fit = {{"key", key}, {"given", given}, {"variants", names},
              {"variants_used", f.points}, {"trials", f.trials}, {"events", f.events},
              {"method", "Firth penalised maximum likelihood, logit(rate) = intercept + "
                         "slope * " + key},
              {"separation", SeparationName(f.separation)},
              {"separated", f.separation == Separation::kComplete}};
  fit["coefficients"] = f.fitted ? json{{"intercept", f.intercept}, {"slope", f.slope}}
                                 : json(nullptr);
  fit["converged"] = f.converged;
  fit["x50"] = Optional(f.x50);
  fit["x50_ci95"] = f.ci_method.empty() ? json(nullptr)
                                        : json{Optional(f.ci_lo), Optional(f.ci_hi)};
  fit["x50_ci_method"] = f.ci_method.empty() ? json(nullptr) : json(f.ci_method);
  fit["x50_profile_ci95"] = f.ci_method.empty()
                                ? json(nullptr)
                                : json{Optional(f.profile_lo), Optional(f.profile_hi)};
  fit["x50_bracket"] = f.bracket_lo ? json{*f.bracket_lo, *f.bracket_hi} : json(nullptr);
  if (f.x50_extrapolated) fit["x50_extrapolated"] = *f.x50_extrapolated;
  fit["reason"] = f.reason.empty() ? json(nullptr) : json(f.reason);
  return fit;
}

// per combination of the other keys' values: the rate of overload_abort against numeric key
// a, appended to fits
void AddFits(size_t a, const std::vector<SweepAxis>& axes, const std::vector<Variant>& variants,
             const std::vector<Counts>& counts, json* fits) {
  std::vector<std::string> order;                    // combinations, as first met
  std::map<std::string, std::vector<size_t>> group;  // combination -> variants
  for (size_t i = 0; i < variants.size(); ++i) {
    std::string given;
    for (size_t b = 0; b < axes.size(); ++b) {
      if (b != a) given += axes[b].key + "=" + variants[i].values[b].text + "\n";
    }
    if (!group.count(given)) order.push_back(given);
    group[given].push_back(i);
  }
  for (const auto& g : order) {
    std::vector<BinomialPoint> points;
    json given = json::object();
    std::vector<std::string> names;
    for (size_t i : group[g]) {
      points.push_back({variants[i].values[a].number, counts[i].decided, counts[i].overloads});
      names.push_back(variants[i].name);
    }
    for (size_t b = 0; b < axes.size(); ++b) {
      if (b != a) given[axes[b].key] = ValueJson(variants[group[g][0]].values[b]);
    }
    fits->push_back(FitJson(FirthLogistic(points), axes[a].key, given, names));
  }
}

// a new sweep's folder holds no earlier sweep; a resumed one's variants are the ones this
// sweep makes
void CheckSweepFolder(const SweepOptions& o, const std::vector<Variant>& variants) {
  const std::string variants_dir = o.out + "/variants";
  if (!o.resume && !o.collect) {
    for (const char* earlier : {"variants", "trials", "sweep.json"}) {
      if (fs::exists(o.out + "/" + earlier)) {
        throw InputError(o.out, "--out", "holds an earlier sweep; pass --resume or another --out");
      }
    }
    return;
  }
  if (!fs::is_directory(variants_dir)) return;
  std::set<std::string> mine;
  for (const auto& v : variants) mine.insert(fs::path(v.file).filename().string());
  for (const auto& e : fs::directory_iterator(variants_dir)) {
    std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) continue;  // left by a killed write
    if (!mine.count(name)) {
      throw InputError(e.path().string(), "", "is not a variant of this sweep (another base "
                                              "scenario or other --vary values?)");
    }
  }
  for (const auto& v : variants) {
    if (fs::exists(v.file) && ReadText(v.file) != v.text) {
      throw InputError(v.file, "", "differs from the variant this sweep makes (another base "
                                   "scenario or other --vary values?)");
    }
  }
}

// the batch of the variants; their files are written (and their scenarios read from there)
// when the batch is about to write
BatchOptions VariantsBatch(const SweepOptions& o, std::vector<Variant>* variants) {
  BatchOptions b;
  for (const auto& v : *variants) b.scenarios.push_back(v.scenario);
  b.trials = o.trials;
  b.jobs = o.jobs;
  b.out = o.out;
  b.resume = o.resume;
  b.shard_index = o.shard_index;
  b.shard_count = o.shard_count;
  b.executable = o.executable;
  b.trial_timeout_s = o.trial_timeout_s;
  b.collect = o.collect;
  b.validate_only = o.validate_only;
  b.prepare = o.prepare;
  b.no_report = o.no_report;
  b.kind = "sweep";
  b.before_writing = [variants](std::vector<scenario::Scenario>& scenarios) {
    for (size_t i = 0; i < variants->size(); ++i) {
      Variant& v = (*variants)[i];
      if (!fs::exists(v.file)) WriteFileAtomic(v.file, v.text);
      scenarios[i].file = v.file;  // `run` reads the variant's file
      v.scenario.file = v.file;
    }
  };
  return b;
}

// a fit's line on stderr: its x50 and interval, or why it has none
void PrintFit(const json& f) {
  std::string given;
  for (const auto& kv : f["given"].items()) {
    given += (given.empty() ? " (" : ", ") + kv.key() + "=" +
             (kv.value().is_string() ? kv.value().get<std::string>() : kv.value().dump());
  }
  if (!given.empty()) given += ")";
  std::string line;
  if (f["x50"].is_null()) {
    line = "no x50: " + f.value("reason", std::string());
  } else {
    auto end = [&](int i) {
      const json& v = f["x50_ci95"][i];
      return Shown(v.is_null() ? std::nullopt : std::optional<double>(v.get<double>()));
    };
    line = "x50 " + Shown(f["x50"].get<double>()) + " [" + end(0) + ", " + end(1) + "]" +
           (f["separated"].get<bool>() ? " (separated)" : "");
  }
  std::fprintf(stderr, "overload_abort against %s%s: %s\n", f["key"].get<std::string>().c_str(),
               given.c_str(), line.c_str());
}

}  // namespace

json SummariseSweep(const std::string& base_file, const std::string& base_name,
                    const std::vector<SweepAxis>& axes, const std::vector<Variant>& variants,
                    const json& results) {
  json j;
  j["version"] = 1;
  j["base"] = {{"file", base_file}, {"name", base_name}};
  j["outcome_fitted"] = "overload_abort";
  j["keys"] = KeysJson(axes);
  std::vector<Counts> counts(variants.size());
  j["variants"] = json::array();
  for (size_t i = 0; i < variants.size(); ++i) {
    j["variants"].push_back(VariantJson(variants[i], axes, results, &counts[i]));
  }
  j["fits"] = json::array();
  for (size_t a = 0; a < axes.size(); ++a) {
    if (axes[a].Numeric()) AddFits(a, axes, variants, counts, &j["fits"]);
  }
  return j;
}

int RunSweep(const SweepOptions& o) {
  // everything is read and checked before anything is written
  std::vector<SweepAxis> axes;
  for (const auto& v : o.vary) axes.push_back(ParseVary(v));
  std::vector<Variant> variants = MakeVariants(o.scenario, axes, o.out + "/variants", o.expect);
  CheckSweepFolder(o, variants);
  int code = RunBatch(VariantsBatch(o, &variants));
  // checked only, a task of a job array (no report), or stopped by a signal
  if (o.validate_only || o.no_report || code > 1) return code;

  json results;
  {
    std::ifstream in(o.out + "/results.json");
    results = json::parse(in);
  }
  json sweep = SummariseSweep(o.scenario, scenario::LoadScenario(o.scenario).name, axes,
                              variants, results);
  if (o.shard_count > 1) {
    sweep["shard"] = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
  }
  WriteFileAtomic(o.out + "/sweep.json", sweep.dump(2) + "\n");
  for (const auto& f : sweep["fits"]) PrintFit(f);
  std::fprintf(stderr, "wrote %s/sweep.json\n", o.out.c_str());
  return code;
}

}  // namespace legi::batch
