// The visitors of the fields' declarations (fields.cc): the strict reader, the docs' table and
// the writer of a section as it ran (the records' effective scenario).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "legi/common/robot_layout.h"
#include "legi/scenario/fields.h"
#include "yaml_reader.h"

namespace legi::scenario {

// ---- reading ------------------------------------------------------------------------------

namespace {

std::string Joined(const std::string& path, const char* key) {
  return path.empty() ? std::string(key) : path + "." + key;
}

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// the keys a section declares
class KeyLister : public FieldVisitor {
 public:
  std::vector<std::string> keys;
  void Number(const char* key, double*, const NumberRule&, const FieldText&) override {
    keys.push_back(key);
  }
  void Word(const char* key, std::string*, const std::vector<std::string>&, bool, const char*,
            const FieldText&) override {
    keys.push_back(key);
  }
  void Integer(const char* key, long long*, long long, long long, const FieldText&) override {
    keys.push_back(key);
  }
  void Bool(const char* key, bool*, const FieldText&) override { keys.push_back(key); }
  void Range(const char* key, double*, double*, const FieldText&) override { keys.push_back(key); }
  void Numbers(const char* key, double*, int, const NumberRule&, const char*,
               const FieldText&) override {
    keys.push_back(key);
  }
  void Section(const char* key, const char*, const std::function<void(FieldVisitor&)>&) override {
    keys.push_back(key);
  }
  void Optional(const char* key, bool*, const char*,
                const std::function<void(FieldVisitor&)>&) override {
    keys.push_back(key);
  }
};

class Reader : public FieldVisitor {
 public:
  Reader(MapReader& r, std::string file, std::string path)
      : r_(r), file_(std::move(file)), path_(std::move(path)) {}

  void Number(const char* key, double* value, const NumberRule& rule,
              const FieldText& text) override {
    const std::string full = Joined(path_, key);
    if (!r_.Has(key)) {
      if (rule.required) r_.Fail(full, "missing (required)");
      return;
    }
    *value = Checked(full, Finite(r_, full, r_.Get<double>(key, "a number")), rule, text);
  }

  void Numbers(const char* key, double* values, int count, const NumberRule& rule,
               const char* names, const FieldText& text) override {
    const std::string full = Joined(path_, key);
    if (!r_.Has(key)) {
      if (rule.required) r_.Fail(full, "missing (required)");
      return;
    }
    const std::vector<double> v = legi::scenario::Numbers(r_, r_.Node(key), full);
    if (static_cast<int>(v.size()) != count) {
      r_.Fail(full, "expected " + std::string(names) + ", " + std::to_string(count) +
                        " numbers, got " + std::to_string(v.size()));
    }
    for (int i = 0; i < count; ++i) {
      values[i] = Checked(full + "[" + std::to_string(i) + "]", v[i], rule, text);
    }
  }

  void Word(const char* key, std::string* value, const std::vector<std::string>& allowed,
            bool required, const char*, const FieldText&) override {
    const std::string full = Joined(path_, key);
    if (!r_.Has(key)) {
      if (required) r_.Fail(full, "missing (required)");
      return;
    }
    const std::string word = r_.Get<std::string>(key, "a string");
    // no list: any word, checked where it is used (a behaviour's name, against its file)
    *value = allowed.empty() ? word : OneOf(r_, full, word, allowed);
  }

  void Integer(const char* key, long long* value, long long lo, long long hi,
               const FieldText&) override {
    if (!r_.Has(key)) return;
    const std::string full = Joined(path_, key);
    const long long x = r_.Get<long long>(key, "an integer");
    if (x < lo) r_.Fail(full, "must be at least " + std::to_string(lo) + ", got " + std::to_string(x));
    if (x > hi) r_.Fail(full, "must be at most " + std::to_string(hi) + ", got " + std::to_string(x));
    *value = x;
  }

  void Bool(const char* key, bool* value, const FieldText&) override {
    if (r_.Has(key)) *value = r_.Get<bool>(key, "true or false");
  }

  void Range(const char* key, double* lo, double* hi, const FieldText&) override {
    if (!r_.Has(key)) return;
    const std::string full = Joined(path_, key);
    const std::vector<double> v = legi::scenario::Numbers(r_, r_.Node(key), full);
    if (v.size() != 2) r_.Fail(full, "expected [min, max]");
    if (!(v[0] < v[1])) r_.Fail(full, "min must be below max");
    *lo = v[0];
    *hi = v[1];
  }

  void Section(const char* key, const char*,
               const std::function<void(FieldVisitor&)>& visit) override {
    if (r_.Has(key)) ReadFields(r_.Node(key), file_, Joined(path_, key), visit);
  }

  void Optional(const char* key, bool* present, const char*,
                const std::function<void(FieldVisitor&)>& visit) override {
    if (!r_.Has(key)) return;
    *present = true;
    ReadFields(r_.Node(key), file_, Joined(path_, key), visit);
  }

