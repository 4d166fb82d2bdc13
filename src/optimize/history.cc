// The optimiser's history and the best candidate's files (history.h).
#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "history.h"
#include "legi/batch/batch.h"

namespace legi::optimize {

using nlohmann::json;

History::History(const Plan& plan) : plan_(plan) {
  doc_ = plan.options;
  doc_["generations"] = json::array();
  timing_ = {{"jobs", plan.o.jobs}, {"generations", json::array()}};
}

void History::Add(int generation, int index, const std::vector<double>& x, const json& score) {
  json values = json::object();
  const std::vector<double> v = Values(plan_.params, x);
  for (size_t i = 0; i < v.size(); ++i) values[plan_.params[i].key] = v[i];
  json c = {{"generation", generation}, {"index", index}, {"values", values}, {"x", x}};
  c.update(score);
  if (static_cast<int>(doc_["generations"].size()) <= generation) {
    doc_["generations"].push_back({{"generation", generation}, {"candidates", json::array()}});
  }
  doc_["generations"][generation]["candidates"].push_back(c);
  // the best: the highest fitness, the first found of equals
  const double f = score["fitness"].get<double>();
  if (f > best_fitness_) {
    best_fitness_ = f;
    best_ = c;
  }
}

void History::EndGeneration(int generation, double wall_s, int trials_run) {
  json& g = doc_["generations"][generation];
  double best = -1e300, mean = 0;
  for (const json& c : g["candidates"]) {
    best = std::max(best, c["fitness"].get<double>());
    mean += c["fitness"].get<double>();
  }
  g["best_fitness"] = best;
  g["mean_fitness"] = mean / static_cast<double>(g["candidates"].size());
  g["best_so_far"] = best_fitness_;
  timing_["generations"].push_back({{"generation", generation}, {"wall_s", wall_s},
                                    {"trials_run", trials_run},
                                    {"trials", g["candidates"].size() * plan_.training.size() *
                                                   static_cast<size_t>(plan_.o.trials)}});
}

void History::Write() const {
  json doc = doc_;
  doc["best"] = best_;
  batch::WriteFileAtomic(plan_.o.out + "/history.json", doc.dump(2) + "\n");
  batch::WriteFileAtomic(plan_.o.out + "/timing.json", timing_.dump(2) + "\n");
}

void WriteBest(const Plan& plan, const History& history) {
  const json& best = history.Best();
  std::vector<double> x = best["x"].get<std::vector<double>>();
  const auto entries = ModelEntries(plan.behaviours_file, plan.o.behaviour, plan.params,
                                    Values(plan.params, x));
  // the behaviours file with the behaviour's figures set
  YAML::Node root = YAML::LoadFile(plan.behaviours_file);
  YAML::Node b = root["behaviours"][plan.o.behaviour];
  std::string model = "model:\n";
  for (const auto& [key, text] : entries) {
    const std::string path = key.substr(("behaviours." + plan.o.behaviour + ".").size());
    YAML::Node node = b;
    for (size_t a = 0, e; a <= path.size(); a = e + 1) {
      e = std::min(path.find('.', a), path.size());
      if (e == path.size()) {
        node[path.substr(a)] = YAML::Load(text);
      } else {
        node.reset(node[path.substr(a, e - a)]);
      }
    }
    model += "  " + key + ": " + text + "\n";
  }
  char head[256];
  std::snprintf(head, sizeof head,
                "# %s as found by legipulate optimize (generation %d, candidate %d, fitness "
                "%.4f, clear rate %.3f); %s/history.json has every candidate\n",
                plan.o.behaviour.c_str(), best["generation"].get<int>(), best["index"].get<int>(),
                best["fitness"].get<double>(), best["clear_rate"].get<double>(),
                plan.o.out.c_str());
  YAML::Emitter e;
  e << root;
  batch::WriteFileAtomic(plan.o.out + "/best.yaml", head + std::string(e.c_str()) + "\n");
  batch::WriteFileAtomic(plan.o.out + "/best_model.yaml", head + model);
}

}  // namespace legi::optimize
