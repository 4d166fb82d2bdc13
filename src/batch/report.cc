// The batch's report: results.json (the summary and the environment), trials.csv, the JUnit
// report, the expectations, the baseline's test and the safety line.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "legi/batch/batch.h"
#include "legi/common/error.h"
#include "legi/common/paths.h"
#include "legi/experiment/record_fields.h"
#include "legi/experiment/trial.h"
#include "internal.h"

namespace legi::batch {
namespace fs = std::filesystem;
using nlohmann::json;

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
    // safety failures, counted on their own: a success rate never averages them away
    int shutdowns = 0, falls = 0;
    for (const auto& r : records) {
      if (r.value("scenario", "") != s.name) continue;
      if (r.value("shutdown", false)) ++shutdowns;
      if (r.value("robot_fell", false)) ++falls;
    }
    out["scenarios"].push_back({{"name", s.name}, {"file", s.file}, {"trials", n},
                                {"protective_shutdowns", shutdowns}, {"falls", falls},
                                {"successes", k},
                                {"success_rate", n ? static_cast<double>(k) / n : 0.0},
                                {"wilson95", {lo, hi}},
                                {"expected_outcome", scenario::OutcomeName(s.expect.outcome)},
                                {"min_success_rate", s.expect.min_success_rate},
                                {"judged", s.expect.judged},
                                {"outcomes", outcomes},
                                {"first_attempt_successes", first},
                                {"first_attempt_success_rate",
                                 n ? static_cast<double>(first) / n : 0.0}});
  }
  out["trials"] = records;
  return out;
}

namespace internal {
namespace {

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

}  // namespace

namespace {

// a sweep's variant, not judged against an expectation: a failure only for trials in error
std::string UnjudgedFailure(const json& sc) {
  const int errors = sc["outcomes"].value("error", 0);
  return errors > 0 ? std::to_string(errors) + " trial(s) ended in error" : "";
}

// a judged scenario's failure: its rate below min_success_rate, or (with a baseline) below the
// baseline by the exact test of docs/ci.md, whose figures go into sc["baseline_test"]; "" when
// it passed
std::string JudgedFailure(json& sc, const json& baseline) {
  std::string why;
  if (sc["success_rate"].get<double>() < sc["min_success_rate"].get<double>()) {
    why = "success rate below " + Num(sc["min_success_rate"]);
  }
  if (baseline.is_null()) return why;
  for (const auto& b : baseline["scenarios"]) {
    if (b.value("name", "") != sc["name"].get<std::string>()) continue;
    const BaselineTest t =
        TestAgainstBaseline(sc["successes"].get<int>(), sc["trials"].get<int>(),
                            b["successes"].get<int>(), b["trials"].get<int>());
    sc["baseline_test"] = {{"baseline_successes", b["successes"]},
                           {"baseline_trials", b["trials"]},
                           {"p0", t.p0},
                           {"p_value", t.p_value},
                           {"alpha", kBaselineAlpha}};
    if (t.below) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "below the baseline (%d/%d against %d/%d: P = %.4f at rate %.2f, at most "
                    "%.2f allowed)",
                    sc["successes"].get<int>(), sc["trials"].get<int>(),
                    b["successes"].get<int>(), b["trials"].get<int>(), t.p_value, t.p0,
                    kBaselineAlpha);
      why += std::string(why.empty() ? "" : "; ") + text;
    }
  }
  return why;
}

// the summary's line of a scenario, on stderr: its rate against its expectation, or (not
// judged) its outcome counts
void PrintScenario(const json& sc, int name_width, const std::string& why) {
  const std::string fail = why.empty() ? "" : "  FAIL: " + why;
  if (!sc.value("judged", true)) {
    std::string counts;
    for (const auto& [outcome, n] : sc["outcomes"].items()) {
      counts += (counts.empty() ? "" : ", ") + outcome + " " + std::to_string(n.get<int>());
    }
    std::fprintf(stderr, "%-*s %3d trials: %s%s\n", name_width,
                 sc["name"].get<std::string>().c_str(), sc["trials"].get<int>(), counts.c_str(),
                 fail.c_str());
    return;
  }
  std::fprintf(stderr, "%-*s %3d/%-3d success %.2f [%.2f, %.2f] expected %s%s\n", name_width,
               sc["name"].get<std::string>().c_str(), sc["successes"].get<int>(),
               sc["trials"].get<int>(), sc["success_rate"].get<double>(),
               sc["wilson95"][0].get<double>(), sc["wilson95"][1].get<double>(),
               sc["expected_outcome"].get<std::string>().c_str(), fail.c_str());
}

// safety: a protective shutdown or a fall in any trial fails the batch, whatever the
// scenarios' min_success_rate. Sets results["safety"], prints the safety line and returns the
// scenarios that were unsafe ("" when none).
std::string Safety(json* results) {
  int shutdowns = 0, falls = 0;
  std::string unsafe;
  for (const auto& sc : (*results)["scenarios"]) {
    const int sd = sc.value("protective_shutdowns", 0), f = sc.value("falls", 0);
    shutdowns += sd;
    falls += f;
    if (sd || f) {
      unsafe += (unsafe.empty() ? "" : ", ") + sc["name"].get<std::string>() + " (" +
                std::to_string(sd) + " shutdown, " + std::to_string(f) + " fell)";
    }
  }
  (*results)["safety"] = {{"protective_shutdowns", shutdowns}, {"falls", falls}};
  std::fprintf(stderr, "safety: %d trial(s) with a protective shutdown, %d fell%s%s\n", shutdowns,
               falls, unsafe.empty() ? "" : "  FAIL: ", unsafe.c_str());
  return unsafe;
}

