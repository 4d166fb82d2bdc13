#include "legi/scenario/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <set>

#include "legi/common/error.h"
#include "legi/common/robot_layout.h"
#include "yaml_reader.h"

namespace legi::scenario {
namespace {

Object ReadObject(const YAML::Node& node, const std::string& file, const std::string& path) {
  MapReader r(node, file, path,
              {"name", "shape", "size_mm", "fixed", "mass_kg", "position_mm", "yaw_deg", "lying"});
  Object o;
  o.name = r.Get<std::string>("name", "a string");
  std::string shape = r.Get<std::string>("shape", "a string");
  OneOf(r, r.Key("shape"), shape, std::vector<std::string>{"box", "cylinder", "sphere"});
  o.shape = shape == "box" ? Shape::kBox : shape == "cylinder" ? Shape::kCylinder : Shape::kSphere;
  if (!r.Has("size_mm")) r.Fail(r.Key("size_mm"), "missing (required)");
  std::vector<double> size;
  if (r.Node("size_mm").IsMap()) {
    // a box by named axes of the object's frame (the robot's at yaw 0): x the depth the robot
    // sees, y across the path, z up; the list form is [y, x, z]
    if (o.shape != Shape::kBox) r.Fail(r.Key("size_mm"), "named axes {x, y, z} are for a box");
    MapReader s(r.Node("size_mm"), file, r.Key("size_mm"), {"x", "y", "z"});
    for (const char* axis : {"y", "x", "z"}) {
      size.push_back(Finite(s, s.Key(axis), s.Get<double>(axis, "a number")));
    }
  } else {
    size = Numbers(r, r.Node("size_mm"), r.Key("size_mm"));
  }
  size_t want = o.shape == Shape::kBox ? 3 : o.shape == Shape::kCylinder ? 2 : 1;
  if (size.size() != want) {
    r.Fail(r.Key("size_mm"), "a " + shape + " needs " + std::to_string(want) + " values, got " +
                                 std::to_string(size.size()));
  }
  for (size_t i = 0; i < size.size(); ++i) {
    Positive(r, r.Key("size_mm") + "[" + std::to_string(i) + "]", size[i]);
    o.size_m.push_back(size[i] * kMm);
  }
  o.fixed = r.Get<bool>("fixed", "true or false", false);
  // a fixed object (a post, a wall) does not move, whatever pushes it: its mass is optional
  o.mass_kg = o.fixed && !r.Has("mass_kg")
                  ? 1.0
                  : Positive(r, r.Key("mass_kg"), r.Get<double>("mass_kg", "a number"));
  if (!r.Has("position_mm")) r.Fail(r.Key("position_mm"), "missing (required)");
  std::vector<double> pos = Numbers(r, r.Node("position_mm"), r.Key("position_mm"));
  if (pos.size() != 2) r.Fail(r.Key("position_mm"), "expected [x, y]");
  o.x_m = pos[0] * kMm;
  o.y_m = pos[1] * kMm;
  o.yaw_rad = Finite(r, r.Key("yaw_deg"), r.Get<double>("yaw_deg", "a number", 0.0)) * kDeg;
  o.lying = r.Get<bool>("lying", "true or false", false);
  if (o.lying && o.shape != Shape::kCylinder) r.Fail(r.Key("lying"), "only a cylinder can lie");
  // on the floor, whatever its yaw: the footprint's half diagonal from its centre
  const double reach_m = std::hypot(o.HalfX(), o.HalfY());
  const double far_m = std::max(std::abs(o.x_m), std::abs(o.y_m)) + reach_m;
  if (far_m > kFloorHalfM) {
    char what[160];
    std::snprintf(what, sizeof what,
                  "does not fit on the floor (a %.0f m square centred on the robot): it reaches "
                  "%.3g m from the centre",
                  2 * kFloorHalfM, far_m);
    r.Fail(r.Key(reach_m > kFloorHalfM ? "size_mm" : "position_mm"), what);
  }
  r.Finish();
  return o;
}

}  // namespace

const char* ShapeName(Shape shape) {
  switch (shape) {
    case Shape::kBox: return "box";
    case Shape::kCylinder: return "cylinder";
    case Shape::kSphere: return "sphere";
  }
  return "?";
}

double Object::HalfX() const {
  switch (shape) {
    case Shape::kBox: return size_m[1] / 2;
    case Shape::kCylinder: return size_m[0] / 2;
    case Shape::kSphere: return size_m[0] / 2;
  }
  return 0;
}

double Object::HalfY() const {
  switch (shape) {
    case Shape::kBox: return size_m[0] / 2;
    case Shape::kCylinder: return lying ? size_m[1] / 2 : size_m[0] / 2;
    case Shape::kSphere: return size_m[0] / 2;
  }
  return 0;
}

double Object::Height() const {
  switch (shape) {
    case Shape::kBox: return size_m[2];
    case Shape::kCylinder: return lying ? size_m[0] : size_m[1];
    case Shape::kSphere: return size_m[0];
  }
  return 0;
}

const char* OutcomeName(Outcome o) {
  switch (o) {
    case Outcome::kCleared: return "cleared";
    case Outcome::kOverloadAbort: return "overload_abort";
    case Outcome::kFaultAbort: return "fault_abort";
    case Outcome::kBlocked: return "blocked";
    case Outcome::kFell: return "fell";
    case Outcome::kShutdown: return "shutdown";
    case Outcome::kNotDetected: return "not_detected";
    case Outcome::kNoObstacle: return "no_obstacle";
    case Outcome::kError: return "error";
  }
  return "?";
}

const std::vector<std::string>& Outcomes() {
  static const std::vector<std::string> kOutcomes = [] {
    std::vector<std::string> v;
    for (int i = 0; i <= static_cast<int>(Outcome::kError); ++i) {
      v.push_back(OutcomeName(static_cast<Outcome>(i)));
    }
    return v;
  }();
  return kOutcomes;
}

Outcome OutcomeFromName(const std::string& name) {
  const auto& names = Outcomes();
  auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw std::invalid_argument("no outcome '" + name + "'");
  return static_cast<Outcome>(it - names.begin());
}

const char* LegChoiceName(LegChoice c) {
  switch (c) {
    case LegChoice::kAuto: return "auto";
    case LegChoice::kAL: return "AL";
    case LegChoice::kAR: return "AR";
    case LegChoice::kBoth: return "both";
  }
  return "?";
}

namespace {
// `model:`: a mapping of dotted keys (nested mappings are the same keys spelt out) to single
// values; each key's first part names a model file. The files' readers check the values when a
// trial loads them (ValidateTrial, before a batch writes anything).
void ReadModelOverrides(MapReader& r, const std::string& path, ModelOverrides* out) {
  out->file = path;
  YAML::Node n = r.Node("model");
  if (!n.IsMap()) r.Fail("model", "expected a mapping of dotted keys to values");
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& node,
                                                                       const std::string& key) {
    if (node.IsMap()) {
      for (const auto& kv : node) {
        if (!kv.first.IsScalar() || kv.first.Scalar().empty()) r.Fail("model." + key, "a key is empty");
        walk(kv.second, key.empty() ? kv.first.Scalar() : key + "." + kv.first.Scalar());
      }
      return;
    }
    // a figure is one value, or a list of values (a point's offset)
    bool flat_list = node.IsSequence() && node.size() > 0;
    for (size_t i = 0; flat_list && i < node.size(); ++i) flat_list = node[i].IsScalar();
    if (!node.IsScalar() && !flat_list) {
      r.Fail("model." + key, "expected a value or a list of values");
    }
    if (std::string(ModelFileOf(key)).empty()) {
      r.Fail("model." + key, "names no model file (keys start with servo., controller., surfaces., contacts. or behaviours.)");
    }
    if (key.find('.') == std::string::npos) r.Fail("model." + key, "names a whole file, not a figure");
    for (const auto& kv : out->values) {
      if (kv.first == key) r.Fail("model." + key, "is set twice");
    }
    YAML::Emitter text;
    text << YAML::Flow << node;
    out->values.emplace_back(key, text.c_str());
  };
  walk(n, "");
}
}  // namespace

