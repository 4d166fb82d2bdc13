// A sweep's variants: the --vary values parsed, and the base scenario with each combination of
// them set (sweep.h). Running them and the summary are in sweep.cc.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>

#include "internal.h"
#include "legi/batch/sweep.h"
#include "legi/common/did_you_mean.h"
#include "legi/common/error.h"

namespace legi::batch {

namespace internal {

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "no such file");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace internal

namespace {

using internal::ReadText;

constexpr size_t kMaxVariants = 10000;
constexpr size_t kMaxNameLength = 200;  // a variant's name is a file and folder name

std::string Trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream is(s);
  while (std::getline(is, part, sep)) out.push_back(part);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  if (s.empty()) out.emplace_back();
  return out;
}

bool IsNumber(const std::string& s, double* v) {
  static const std::regex kNumber(R"([+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?)");
  if (!std::regex_match(s, kNumber)) return false;
  *v = std::strtod(s.c_str(), nullptr);
  return std::isfinite(*v);
}

bool Integral(double v) { return std::abs(v) < 1e15 && v == std::floor(v); }

// a value on a range's grid as the scenario gets it: an integer when the grid is one, else 12
// significant digits (0.6, not 0.6000000000000001)
std::string GridText(double v, bool integers) {
  char buf[64];
  if (integers) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(std::llround(v)));
  } else {
    std::snprintf(buf, sizeof buf, "%.12g", v);
  }
  return buf;
}

SweepValue Number(const std::string& text) {
  SweepValue v;
  v.text = text;
  v.numeric = true;
  v.number = std::strtod(text.c_str(), nullptr);
  return v;
}

std::vector<SweepValue> ParseRange(const std::string& text, const std::string& key) {
  auto fail = [&](const std::string& what) {
    throw InputError("--vary", key, "bad range '" + text + "': " + what);
  };
  std::vector<std::string> parts = Split(text, ':');
  if (parts.size() != 3) fail("expected start:stop:step");
  double start = 0, stop = 0, step = 0;
  if (!IsNumber(Trim(parts[0]), &start) || !IsNumber(Trim(parts[1]), &stop) ||
      !IsNumber(Trim(parts[2]), &step)) {
    fail("start, stop and step must be numbers");
  }
  if (!(step > 0)) fail("the step must be positive");
  if (stop < start) fail("stop is below start: no values");
  // steps that fit, with stop itself when it falls on the grid to a billionth of a step (0.8 / 0.2
  // is 3.9999999999999996 in binary)
  double span = (stop - start) / step;
  if (span + 1 > kMaxVariants) fail("more than " + std::to_string(kMaxVariants) + " values");
  long long steps = static_cast<long long>(std::floor(span + 1e-9));
  bool integers = Integral(start) && Integral(step);
  std::vector<SweepValue> out;
  for (long long i = 0; i <= steps; ++i) {
    double v = start + static_cast<double>(i) * step;
    if (i == steps && std::abs(v - stop) <= 1e-9 * step) v = stop;
    out.push_back(Number(GridText(v, integers)));
  }
  return out;
}

std::string CanonicalKey(const std::string& key) {
  std::string out;
  for (const std::string& raw : Split(key, '.')) {
    std::string part = Trim(raw);
    if (part.empty()) throw InputError("--vary", key, "the key has an empty part (KEY is a.b.0.c)");
    if (std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      size_t nz = part.find_first_not_of('0');
      part = nz == std::string::npos ? "0" : part.substr(nz);  // an index: 00 is 0
    }
    out += (out.empty() ? "" : ".") + part;
  }
  return out;
}

