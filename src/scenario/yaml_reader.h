// Strict YAML reading shared by the spec files (private to the scenario module).
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "legi/common/error.h"

namespace legi::scenario {

// The whole of a text file; a missing or unreadable file is an InputError naming it.
inline std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "", "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw InputError(path, "", "cannot be opened");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "", "cannot be read");
  return text;
}

// Parses YAML text; a syntax error is an InputError naming `file` and the line.
inline YAML::Node ParseYaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, "line " + std::to_string(e.mark.line + 1), e.msg);
  }
}

// Loads a YAML file; a missing file or a syntax error is an InputError naming the file.
inline YAML::Node LoadYamlFile(const std::string& path) {
  return ParseYaml(ReadTextFile(path), path);
}

// text of the file as quoted in a message: at most 40 characters
inline std::string Shown(const std::string& text) {
  return text.size() <= 40 ? text : text.substr(0, 37) + "...";
}

constexpr double kMm = 1e-3;           // metre per millimetre
constexpr double kDeg = M_PI / 180.0;  // radian per degree

// A YAML map whose keys are checked: every key read is remembered, Finish() rejects the rest.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string file, std::string path)
      : node_(node), file_(std::move(file)), path_(std::move(path)) {
    if (!node_.IsMap()) Fail(path_.empty() ? "(top level)" : path_, "must be a mapping");
    // YAML forbids a key given twice; yaml-cpp keeps both and reads the first
    std::set<std::string> keys;
    for (const auto& kv : node_) {
      std::string key = KeyName(kv.first);
      if (!keys.insert(key).second) Fail(Key(Shown(key)), "given twice");
    }
  }

  bool Has(const std::string& key) {
    seen_.insert(key);
    return node_[key].IsDefined() && !node_[key].IsNull();
  }

  template <typename T>
  T Get(const std::string& key, const char* type_name) {
    if (!Has(key)) Fail(Key(key), "missing (required)");
    return As<T>(node_[key], Key(key), type_name);
  }

  template <typename T>
  T Get(const std::string& key, const char* type_name, const T& fallback) {
    if (!Has(key)) return fallback;
    return As<T>(node_[key], Key(key), type_name);
  }

  YAML::Node Node(const std::string& key) {
    seen_.insert(key);
    return node_[key];
  }

  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  // the name of one of this map's keys; a list or a mapping as a key is an error
  std::string KeyName(const YAML::Node& key) const {
    if (!key.IsScalar() && !key.IsNull()) {
      Fail(path_.empty() ? "(top level)" : path_, "a key must be a name, not a list or mapping");
    }
    return key.as<std::string>();
  }

  void Finish() {
    for (const auto& kv : node_) {
      std::string key = KeyName(kv.first);
      if (!seen_.count(key)) Fail(Key(Shown(key)), "unknown key");
    }
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw InputError(file_, key, what);
  }

  template <typename T>
  T As(const YAML::Node& n, const std::string& key, const char* type_name) const {
    if (!n.IsScalar()) Fail(key, std::string("expected ") + type_name);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(key, std::string("expected ") + type_name + ", got '" + Shown(n.Scalar()) + "'");
    }
  }

  const std::string& file() const { return file_; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> seen_;
};

inline double Finite(const MapReader& r, const std::string& key, double v) {
  if (!std::isfinite(v)) r.Fail(key, "must be a finite number");
  return v;
}

inline double Positive(const MapReader& r, const std::string& key, double v) {
  Finite(r, key, v);
  if (v <= 0) r.Fail(key, "must be positive, got " + std::to_string(v));
  return v;
}

inline double NonNegative(const MapReader& r, const std::string& key, double v) {
  Finite(r, key, v);
  if (v < 0) r.Fail(key, "must not be negative, got " + std::to_string(v));
  return v;
}

inline std::vector<double> Numbers(const MapReader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) r.Fail(key, "expected a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    out.push_back(Finite(r, key, r.As<double>(n[i], key + "[" + std::to_string(i) + "]",
                                              "a number")));
  }
  return out;
}

template <typename Set>
std::string OneOf(const MapReader& r, const std::string& key, const std::string& v,
                  const Set& allowed) {
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + std::string(a);
  r.Fail(key, "'" + Shown(v) + "' is not one of " + list);
}

}  // namespace legi::scenario
