// The optimiser's candidates: --vary keys checked against the behaviours file, a candidate's values
// as a scenario's model: entries and training variants, and a candidate's fitness (optimize.h).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "legi/common/error.h"
#include "history.h"
#include "legi/optimize/optimize.h"

namespace legi::optimize {

namespace {

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(*v);
}

bool IsNumberNode(const YAML::Node& n, double* v) {
  return n && n.IsScalar() && ParseNumber(n.Scalar(), v);
}

// a value as the scenario's model: entry writes it
std::string Text(double v, bool integer) {
  char buf[64];
  if (integer) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(std::llround(v)));
  } else {
    std::snprintf(buf, sizeof buf, "%.6g", v == 0 ? 0.0 : v);  // no -0
  }
  return buf;
}

// "LO:HI" -> lo, hi
void ParseRange(const std::string& key, const std::string& range, Parameter* p) {
  const size_t colon = range.find(':');
  if (colon == std::string::npos || !ParseNumber(range.substr(0, colon), &p->lo) ||
      !ParseNumber(range.substr(colon + 1), &p->hi)) {
    throw InputError("--vary", key, "bad range '" + range + "': expected LO:HI, two numbers");
  }
  if (!(p->lo < p->hi)) throw InputError("--vary", key, "bad range '" + range + "': LO must be below HI");
}

// the behaviour's node in the behaviours file, or an error naming the known ones
YAML::Node BehaviourNode(const YAML::Node& root, const std::string& file,
                         const std::string& behaviour) {
  YAML::Node all = root["behaviours"];
  if (!all || !all.IsMap()) throw InputError(file, "behaviours", "missing");
  if (!all[behaviour]) {
    std::string known;
    for (const auto& kv : all) known += (known.empty() ? "" : ", ") + kv.first.Scalar();
    throw InputError("optimize", "behaviour",
                     "'" + behaviour + "' is not in " + file + " (known: " + known + ")");
  }
  return all[behaviour];
}

// the parameter at a dotted key (its last part may end in [i]) in the behaviour
void Locate(YAML::Node node, const std::string& key, Parameter* p) {
  std::string path = key;
  const size_t bracket = key.find('[');
  if (bracket != std::string::npos) {
    const std::string inside = key.substr(bracket + 1, key.size() - bracket - 2);
    double i = 0;
    if (key.back() != ']' || !ParseNumber(inside, &i) || i < 0 || i != std::floor(i)) {
      throw InputError("--vary", key, "bad index: write KEY[i], i a whole number");
    }
    p->index = static_cast<int>(i);
    path = key.substr(0, bracket);
  }
  std::string walked;
  for (size_t a = 0, b; a <= path.size(); a = b + 1) {
    b = std::min(path.find('.', a), path.size());
    const std::string part = path.substr(a, b - a);
    walked += (walked.empty() ? "" : ".") + part;
    if (part.empty() || !node.IsMap() || !node[part]) {
      throw InputError("--vary", key, "the behaviour has no '" + walked + "'");
    }
    node.reset(node[part]);
  }
  p->model_key += "." + path;
  if (node.IsSequence()) {
    if (p->index < 0) throw InputError("--vary", key, "holds a list: vary one entry, KEY[i]");
    if (p->index >= static_cast<int>(node.size())) {
      throw InputError("--vary", key, "index out of range: the list has " +
                                          std::to_string(node.size()) + " entries");
    }
    node.reset(node[p->index]);
  } else if (p->index >= 0) {
    throw InputError("--vary", key, "not a list: leave out the [i]");
  }
  if (!IsNumberNode(node, &p->base)) throw InputError("--vary", key, "not a number in the behaviour");
  const std::string& t = node.Scalar();
  p->integer = t.find_first_of(".eE") == std::string::npos;
}

}  // namespace

std::vector<double> Values(const std::vector<Parameter>& params, const std::vector<double>& x) {
  std::vector<double> v;
  for (size_t i = 0; i < params.size(); ++i) {
    const Parameter& p = params[i];
    const double u = std::clamp(x[i], 0.0, 1.0);
    v.push_back(std::strtod(Text(p.lo + u * (p.hi - p.lo), p.integer).c_str(), nullptr));
  }
  return v;
}

