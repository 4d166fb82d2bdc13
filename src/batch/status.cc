#include "legi/batch/status.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "legi/batch/shared_folder.h"
#include "legi/common/error.h"
#include "internal.h"

namespace legi::batch {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kRateWindowS = 600;  // the rate is over the trials published this recently

double Now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double MTime(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return 0;
  return st.st_mtim.tv_sec + st.st_mtim.tv_nsec * 1e-9;
}

// the trials with a claim in a scenario's folder (".K.claim.G"), from one listing
std::set<int> Claimed(const std::string& scenario_dir) {
  std::set<int> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(scenario_dir, ec)) {
    const std::string name = e.path().filename().string();
    const size_t at = name.find(".claim.");
    if (name.size() < 2 || name[0] != '.' || at == std::string::npos) continue;
    try {
      out.insert(std::stoi(name.substr(1, at - 1)));
    } catch (const std::exception&) {
    }
  }
  return out;
}

std::string Duration(double s) {
  char buf[64];
  if (s < 90) {
    std::snprintf(buf, sizeof(buf), "%.0f s", s);
  } else if (s < 5400) {
    std::snprintf(buf, sizeof(buf), "%.0f min", s / 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f h", s / 3600);
  }
  return buf;
}

std::string Outcomes(const json& o) {
  std::string text;
  for (const auto& [k, v] : o.items()) text += (text.empty() ? "" : " ") + k + ":" + v.dump();
  return text.empty() ? "-" : text;
}

// the folder's totals from its scenarios' entries (trials, done, running, outcomes), with no
// rate yet
void AddTotals(json* status) {
  int all = 0, done = 0, running = 0;
  std::map<std::string, int> outcomes;
  for (const auto& sc : (*status)["scenarios"]) {
    all += sc["trials"].get<int>();
    done += sc["done"].get<int>();
    running += sc["running"].get<int>();
    for (const auto& [k, v] : sc["outcomes"].items()) outcomes[k] += v.get<int>();
  }
  (*status)["trials"] = all;
  (*status)["done"] = done;
  (*status)["running"] = running;
  (*status)["outcomes"] = outcomes;
  (*status)["trials_per_minute"] = nullptr;
  (*status)["eta_s"] = nullptr;
}

// the status of a folder with a report and no batch.json (merge's output): every trial in it
// is done; those its merge found missing are still to go
json ReportStatus(const json& results) {
  json status = {{"kind", "merge"}, {"scenarios", json::array()}};
  std::map<std::string, int> missing;
  for (const auto& m : results.value("trials_missing", json::array())) {
    if (!m.is_string()) continue;
    const std::string text = m.get<std::string>();
    missing[text.substr(0, text.rfind(" #"))]++;
  }
  for (const auto& sc : results["scenarios"]) {
    const std::string name = sc.value("name", "");
    const int done = sc.value("trials", 0);
    status["scenarios"].push_back({{"name", name}, {"trials", done + missing[name]},
                                   {"done", done}, {"running", 0},
                                   {"outcomes", sc.value("outcomes", json::object())}});
  }
  AddTotals(&status);
  return status;
}

// does a shard list ("K/N", ...) run trial k? (none: every trial)
bool InShards(const json& shards, int k) {
  if (!shards.is_array() || shards.empty()) return true;
  for (const auto& s : shards) {
    const std::string t = s.is_string() ? s.get<std::string>() : "";
    const size_t slash = t.find('/');
    if (slash == std::string::npos) continue;
    try {
      const int index = std::stoi(t.substr(0, slash)), count = std::stoi(t.substr(slash + 1));
      if (count > 0 && k % count == index) return true;
    } catch (const std::exception&) {
    }
  }
  return false;
}

}  // namespace

namespace internal {

json ParseListing(std::istream& in, const std::string& path) {
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path, "", std::string("not JSON: ") + e.what());
  }
  if (!j.contains("scenarios") || !j["scenarios"].is_array()) {
    throw InputError(path, "scenarios", "missing or not a list");
  }
  return j;
}

}  // namespace internal