namespace {
std::vector<Object> ReadObjects(MapReader& r, const std::string& path) {
  YAML::Node objs = r.Node("objects");
  if (!objs.IsSequence()) r.Fail("objects", "expected a list");
  std::vector<Object> out;
  std::set<std::string> names;
  for (size_t i = 0; i < objs.size(); ++i) {
    std::string key = "objects[" + std::to_string(i) + "]";
    out.push_back(ReadObject(objs[i], path, key));
    if (!names.insert(out.back().name).second) {
      r.Fail(key + ".name", "'" + Shown(out.back().name) + "' is used twice");
    }
  }
  return out;
}

// `overload_threshold:` one number for every joint, or a mapping joint -> number
void ReadThreshold(MapReader& r, const std::string& path,
                   std::array<double, kJointsPerLeg>* threshold) {
  YAML::Node n = r.Node("overload_threshold");
  const auto& joints = kJointTypeNames;
  if (n.IsScalar()) {
    double v = Positive(r, "overload_threshold", r.As<double>(n, "overload_threshold", "a number"));
    threshold->fill(v);
    return;
  }
  MapReader rr(n, path, "overload_threshold", joints);
  for (int j = 0; j < kJointsPerLeg; ++j) {
    std::string key = std::string("overload_threshold.") + joints[j];
    (*threshold)[j] = Positive(rr, key, rr.Get<double>(joints[j], "a number", (*threshold)[j]));
  }
  rr.Finish();
}
}  // namespace