// the node at a dotted key, set to a value; `file` and `key` name it in errors
void SetKey(YAML::Node node, const std::vector<std::string>& parts, size_t at,
            const std::string& file, const std::string& key, const std::string& value) {
  auto where = [&]() {
    std::string w;
    for (size_t i = 0; i < at; ++i) w += (w.empty() ? "" : ".") + parts[i];
    return w.empty() ? std::string("the top level") : w;
  };
  if (at == parts.size()) {
    if (node.IsMap() || node.IsSequence()) {
      throw InputError(file, key, std::string("holds a ") + (node.IsMap() ? "mapping" : "list") +
                                      ", not a single value (vary one of its entries)");
    }
    node = value;
    return;
  }
  const std::string& part = parts[at];
  // `model:` holds dotted keys into the model's files (docs/scenario.md#model): the rest of the
  // key is one of them, added when the scenario does not set it (the model file's reader
  // checks it when the variant runs)
  if (at == 0 && part == "model" && parts.size() > 1 && node.IsMap()) {
    std::string rest;
    for (size_t i = 1; i < parts.size(); ++i) rest += (rest.empty() ? "" : ".") + parts[i];
    if (!node["model"]) node["model"] = YAML::Node(YAML::NodeType::Map);
    YAML::Node model = node["model"];
    if (!model.IsMap()) throw InputError(file, key, "the scenario's model is not a mapping");
    model[rest] = value;
    return;
  }
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (kv.first.IsScalar() && kv.first.Scalar() == part) {
        SetKey(node[part], parts, at + 1, file, key, value);
        return;
      }
    }
    std::vector<std::string> keys;
    for (const auto& kv : node) {
      if (kv.first.IsScalar()) keys.push_back(kv.first.Scalar());
    }
    const std::string nearest = NearestName(part, keys);
    if (!nearest.empty()) {
      std::string meant = where() == "the top level" ? "" : where() + ".";
      throw InputError(file, key, "not in the scenario (did you mean " + meant + nearest + "?)");
    }
    throw InputError(file, key, "not in the scenario ('" + part + "' is not a key of " + where() +
                                    "; add it to the scenario to vary it)");
  }
  if (node.IsSequence()) {
    bool index = !part.empty() &&
                 std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!index) {
      throw InputError(file, key, where() + " is a list: expected an index, got '" + part + "'");
    }
    size_t i = part.size() > 9 ? node.size() : std::stoul(part);
    if (i >= node.size()) {
      throw InputError(file, key, "index " + part + " out of range (" + where() + " has " +
                                      std::to_string(node.size()) + " entr" +
                                      (node.size() == 1 ? "y" : "ies") + ")");
    }
    SetKey(node[i], parts, at + 1, file, key, value);
    return;
  }
  throw InputError(file, key, where() + " is a single value, it has no '" + part + "'");
}

YAML::Node LoadYaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, "line " + std::to_string(e.mark.line + 1), e.msg);
  }
}

// in a variant's name: letters, digits and . _ + - as they are, the rest as _
std::string NamePart(const std::string& s) {
  std::string out;
  for (char c : s) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '.' || c == '_' || c == '+' || c == '-';
    out += ok ? c : '_';
  }
  return out;
}

// the shortest tail of each key that tells it from the other keys, from its last word on
// (objects.0.position_mm.1 -> position_mm.1; objects.0.mass_kg and objects.1.mass_kg -> 0.mass_kg
// and 1.mass_kg)
std::vector<std::string> ShortKeys(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::string>> parts;
  std::vector<size_t> take;
  for (const auto& a : axes) {
    parts.push_back(Split(a.key, '.'));
    size_t n = 1;
    const auto& p = parts.back();
    while (n < p.size() && std::all_of(p[p.size() - n].begin(), p[p.size() - n].end(),
                                       [](char c) { return c >= '0' && c <= '9'; })) {
      ++n;
    }
    take.push_back(n);
  }
  auto tail = [&](size_t i) {
    std::string s;
    for (size_t j = parts[i].size() - take[i]; j < parts[i].size(); ++j) {
      s += (s.empty() ? "" : ".") + parts[i][j];
    }
    return s;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < axes.size(); ++i) {
      for (size_t j = 0; j < axes.size(); ++j) {
        if (i != j && tail(i) == tail(j) && take[i] < parts[i].size()) {
          ++take[i];
          changed = true;
        }
      }
    }
  }
  std::vector<std::string> out;
  for (size_t i = 0; i < axes.size(); ++i) out.push_back(tail(i));
  return out;
}

std::string Assignments(const std::vector<SweepAxis>& axes, const std::vector<SweepValue>& values) {
  std::string s;
  for (size_t a = 0; a < axes.size(); ++a) {
    s += (s.empty() ? "" : ", ") + axes[a].key + "=" + values[a].text;
  }
  return s;
}

}  // namespace

bool SweepAxis::Numeric() const {
  return !values.empty() &&
         std::all_of(values.begin(), values.end(), [](const SweepValue& v) { return v.numeric; });
}

std::vector<SweepValue> ParseSweepValues(const std::string& text, const std::string& key) {
  std::string t = Trim(text);
  if (t.empty()) throw InputError("--vary", key, "no values (expected a,b,c or start:stop:step)");
  std::vector<SweepValue> out;
  if (t.find(',') == std::string::npos && t.find(':') != std::string::npos) {
    out = ParseRange(t, key);
  } else {
    for (const std::string& raw : Split(t, ',')) {
      std::string item = Trim(raw);
      if (item.empty()) throw InputError("--vary", key, "an empty value in '" + t + "'");
      if (item.find(':') != std::string::npos) {
        throw InputError("--vary", key, "'" + item + "': a range (start:stop:step) cannot be "
                                        "part of a list");
      }
      double v = 0;
      if (IsNumber(item, &v)) {
        out.push_back(Number(item));
      } else {
        SweepValue s;
        s.text = item;
        out.push_back(s);
      }
    }
    if (out.size() > kMaxVariants) {
      throw InputError("--vary", key, "more than " + std::to_string(kMaxVariants) + " values");
    }
  }
  for (size_t i = 0; i < out.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      bool same = out[i].numeric && out[j].numeric ? out[i].number == out[j].number
                                                   : out[i].text == out[j].text;
      if (same) throw InputError("--vary", key, "the value " + out[i].text + " is given twice");
    }
  }
  return out;
}

