#include "legi/scenario/fault_params.h"

#include <yaml-cpp/yaml.h>

#include "legi/common/error.h"
#include "legi/common/robot_layout.h"
#include "yaml_reader.h"

namespace legi::scenario {
namespace {

double Fraction(const MapReader& r, const std::string& key, double v) {
  NonNegative(r, key, v);
  if (v >= 1) r.Fail(key, "must be within [0, 1)");
  return v;
}

std::array<double, 3> Triple(const MapReader& r, const YAML::Node& n, const std::string& key,
                             double scale) {
  std::vector<double> v = Numbers(r, n, key);
  if (v.size() != 3) r.Fail(key, "expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0] * scale, v[1] * scale, v[2] * scale};
}

CameraFaults ReadCamera(const YAML::Node& node, const std::string& file, const std::string& path) {
  MapReader r(node, file, path, {"drop_fraction", "stale_fraction", "extra_noise_mm", "pose_error"});
  CameraFaults c;
  c.drop_fraction =
      Fraction(r, r.Key("drop_fraction"), r.Get<double>("drop_fraction", "a number", 0.0));
  c.stale_fraction =
      Fraction(r, r.Key("stale_fraction"), r.Get<double>("stale_fraction", "a number", 0.0));
  c.extra_noise_m = NonNegative(r, r.Key("extra_noise_mm"),
                                r.Get<double>("extra_noise_mm", "a number", 0.0)) * kMm;
  if (r.Has("pose_error")) {
    MapReader pr(r.Node("pose_error"), file, r.Key("pose_error"), {"position_mm", "rpy_deg"});
    if (pr.Has("position_mm")) {
      c.pose_error_m = Triple(pr, pr.Node("position_mm"), pr.Key("position_mm"), kMm);
    }
    if (pr.Has("rpy_deg")) c.pose_error_rad = Triple(pr, pr.Node("rpy_deg"), pr.Key("rpy_deg"), kDeg);
    pr.Finish();
  }
  r.Finish();
  return c;
}

ServoFaults ReadServos(const YAML::Node& node, const std::string& file, const std::string& path) {
  MapReader r(node, file, path, {"effort_noise_counts", "dropout_fraction", "shutdown"});
  ServoFaults f;
  f.effort_noise_counts = NonNegative(r, r.Key("effort_noise_counts"),
                                      r.Get<double>("effort_noise_counts", "a number", 0.0));
  f.dropout_fraction =
      Fraction(r, r.Key("dropout_fraction"), r.Get<double>("dropout_fraction", "a number", 0.0));
  if (r.Has("shutdown")) {
    MapReader sr(r.Node("shutdown"), file, r.Key("shutdown"), {"joint", "after_motion_s"});
    const std::string joint = sr.Get<std::string>("joint", "a joint name");
    const size_t cut = joint.rfind('_');
    const std::string leg = cut == std::string::npos ? "" : joint.substr(0, cut);
    const std::string name = cut == std::string::npos ? joint : joint.substr(cut + 1);
    const bool leg_ok = leg == "manipulating" || LegIndex(leg) >= 0;
    const int j = JointTypeIndex(name);
    if (!leg_ok || j < 0) {
      sr.Fail(sr.Key("joint"), "'" + joint + "' is not <leg>_<joint> with leg AR | BR | CR | CL | "
              "BL | AL | manipulating and joint coxa | coxat | femur | tibia | tarsus");
    }
    f.has_shutdown = true;
    f.shutdown_leg = leg;
    f.shutdown_joint = j;
    f.shutdown_after_motion_s = NonNegative(sr, sr.Key("after_motion_s"),
                                            sr.Get<double>("after_motion_s", "a number"));
    sr.Finish();
  }
  r.Finish();
  return f;
}

SlipperyPatch ReadPatch(const YAML::Node& node, const std::string& file, const std::string& path) {
  MapReader r(node, file, path, {"leg", "friction", "size_mm"});
  SlipperyPatch p;
  p.enabled = true;
  p.leg = OneOf(r, r.Key("leg"), r.Get<std::string>("leg", "a leg name"), kLegNames);
  p.friction = Positive(r, r.Key("friction"), r.Get<double>("friction", "a number", p.friction));
  p.size_m = Positive(r, r.Key("size_mm"), r.Get<double>("size_mm", "a number", p.size_m / kMm)) * kMm;
  if (p.size_m > 1.0) r.Fail(r.Key("size_mm"), "must be at most 1000 (a patch under one foot)");
  r.Finish();
  return p;
}

}  // namespace

bool CameraFaults::any() const {
  bool pose = false;
  for (int i = 0; i < 3; ++i) pose = pose || pose_error_m[i] != 0 || pose_error_rad[i] != 0;
  return drop_fraction > 0 || stale_fraction > 0 || extra_noise_m > 0 || pose;
}

bool ServoFaults::any() const {
  return effort_noise_counts > 0 || dropout_fraction > 0 || has_shutdown;
}

FaultParams ReadFaultParams(const YAML::Node& node, const std::string& file,
                            const std::string& path) {
  MapReader r(node, file, path, {"camera", "servos", "slippery_patch"});
  FaultParams f;
  if (r.Has("camera")) f.camera = ReadCamera(r.Node("camera"), file, r.Key("camera"));
  if (r.Has("servos")) f.servos = ReadServos(r.Node("servos"), file, r.Key("servos"));
  if (r.Has("slippery_patch")) {
    f.slippery_patch = ReadPatch(r.Node("slippery_patch"), file, r.Key("slippery_patch"));
  }
  r.Finish();
  return f;
}

}  // namespace legi::scenario