// trials.csv: one row per trial
// the manipulating leg's (both front legs' for "both") largest effort over the trial, "" when
// no leg manipulated
std::string ManipulatingLegPeak(const json& r) {
  if (!r.contains("peak_abs_effort") || !r["peak_abs_effort"].is_object() || !r.contains("leg") ||
      !r["leg"].is_string() || r["leg"].get<std::string>().empty()) {
    return "";
  }
  const std::string leg = r["leg"].get<std::string>();
  double m = 0;
  for (const auto& [joint, value] : r["peak_abs_effort"].items()) {
    const std::string of = joint.substr(0, 2);
    if ((leg == "both" ? (of == "AL" || of == "AR") : of == leg) && value.is_number()) {
      m = std::max(m, value.get<double>());
    }
  }
  return Num(json(m));
}

std::string TrialsCsv(const std::vector<json>& records) {
  // the record's fields that trials.csv holds (their declarations say which, in which order),
  // then the manipulating leg's peak
  const std::vector<std::string> columns = experiment::TrialsCsvColumns();
  std::ostringstream csv;
  for (const std::string& c : columns) csv << c << ",";
  csv << "manipulating_leg_peak_effort\n";
  for (const auto& r : records) {
    for (const std::string& c : columns) {
      if (r.contains(c) && r[c].is_string()) {
        csv << Csv(r[c].get<std::string>());
      } else if (r.contains(c) && !r[c].is_null()) {
        csv << Num(r[c]);
      }
      csv << ",";
    }
    csv << ManipulatingLegPeak(r) << "\n";
  }
  return csv.str();
}

// JUnit: a test case per scenario, and one for safety
std::string Junit(const json& results, const std::string& unsafe) {
  std::ostringstream x;
  int failures = 0;
  for (const auto& sc : results["scenarios"]) failures += sc["passed"].get<bool>() ? 0 : 1;
  if (!unsafe.empty()) ++failures;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"legipulate\" tests=\""
    << results["scenarios"].size() + 1 << "\" failures=\"" << failures << "\">\n";
  // safety across every scenario: protective shutdowns and falls
  x << "  <testcase classname=\"legipulate\" name=\"safety\">\n";
  if (!unsafe.empty()) {
    x << "    <failure message=\"protective shutdown or fall: " << XmlEscape(unsafe)
      << "\"></failure>\n";
  }
  x << "  </testcase>\n";
  for (const auto& sc : results["scenarios"]) {
    x << "  <testcase classname=\"legipulate\" name=\"" << XmlEscape(sc["name"]) << "\">\n";
    if (!sc["passed"].get<bool>()) {
      x << "    <failure message=\"" << XmlEscape(sc["failure"]) << "\">outcomes "
        << XmlEscape(sc["outcomes"].dump()) << "</failure>\n";
    }
    x << "  </testcase>\n";
  }
  x << "</testsuite>\n";
  return x.str();
}

}  // namespace

int FinishBatch(const std::vector<scenario::Scenario>& scenarios, std::vector<json> records,
                const json& baseline, const std::string& out, const std::string& junit,
                double wall_time_s, int resumed, const std::vector<std::string>& missing) {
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
  results["trials_missing"] = missing;
  double trial_wall = 0;
  for (const auto& r : records) trial_wall += r.value("wall_time_s", 0.0);
  results["trial_wall_time_s"] = trial_wall;
  // the build that summarised the records; each record carries its own, with its files' hashes
  results["provenance"] = experiment::BuildProvenance();
  int name_width = 24;  // the summary's first column: the longest scenario name
  for (const auto& s : scenarios) name_width = std::max(name_width, static_cast<int>(s.name.size()));

  int code = 0;
  for (auto& sc : results["scenarios"]) {
    const std::string why =
        sc.value("judged", true) ? JudgedFailure(sc, baseline) : UnjudgedFailure(sc);
    sc["passed"] = why.empty();
    if (!why.empty()) {
      sc["failure"] = why;
      code = 1;
    }
    PrintScenario(sc, name_width, why);
  }
  const std::string unsafe = Safety(&results);
  if (!unsafe.empty()) code = 1;
  WriteFileAtomic(out + "/results.json", results.dump(2) + "\n");
  WriteFileAtomic(out + "/trials.csv", TrialsCsv(records));
  if (!junit.empty()) WriteFileAtomic(junit, Junit(results, unsafe));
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
  // the gate tests counts: each scenario needs its successes and trials
  for (size_t i = 0; i < baseline["scenarios"].size(); ++i) {
    const json& sc = baseline["scenarios"][i];
    const std::string key = "scenarios[" + std::to_string(i) + "]";
    if (!sc.is_object() || !sc.contains("name") || !sc["name"].is_string()) {
      throw InputError(path, key + ".name", "missing or not a string");
    }
    for (const char* field : {"successes", "trials"}) {
      if (!sc.contains(field) || !sc[field].is_number_integer() || sc[field].get<int>() < 0) {
        throw InputError(path, key + "." + field, "missing or not a count");
      }
    }
    if (sc["successes"].get<int>() > sc["trials"].get<int>()) {
      throw InputError(path, key + ".successes", "more than its trials");
    }
  }
  return baseline;
}

}  // namespace internal
}  // namespace legi::batch