Scenario LoadScenario(const std::string& path) { return ParseScenario(ReadTextFile(path), path); }

Scenario ParseScenario(const std::string& yaml_text, const std::string& path) {
  YAML::Node root = ParseYaml(yaml_text, path);
  MapReader r(root, path, "",
              {"name", "description", "seed", "trials", "surface", "robot", "objects", "randomize",
               "behaviour", "leg", "attempts", "overload_threshold", "camera", "perception",
               "faults", "walk", "model", "expect"});
  Scenario s;
  s.file = path;
  s.text = yaml_text;
  s.name = r.Get<std::string>("name", "a string");
  // it names result folders and CSV rows
  if (s.name.empty() || s.name.find_first_of("/\\ ") != std::string::npos ||
      std::any_of(s.name.begin(), s.name.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
    r.Fail("name", "must be a non-empty word without spaces, slashes or control characters");
  }
  s.description = r.Get<std::string>("description", "a string", "");
  int64_t seed = r.Get<int64_t>("seed", "an integer", 1);
  if (seed < 0) r.Fail("seed", "must not be negative");
  s.seed = static_cast<uint64_t>(seed);
  s.trials = r.Get<int>("trials", "an integer", 20);
  if (s.trials < 1) r.Fail("trials", "must be at least 1");
  s.surface = r.Get<std::string>("surface", "a string", "carpet");
  if (r.Has("robot")) {
    ReadFields(r.Node("robot"), path, "robot", [&](FieldVisitor& v) { VisitRobot(s, v); });
  }
  if (r.Has("objects")) s.objects = ReadObjects(r, path);
  if (r.Has("randomize")) {
    ReadFields(r.Node("randomize"), path, "randomize",
               [&](FieldVisitor& v) { VisitRandomize(s.randomize, v); });
  }
  s.behaviour = r.Get<std::string>("behaviour", "a string", "push_aside");
  {
    const std::vector<std::string> choices = {"auto", "AL", "AR", "both"};  // LegChoice's order
    const std::string leg = OneOf(r, "leg", r.Get<std::string>("leg", "a string", "auto"), choices);
    s.leg = static_cast<LegChoice>(std::find(choices.begin(), choices.end(), leg) - choices.begin());
  }
  s.attempts = r.Get<int>("attempts", "an integer", s.attempts);
  if (s.attempts < 1 || s.attempts > 10) r.Fail("attempts", "must be within [1, 10]");
  if (r.Has("overload_threshold")) ReadThreshold(r, path, &s.overload_threshold);
  if (r.Has("model")) ReadModelOverrides(r, path, &s.model);
  if (r.Has("camera")) s.camera = ReadCameraParams(r.Node("camera"), path, "camera");
  if (r.Has("perception")) {
    ReadPerceptionParams(r.Node("perception"), path, "perception", &s.perception);
  }
  if (r.Has("faults")) s.faults = ReadFaultParams(r.Node("faults"), path, "faults");
  if (r.Has("walk")) {
    s.walk.enabled = true;
    ReadFields(r.Node("walk"), path, "walk", [&](FieldVisitor& v) { VisitWalk(s.walk, v); });
  }
  if (r.Has("expect")) {
    ReadFields(r.Node("expect"), path, "expect", [&](FieldVisitor& v) { VisitExpect(s.expect, v); });
  }
  r.Finish();
  return s;
}

std::vector<std::string> ScenarioFiles(const std::string& file_or_dir) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(file_or_dir)) return {file_or_dir};
  if (!fs::is_directory(file_or_dir)) throw InputError(file_or_dir, "", "no such file or folder");
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(file_or_dir)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError(file_or_dir, "", "holds no .yaml scenario");
  return out;
}