 private:
  // x (in the file's unit) against the rule; the struct's value
  double Checked(const std::string& full, double x, const NumberRule& rule,
                 const FieldText& text) const {
    const std::string unit = std::string(" (") + text.unit + ")";
    if (rule.lo_open ? !(x > rule.lo) : !(x >= rule.lo)) {
      if (rule.lo == 0) {
        r_.Fail(full, (rule.lo_open ? "must be positive, got " : "must not be negative, got ") +
                          std::to_string(x));
      }
      r_.Fail(full, (rule.lo_open ? "must be above " : "must be at least ") + Num(rule.lo) + unit);
    }
    if (rule.hi_open ? !(x < rule.hi) : !(x <= rule.hi)) {
      r_.Fail(full, (rule.hi_open ? "must be below " : "must be at most ") + Num(rule.hi) + unit);
    }
    return x * rule.scale;
  }

  MapReader& r_;
  std::string file_, path_;
};

// ---- the docs' table --------------------------------------------------------------------

std::string Allowed(const NumberRule& rule) {
  std::string lo, hi;
  if (std::isfinite(rule.lo)) lo = (rule.lo_open ? "> " : ">= ") + Num(rule.lo);
  if (std::isfinite(rule.hi)) hi = (rule.hi_open ? "< " : "<= ") + Num(rule.hi);
  std::string out = lo.empty() ? hi : hi.empty() ? lo : lo + ", " + hi;
  if (!rule.also.empty()) out += (out.empty() ? "" : ", ") + rule.also;
  return out.empty() ? "any finite number" : out;
}

class TableWriter : public FieldVisitor {
 public:
  std::ostringstream rows;

  void Number(const char* key, double* value, const NumberRule& rule,
              const FieldText& text) override {
    const std::string def = rule.required ? "required" : Num(*value / rule.scale);
    Row(key, text.unit, def, Allowed(rule), text.what);
  }
  void Word(const char* key, std::string* value, const std::vector<std::string>& allowed,
            bool required, const char* allowed_text, const FieldText& text) override {
    std::string list = allowed_text;
    if (list.empty()) {
      for (const auto& a : allowed) list += (list.empty() ? "`" : ", `") + a + "`";
    }
    Row(key, text.unit, required ? "required" : "`" + *value + "`", list, text.what);
  }
  void Integer(const char* key, long long* value, long long lo, long long hi,
               const FieldText& text) override {
    std::string allowed = ">= " + std::to_string(lo);
    if (hi < 1000000000) allowed += ", <= " + std::to_string(hi);
    Row(key, text.unit, std::to_string(*value), allowed, text.what);
  }
  void Bool(const char* key, bool* value, const FieldText& text) override {
    Row(key, text.unit, *value ? "true" : "false", "true, false", text.what);
  }
  void Range(const char* key, double* lo, double* hi, const FieldText& text) override {
    Row(key, text.unit, "[" + Num(*lo) + ", " + Num(*hi) + "]", "min < max", text.what);
  }
  void Numbers(const char* key, double* values, int count, const NumberRule& rule,
               const char* names, const FieldText& text) override {
    std::string def = "[";
    for (int i = 0; i < count; ++i) def += (i ? ", " : "") + Num(values[i] / rule.scale);
    const std::string each = Allowed(rule);
    Row(key, std::string(names) + " " + text.unit, rule.required ? "required" : def + "]",
        each == "any finite number" ? "finite" : "each " + each, text.what);
  }
  void Section(const char* key, const char* what,
               const std::function<void(FieldVisitor&)>& visit) override {
    if (inline_sections_) {
      TableWriter inner(prefix_ + key + ".", true);
      visit(inner);
      rows << inner.rows.str();
      return;
    }
    Row(key, "mapping", "see below", "see below", what);
  }
  void Optional(const char* key, bool*, const char* what,
                const std::function<void(FieldVisitor&)>& visit) override {
    // its fields' defaults are a default struct's, whatever `present` says
    Section(key, what, visit);
  }
  // a section's fields as dotted rows of this table, not a table of their own
  TableWriter(std::string prefix, bool inline_sections)
      : prefix_(std::move(prefix)), inline_sections_(inline_sections) {}

 private:
  void Row(const char* key, const std::string& unit, const std::string& def,
           const std::string& allowed, const std::string& what) {
    rows << "| `" << prefix_ << key << "` | " << unit << " | " << def << " | " << allowed << " | "
         << what << " |\n";
  }
  std::string prefix_;
  bool inline_sections_ = false;
};

// ---- the section as it ran --------------------------------------------------------------

// a number in the file's unit, to 12 significant digits: 0.36 m is written 360 (mm), not
// 359.99999999999994, and reads back to the same double
double InFileUnit(double value, double scale) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", value / scale);
  return std::strtod(text, nullptr);
}

class JsonWriter : public FieldVisitor {
 public:
  nlohmann::json out = nlohmann::json::object();