json BatchStatus(const std::string& dir) {
  const std::string manifest_path = dir + "/batch.json";
  std::ifstream in(manifest_path);
  if (!in) {
    std::ifstream report(dir + "/results.json");
    if (report) return ReportStatus(internal::ParseListing(report, dir + "/results.json"));
    throw InputError(manifest_path, "", "no such file, nor a results.json (not a folder that "
                                        "batch, sweep, merge or slurm wrote)");
  }
  json manifest = internal::ParseListing(in, manifest_path);
  const double now = Now();
  std::vector<double> published_at;  // the recent ones
  json status = {{"kind", manifest.value("kind", "batch")}, {"scenarios", json::array()}};
  const json shards = manifest.value("shards", json());
  if (shards.is_array()) status["shards"] = shards;
  for (const auto& sc : manifest["scenarios"]) {
    const std::string name = sc.value("name", "");
    const int n = sc.value("trials", 0);
    const std::string scenario_dir = dir + "/trials/" + name;
    const std::set<int> claimed = Claimed(scenario_dir);
    int done = 0, running = 0, mine = 0;
    std::map<std::string, int> outcomes;
    for (int k = 0; k < n; ++k) {
      if (!InShards(shards, k)) continue;
      ++mine;
      TrialSlot slot(scenario_dir, k);
      json rec;
      if (slot.Published(&rec)) {
        ++done;
        outcomes[rec.value("outcome", "error")]++;
        const double t = MTime(slot.Final() + "/result.json");
        if (now - t < kRateWindowS) published_at.push_back(t);
      } else if (claimed.count(k) && !slot.LiveHolder().empty()) {
        ++running;
      }
    }
    status["scenarios"].push_back({{"name", name}, {"trials", mine}, {"done", done},
                                   {"running", running}, {"outcomes", outcomes}});
  }
  AddTotals(&status);
  if (published_at.size() >= 2) {
    // over the window from the first recent trial's end to now: k trials in that time
    const double first = *std::min_element(published_at.begin(), published_at.end());
    const double span = std::max(now - first, 1.0);
    const double per_s = (published_at.size() - 1) / span;
    status["trials_per_minute"] = 60 * per_s;
    if (status["running"].get<int>() > 0) {
      status["eta_s"] = (status["trials"].get<int>() - status["done"].get<int>()) / per_s;
    }
  }
  return status;
}

std::string StatusText(const std::string& dir, const json& status) {
  std::ostringstream os;
  int width = 8;
  for (const auto& sc : status["scenarios"]) {
    width = std::max(width, static_cast<int>(sc["name"].get<std::string>().size()));
  }
  char line[512];
  os << dir << ": " << status["kind"].get<std::string>() << " of "
     << status["scenarios"].size() << " scenarios";
  if (status.contains("shards")) {
    std::string shards;
    for (const auto& s : status["shards"]) shards += (shards.empty() ? "" : ", ") + s.get<std::string>();
    os << " (shards " << shards << " of its trials)";
  }
  os << "\n";
  std::snprintf(line, sizeof(line), "  %-*s %11s %8s  %s\n", width, "scenario", "done/total",
                "running", "outcomes");
  os << line;
  auto row = [&](const std::string& name, const json& j) {
    std::string frac = std::to_string(j["done"].get<int>()) + "/" +
                       std::to_string(j["trials"].get<int>());
    std::snprintf(line, sizeof(line), "  %-*s %11s %8d  %s\n", width, name.c_str(), frac.c_str(),
                  j["running"].get<int>(), Outcomes(j["outcomes"]).c_str());
    os << line;
  };
  for (const auto& sc : status["scenarios"]) row(sc["name"], sc);
  row("all", status);
  const int left = status["trials"].get<int>() - status["done"].get<int>();
  if (left == 0) {
    os << "every trial is done\n";
  } else if (status["trials_per_minute"].is_null()) {
    os << left << " trials to go; no rate yet (fewer than two trials published in the last "
       << Duration(kRateWindowS) << ")\n";
  } else {
    std::snprintf(line, sizeof(line), "%.1f trials/min over the last %s; ",
                  status["trials_per_minute"].get<double>(), Duration(kRateWindowS).c_str());
    os << line << left << " trials to go";
    if (status["eta_s"].is_null()) {
      os << ", none running now\n";
    } else {
      os << ", about " << Duration(status["eta_s"].get<double>()) << " left\n";
    }
  }
  return os.str();
}

}  // namespace legi::batch