SweepAxis ParseVary(const std::string& arg) {
  size_t eq = arg.find('=');
  if (eq == std::string::npos || Trim(arg.substr(0, eq)).empty()) {
    throw InputError("--vary", "", "expected KEY=VALUES, got '" + arg + "'");
  }
  SweepAxis axis;
  axis.key = CanonicalKey(Trim(arg.substr(0, eq)));
  if (axis.key == "name") {
    throw InputError("--vary", "name", "the variants' names are made by the sweep");
  }
  axis.values = ParseSweepValues(arg.substr(eq + 1), axis.key);
  return axis;
}

std::string SetScenarioKey(const std::string& yaml_text, const std::string& file,
                           const std::string& key, const std::string& value) {
  YAML::Node root = LoadYaml(yaml_text, file);
  SetKey(root, Split(key, '.'), 0, file, key, value);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::vector<Variant> MakeVariants(const std::string& base_file,
                                  const std::vector<SweepAxis>& axes,
                                  const std::string& variants_dir, const std::string& expect) {
  if (axes.empty()) throw InputError("--vary", "", "give at least one --vary KEY=VALUES");
  // the sweep's own, OUTCOME[:MIN_RATE], as the variants' `expect`: the scenario parser checks
  // both by the expect section's declared rules, naming --expect in its message
  YAML::Node expectation;
  if (!expect.empty()) {
    const size_t colon = expect.find(':');
    expectation["outcome"] = expect.substr(0, colon);
    if (colon != std::string::npos) expectation["min_success_rate"] = expect.substr(colon + 1);
  }
  scenario::Scenario base = scenario::LoadScenario(base_file);  // the base itself is valid
  const std::string text = ReadText(base_file);
  const YAML::Node root = LoadYaml(text, base_file);
  size_t count = 1;
  for (size_t a = 0; a < axes.size(); ++a) {
    for (size_t b = 0; b < a; ++b) {
      if (axes[a].key == axes[b].key) throw InputError("--vary", axes[a].key, "given twice");
    }
    // the key is there (with any value: the values are checked below, by the parser)
    SetKey(YAML::Clone(root), Split(axes[a].key, '.'), 0, base_file, axes[a].key, "0");
    count *= axes[a].values.size();
    if (count > kMaxVariants) {
      throw InputError("--vary", "", "more than " + std::to_string(kMaxVariants) + " variants");
    }
  }
  const std::vector<std::string> short_keys = ShortKeys(axes);

  std::vector<Variant> out;
  std::set<std::string> names;
  std::vector<size_t> at(axes.size(), 0);  // an odometer over the values, the last axis fastest
  for (size_t n = 0; n < count; ++n) {
    Variant v;
    for (size_t a = 0; a < axes.size(); ++a) v.values.push_back(axes[a].values[at[a]]);
    v.name = base.name;
    for (size_t a = 0; a < axes.size(); ++a) {
      v.name += "__" + NamePart(short_keys[a]) + "=" + NamePart(v.values[a].text);
    }
    if (v.name.size() > kMaxNameLength) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "__variant%05zu", n);
      v.name = base.name + buf;
    }
    std::string unique = v.name;
    for (int k = 2; !names.insert(unique).second; ++k) unique = v.name + "~" + std::to_string(k);
    v.name = unique;
    v.file = variants_dir + "/" + v.name + ".yaml";

    const std::string assignments = Assignments(axes, v.values);
    YAML::Node node = YAML::Clone(root);
    for (size_t a = 0; a < axes.size(); ++a) {
      SetKey(node, Split(axes[a].key, '.'), 0, base_file, axes[a].key, v.values[a].text);
    }
    node["name"] = v.name;
    if (expectation) node["expect"] = expectation;
    const YAML::Node description = static_cast<const YAML::Node&>(node)["description"];
    if (description && description.IsScalar()) {
      node["description"] = description.Scalar() + " (" + assignments + ")";
    }
    YAML::Emitter em;
    em << node;
    v.text = "# A variant of scenario " + base.name + " made by legipulate sweep: " + assignments +
             "\n" + em.c_str() + "\n";
    // the scenario parser's checks, with the base file and the values in its messages
    v.scenario = scenario::ParseScenario(
        v.text, base_file + " with " + assignments + (expect.empty() ? "" : " --expect " + expect));
    v.scenario.expect.judged = !expect.empty();
    out.push_back(std::move(v));

    for (size_t a = axes.size(); a-- > 0;) {
      if (++at[a] < axes[a].values.size()) break;
      at[a] = 0;
    }
  }
  return out;
}

}  // namespace legi::batch
