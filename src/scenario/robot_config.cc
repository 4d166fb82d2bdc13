#include "legi/scenario/robot_config.h"

#include "legi/common/robot_layout.h"
#include "yaml_reader.h"

namespace legi::scenario {

double ServoConfig::EffortFromTorque(double torque_nm) const {
  if (effort_mapping == "present_current") return 1000.0 * torque_nm / torque_constant_nm_per_a;
  return effort_full_scale * torque_nm / stall_torque_nm;
}

double ServoConfig::TorqueFromEffort(double effort) const {
  if (effort_mapping == "present_current") return effort * torque_constant_nm_per_a / 1000.0;
  return effort * stall_torque_nm / effort_full_scale;
}

ServoConfig ServoConfig::ForJoint(int j) const {
  ServoConfig c = *this;
  const std::string& name = joint_models.at(j);
  if (name.empty() || name == model) return c;
  for (const auto& m : models) {
    if (m.name != name) continue;
    c.model = m.name;
    c.stall_torque_nm = m.stall_torque_nm;
    c.no_load_speed_rad_s = m.no_load_speed_rad_s;
    c.torque_constant_nm_per_a = m.torque_constant_nm_per_a;
    c.effort_full_scale = effort_full_scale * m.stall_torque_nm / stall_torque_nm;
    return c;
  }
  return c;  // LoadServoConfig checks that every joint's model is known
}

namespace {
ServoConfig ParseServoConfig(YAML::Node root, const std::string& path) {
  MapReader top(root, path, "");
  if (!top.Has("servo")) top.Fail("servo", "missing (required)");
  MapReader r(top.Node("servo"), path, "servo");
  ServoConfig c;
  auto positive = [&](const char* key, double fallback) {
    return Positive(r, r.Key(key), r.Get<double>(key, "a number", fallback));
  };
  c.model = r.Get<std::string>("model", "a string", c.model);
  c.stall_torque_nm = positive("stall_torque_nm", c.stall_torque_nm);
  c.no_load_speed_rad_s = positive("no_load_speed_rad_s", c.no_load_speed_rad_s);
  c.kp_nm_per_rad = positive("kp_nm_per_rad", c.kp_nm_per_rad);
  c.velocity_feedforward = NonNegative(
      r, r.Key("velocity_feedforward"),
      r.Get<double>("velocity_feedforward", "a number", c.velocity_feedforward));
  if (c.velocity_feedforward > 1) r.Fail(r.Key("velocity_feedforward"), "must be within [0, 1]");
  c.effort_mapping = OneOf(r, r.Key("effort_mapping"),
                           r.Get<std::string>("effort_mapping", "a string", c.effort_mapping),
                           std::vector<std::string>{"present_current", "torque_proportional"});
  c.effort_full_scale = positive("effort_full_scale", c.effort_full_scale);
  c.torque_constant_nm_per_a = positive("torque_constant_nm_per_a", c.torque_constant_nm_per_a);
  c.effort_quantum = NonNegative(r, r.Key("effort_quantum"),
                                 r.Get<double>("effort_quantum", "a number", c.effort_quantum));
  c.effort_noise_counts =
      NonNegative(r, r.Key("effort_noise_counts"),
                  r.Get<double>("effort_noise_counts", "a number", c.effort_noise_counts));
  c.reading_latency_cycles = r.Get<int>("reading_latency_cycles", "an integer",
                                        c.reading_latency_cycles);
  if (c.reading_latency_cycles < 0 || c.reading_latency_cycles > 10) {
    r.Fail(r.Key("reading_latency_cycles"), "must be within [0, 10]");
  }
  c.bus_period_s = positive("bus_period_s", c.bus_period_s);
  c.current_reading = OneOf(r, r.Key("current_reading"),
                            r.Get<std::string>("current_reading", "a string", c.current_reading),
                            std::vector<std::string>{"sample", "cycle_peak_hold"});
  c.position_counts_per_turn = r.Get<int>("position_counts_per_turn", "an integer",
                                          c.position_counts_per_turn);
  if (c.position_counts_per_turn < 0 || c.position_counts_per_turn > (1 << 20)) {
    r.Fail(r.Key("position_counts_per_turn"), "must be within [0, 1048576] (0: exact)");
  }
  c.shutdown_effort = positive("shutdown_effort", c.shutdown_effort);
  c.shutdown_persistence_s = NonNegative(
      r, r.Key("shutdown_persistence_s"),
      r.Get<double>("shutdown_persistence_s", "a number", c.shutdown_persistence_s));
  if (r.Has("models")) {
    MapReader all(r.Node("models"), path, r.Key("models"));
    for (const auto& kv : r.Node("models")) {
      const std::string name = all.KeyName(kv.first);
      MapReader m(kv.second, path, all.Key(name));
      ServoModel sm;
      sm.name = name;
      sm.stall_torque_nm = Positive(m, m.Key("stall_torque_nm"),
                                    m.Get<double>("stall_torque_nm", "a number"));
      sm.no_load_speed_rad_s = Positive(m, m.Key("no_load_speed_rad_s"),
                                        m.Get<double>("no_load_speed_rad_s", "a number"));
      sm.torque_constant_nm_per_a = Positive(m, m.Key("torque_constant_nm_per_a"),
                                             m.Get<double>("torque_constant_nm_per_a", "a number"));
      m.Finish();
      c.models.push_back(sm);
    }
  }
  if (r.Has("joint_models")) {
    MapReader jm(r.Node("joint_models"), path, r.Key("joint_models"));
    const auto& joints = kJointTypeNames;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      if (!jm.Has(joints[j])) continue;
      std::string name = jm.Get<std::string>(joints[j], "a string");
      bool known = name == c.model;
      for (const auto& m : c.models) known = known || m.name == name;
      if (!known) jm.Fail(jm.Key(joints[j]), "'" + name + "' is neither servo.model nor in servo.models");
      c.joint_models[j] = name;
    }
    jm.Finish();
  }
  r.Finish();
  top.Finish();
  return c;
}
}  // namespace

ServoConfig LoadServoConfig(const std::string& path, const ModelOverrides& o) {
  return ReadModelWith(o, [&] {
    return ParseServoConfig(ApplyModelOverrides(LoadYamlFile(path), o, "servo", path), path);
  });
}

namespace {
ControllerConfig ParseControllerConfig(YAML::Node root, const std::string& path) {
  MapReader top(root, path, "");
  if (!top.Has("controller")) top.Fail("controller", "missing (required)");
  MapReader r(top.Node("controller"), path, "controller");
  ControllerConfig c;
  c.odometry_scale = Positive(r, r.Key("odometry_scale"),
                              r.Get<double>("odometry_scale", "a number", c.odometry_scale));
  // a scale far from 1 is no slip a walking robot's feet have, but a mistyped figure
  if (c.odometry_scale < 0.5 || c.odometry_scale > 1.5) {
    r.Fail(r.Key("odometry_scale"), "must be within [0.5, 1.5]");
  }
  r.Finish();
  top.Finish();
  return c;
}
}  // namespace

ControllerConfig LoadControllerConfig(const std::string& path, const ModelOverrides& o) {
  return ReadModelWith(o, [&] {
    return ParseControllerConfig(ApplyModelOverrides(LoadYamlFile(path), o, "controller", path),
                                 path);
  });
}

}  // namespace legi::scenario