  void Number(const char* key, double* value, const NumberRule& rule, const FieldText&) override {
    out[key] = InFileUnit(*value, rule.scale);
  }
  void Word(const char* key, std::string* value, const std::vector<std::string>&, bool,
            const char*, const FieldText&) override {
    out[key] = *value;
  }
  void Integer(const char* key, long long* value, long long, long long, const FieldText&) override {
    out[key] = *value;
  }
  void Bool(const char* key, bool* value, const FieldText&) override { out[key] = *value; }
  void Range(const char* key, double* lo, double* hi, const FieldText&) override {
    out[key] = {InFileUnit(*lo, 1), InFileUnit(*hi, 1)};
  }
  void Numbers(const char* key, double* values, int count, const NumberRule& rule, const char*,
               const FieldText&) override {
    nlohmann::json list = nlohmann::json::array();
    for (int i = 0; i < count; ++i) list.push_back(InFileUnit(values[i], rule.scale));
    out[key] = list;
  }
  void Section(const char* key, const char*,
               const std::function<void(FieldVisitor&)>& visit) override {
    JsonWriter inner;
    visit(inner);
    out[key] = inner.out;
  }
  void Optional(const char* key, bool* present, const char* what,
                const std::function<void(FieldVisitor&)>& visit) override {
    if (*present) Section(key, what, visit);
  }
};

nlohmann::json Written(const std::function<void(FieldVisitor&)>& visit) {
  JsonWriter w;
  visit(w);
  return w.out;
}

// a `model:` value (YAML flow text) as JSON: a number, a boolean, a string or a list of them
nlohmann::json YamlValueJson(const YAML::Node& n) {
  if (n.IsSequence()) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& item : n) list.push_back(YamlValueJson(item));
    return list;
  }
  const std::string text = n.Scalar();
  double number = 0;
  bool flag = false;
  if (YAML::convert<double>::decode(n, number) && std::isfinite(number)) return number;
  if (YAML::convert<bool>::decode(n, flag)) return flag;
  return text;
}

nlohmann::json ObjectJson(const Object& o) {
  nlohmann::json size = nlohmann::json::array();
  for (double v : o.size_m) size.push_back(InFileUnit(v, kMm));
  return {{"name", o.name},
          {"shape", ShapeName(o.shape)},
          {"size_mm", size},
          {"fixed", o.fixed},
          {"mass_kg", o.mass_kg},
          {"position_mm", {InFileUnit(o.x_m, kMm), InFileUnit(o.y_m, kMm)}},
          {"yaw_deg", InFileUnit(o.yaw_rad, kDeg)},
          {"lying", o.lying}};
}

}  // namespace

void ReadFields(const YAML::Node& node, const std::string& file, const std::string& path,
                const std::function<void(FieldVisitor&)>& visit) {
  KeyLister keys;
  visit(keys);
  MapReader r(node, file, path, keys.keys);
  Reader reader(r, file, path);
  visit(reader);
  r.Finish();
}

std::string FieldTable(const std::function<void(FieldVisitor&)>& visit,
                       const std::string& prefix, bool inline_sections) {
  TableWriter t(prefix, inline_sections);
  visit(t);
  return "| key | type, unit | default | allowed | what it does |\n|---|---|---|---|---|\n" +
         t.rows.str();
}

nlohmann::json EffectiveScenario(const Scenario& scenario) {
  Scenario s = scenario;  // the visitors take the fields by pointer
  nlohmann::json j = {{"name", s.name},
                      {"description", s.description},
                      {"seed", s.seed},
                      {"trials", s.trials},
                      {"surface", s.surface}};
  j["robot"] = Written([&](FieldVisitor& v) { VisitRobot(s, v); });
  j["objects"] = nlohmann::json::array();
  for (const Object& o : s.objects) j["objects"].push_back(ObjectJson(o));
  j["randomize"] = Written([&](FieldVisitor& v) { VisitRandomize(s.randomize, v); });
  j["behaviour"] = s.behaviour;
  j["leg"] = LegChoiceName(s.leg);
  j["attempts"] = s.attempts;
  nlohmann::json threshold = nlohmann::json::object();
  for (int k = 0; k < kJointsPerLeg; ++k) threshold[kJointTypeNames[k]] = s.overload_threshold[k];
  j["overload_threshold"] = threshold;
  j["camera"] = Written([&](FieldVisitor& v) { VisitCamera(s.camera, v); });
  j["perception"] = Written([&](FieldVisitor& v) { VisitPerception(s.perception, v); });
  j["faults"] = Written([&](FieldVisitor& v) { VisitFaults(s.faults, v); });
  if (s.walk.enabled) j["walk"] = Written([&](FieldVisitor& v) { VisitWalk(s.walk, v); });
  nlohmann::json model = nlohmann::json::object();
  for (const auto& [key, text] : s.model.values) model[key] = YamlValueJson(YAML::Load(text));
  j["model"] = model;
  j["expect"] = Written([&](FieldVisitor& v) { VisitExpect(s.expect, v); });
  return j;
}

}  // namespace legi::scenario