std::vector<Parameter> ParseParameters(const std::string& behaviours_file,
                                       const std::string& behaviour,
                                       const std::vector<std::string>& vary) {
  if (vary.empty()) throw InputError("--vary", "", "give at least one KEY=LO:HI");
  YAML::Node root;
  try {
    root = YAML::LoadFile(behaviours_file);
  } catch (const YAML::Exception& e) {
    throw InputError(behaviours_file, "", "not readable YAML: " + e.msg);
  }
  YAML::Node b = BehaviourNode(root, behaviours_file, behaviour);
  std::vector<Parameter> out;
  std::set<std::string> seen;
  for (const std::string& arg : vary) {
    const size_t eq = arg.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--vary", arg, "expected KEY=LO:HI");
    Parameter p;
    p.key = arg.substr(0, eq);
    p.model_key = "behaviours." + behaviour;
    ParseRange(p.key, arg.substr(eq + 1), &p);
    Locate(b, p.key, &p);
    if (!seen.insert(p.model_key + "[" + std::to_string(p.index) + "]").second) {
      throw InputError("--vary", p.key, "given twice");
    }
    out.push_back(p);
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> ModelEntries(
    const std::string& behaviours_file, const std::string& behaviour,
    const std::vector<Parameter>& params, const std::vector<double>& values) {
  YAML::Node b = BehaviourNode(YAML::LoadFile(behaviours_file), behaviours_file, behaviour);
  std::vector<std::pair<std::string, std::string>> out;
  for (size_t i = 0; i < params.size(); ++i) {
    const Parameter& p = params[i];
    auto same = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == p.model_key; });
    if (p.index < 0) {
      out.emplace_back(p.model_key, Text(values[i], p.integer));
      continue;
    }
    // a list entry: the list as the file has it with the entries varied set
    std::vector<std::string> list;
    if (same != out.end()) {
      YAML::Node now = YAML::Load(same->second);
      for (const auto& e : now) list.push_back(e.Scalar());
    } else {
      YAML::Node node = b;
      const std::string path = p.model_key.substr(("behaviours." + behaviour + ".").size());
      for (size_t a = 0, e; a <= path.size(); a = e + 1) {
        e = std::min(path.find('.', a), path.size());
        node.reset(node[path.substr(a, e - a)]);
      }
      for (const auto& e : node) list.push_back(e.Scalar());
    }
    list[p.index] = Text(values[i], p.integer);
    std::string text = "[";
    for (size_t k = 0; k < list.size(); ++k) text += (k ? ", " : "") + list[k];
    text += "]";
    if (same != out.end()) {
      same->second = text;
    } else {
      out.emplace_back(p.model_key, text);
    }
  }
  return out;
}

std::string VariantText(const std::string& text, const std::string& file, const std::string& name,
                        const std::string& behaviour,
                        const std::vector<std::pair<std::string, std::string>>& entries) {
  YAML::Node root = YAML::Load(text);
  root["name"] = name;
  root["behaviour"] = behaviour;
  YAML::Node model = root["model"];
  if (!model) model = YAML::Node(YAML::NodeType::Map);
  for (const auto& [key, value] : entries) {
    if (model[key]) throw InputError(file, "model." + key, "set by the scenario and by --vary");
    model[key] = YAML::Load(value);
  }
  root["model"] = model;
  YAML::Emitter e;
  e << root;
  return std::string(e.c_str()) + "\n";
}

double Fitness(const std::vector<nlohmann::json>& records, nlohmann::json* score) {
  int cleared = 0, unsafe = 0, errors = 0, moved = 0;
  double peak_sum = 0;
  for (const auto& r : records) {
    const std::string outcome = r.value("outcome", "error");
    cleared += outcome == "cleared";
    errors += outcome == "error";
    unsafe += r.value("shutdown", false) || r.value("robot_fell", false) || outcome == "shutdown" ||
              outcome == "fell";
    // the manipulating leg's peak (trials.csv's manipulating_leg_peak_effort)
    const std::string leg = r.contains("leg") && r["leg"].is_string() ? r["leg"].get<std::string>() : "";
    if (leg.empty() || !r.contains("peak_abs_effort")) continue;
    double m = 0;
    for (const auto& [joint, value] : r["peak_abs_effort"].items()) {
      const std::string of = joint.substr(0, 2);
      if ((leg == "both" ? (of == "AL" || of == "AR") : of == leg) && value.is_number()) {
        m = std::max(m, value.get<double>());
      }
    }
    peak_sum += m;
    ++moved;
  }
  const int n = static_cast<int>(records.size());
  const double rate = n ? static_cast<double>(cleared) / n : 0;
  const double mean_peak = moved ? peak_sum / moved : 0;
  const bool ruled_out = unsafe > 0 || errors > 0 || n == 0;
  const double f = ruled_out ? kRuledOut : rate - kEffortPenalty * mean_peak / kPeakScale;
  *score = {{"fitness", f}, {"clear_rate", rate}, {"cleared", cleared}, {"trials", n},
            {"mean_peak_effort", mean_peak}, {"unsafe", unsafe}, {"errors", errors},
            {"ruled_out", ruled_out}};
  return f;
}

}  // namespace legi::optimize