namespace {
std::map<std::string, Surface> ParseSurfaces(YAML::Node root, const std::string& path) {
  MapReader top(root, path, "");
  if (!top.Has("surfaces")) top.Fail("surfaces", "missing (required)");
  MapReader all(top.Node("surfaces"), path, "surfaces");
  std::map<std::string, Surface> out;
  for (const auto& kv : top.Node("surfaces")) {
    std::string name = all.KeyName(kv.first);
    all.Has(name);
    MapReader r(kv.second, path, "surfaces." + name);
    Surface s;
    s.name = name;
    s.object_friction = Positive(r, r.Key("object_friction"),
                                 r.Get<double>("object_friction", "a number"));
    s.tip_friction = Positive(r, r.Key("tip_friction"), r.Get<double>("tip_friction", "a number"));
    s.object_rolling_m = Positive(r, r.Key("object_rolling_m"),
                                  r.Get<double>("object_rolling_m", "a number"));
    s.object_spin_m = Positive(r, r.Key("object_spin_m"),
                               r.Get<double>("object_spin_m", "a number"));
    s.source = r.Get<std::string>("source", "a string", "");
    r.Finish();
    out[name] = s;
  }
  if (out.empty()) top.Fail("surfaces", "defines no surface");
  if (!top.Has("contacts")) top.Fail("contacts", "missing (required)");
  MapReader c(top.Node("contacts"), path, "contacts");
  const double tip_object = Positive(c, c.Key("tip_object_friction"),
                                     c.Get<double>("tip_object_friction", "a number"));
  c.Get<std::string>("source", "a string", "");
  c.Finish();
  for (auto& kv : out) kv.second.tip_object_friction = tip_object;
  top.Finish();
  return out;
}
}  // namespace

std::map<std::string, Surface> LoadSurfaces(const std::string& path, const ModelOverrides& o) {
  return ReadModelWith(o, [&] {
    return ParseSurfaces(ApplyModelOverrides(LoadYamlFile(path), o, "surfaces", path), path);
  });
}

const char* ModelFileOf(const std::string& key) {
  const std::string first = key.substr(0, key.find('.'));
  if (first == "servo") return "models/weaver/servos.yaml";
  if (first == "controller") return "models/weaver/controller.yaml";
  if (first == "surfaces" || first == "contacts") return "models/surfaces.yaml";
  if (first == "behaviours") return "models/behaviours.yaml";
  return "";
}

}  // namespace legi::scenario
