#include "legi/scenario/behaviour_spec.h"

#include "yaml_reader.h"

namespace legi::scenario {

namespace {

PointSpec ReadPoint(const YAML::Node& node, const std::string& path, const std::string& key) {
  MapReader p(node, path, key);
  PointSpec ps;
  std::string from = OneOf(p, p.Key("from"), p.Get<std::string>("from", "a string"),
                           std::vector<std::string>{"key", "body", "start"});
  ps.from = from == "key" ? PointSpec::From::kKey
            : from == "body" ? PointSpec::From::kBody : PointSpec::From::kStart;
  if (!p.Has("offset")) p.Fail(p.Key("offset"), "missing (required)");
  std::vector<double> v = Numbers(p, p.Node("offset"), p.Key("offset"));
  if (v.size() != 3) p.Fail(p.Key("offset"), "expected [x, y, z] in metre");
  ps.offset_m = Eigen::Vector3d(v[0], v[1], v[2]);
  p.Finish();
  return ps;
}

// a segment to one of the behaviour's points, through others of them
SegmentSpec ReadSegment(const YAML::Node& node, const std::string& path, const std::string& key,
                        const BehaviourSpec& b) {
  MapReader s(node, path, key);
  SegmentSpec ss;
  ss.name = s.Get<std::string>("name", "a string");
  ss.order = s.Get<int>("order", "an integer");
  if (ss.order < 1 || ss.order > 6) s.Fail(s.Key("order"), "must be 1..6");
  ss.to = s.Get<std::string>("to", "a string");
  if (!b.points.count(ss.to)) s.Fail(s.Key("to"), "no point named '" + ss.to + "'");
  ss.paper_formula = s.Get<bool>("paper_formula", "true or false", false);
  if (s.Has("through")) {
    YAML::Node th = s.Node("through");
    if (!th.IsSequence()) s.Fail(s.Key("through"), "expected a list");
    for (size_t k = 0; k < th.size(); ++k) {
      MapReader t(th[k], path, s.Key("through") + "[" + std::to_string(k) + "]");
      ThroughSpec ts;
      ts.point = t.Get<std::string>("point", "a string");
      if (!b.points.count(ts.point)) t.Fail(t.Key("point"), "no point named '" + ts.point + "'");
      ts.t = t.Get<double>("t", "a number");
      if (!(ts.t > 0 && ts.t < 1)) t.Fail(t.Key("t"), "must be within (0, 1)");
      t.Finish();
      ss.through.push_back(ts);
    }
  }
  if (static_cast<int>(ss.through.size()) > ss.order - 1) {
    s.Fail(s.Key("through"), "a Bezier of order " + std::to_string(ss.order) +
                                 " can pass through at most " + std::to_string(ss.order - 1) +
                                 " points");
  }
  s.Finish();
  return ss;
}

BehaviourSpec ReadBehaviour(const YAML::Node& node, const std::string& path,
                            const std::string& name) {
  BehaviourSpec b;
  b.name = name;
  MapReader r(node, path, "behaviours." + b.name);
  b.description = r.Get<std::string>("description", "a string", "");
  std::string legs = OneOf(r, r.Key("legs"), r.Get<std::string>("legs", "a string", "one"),
                           std::vector<std::string>{"one", "both", "own_side"});
  b.both_legs = legs == "both";
  b.own_side = legs == "own_side";
  b.key_point = r.Get<int>("key_point", "an integer");
  if (b.key_point < 1 || b.key_point > 5) r.Fail(r.Key("key_point"), "must be 1..5 (Figure 4)");
  b.tip_speed_m_s = r.Get<double>("tip_speed_m_s", "a number", b.tip_speed_m_s);
  if (!(b.tip_speed_m_s > 0 && b.tip_speed_m_s <= 0.5)) {
    r.Fail(r.Key("tip_speed_m_s"), "must be above 0 and at most 0.5 (metre per second)");
  }
  if (!r.Has("points")) r.Fail(r.Key("points"), "missing (required)");
  YAML::Node points = r.Node("points");
  MapReader pr(points, path, r.Key("points"));
  for (const auto& pk : points) {
    std::string point = pr.KeyName(pk.first);
    pr.Has(point);
    b.points[point] = ReadPoint(pk.second, path, pr.Key(point));
  }
  pr.Finish();
  if (!r.Has("segments")) r.Fail(r.Key("segments"), "missing (required)");
  YAML::Node segs = r.Node("segments");
  if (!segs.IsSequence() || segs.size() == 0) r.Fail(r.Key("segments"), "expected a list");
  for (size_t i = 0; i < segs.size(); ++i) {
    b.segments.push_back(
        ReadSegment(segs[i], path, r.Key("segments") + "[" + std::to_string(i) + "]", b));
  }
  r.Finish();
  return b;
}

std::map<std::string, BehaviourSpec> ParseBehaviours(YAML::Node root, const std::string& path) {
  MapReader top(root, path, "");
  if (!top.Has("behaviours")) top.Fail("behaviours", "missing (required)");
  YAML::Node all = top.Node("behaviours");
  MapReader all_reader(all, path, "behaviours");
  std::map<std::string, BehaviourSpec> out;
  for (const auto& kv : all) {
    const std::string name = all_reader.KeyName(kv.first);
    all_reader.Has(name);
    out[name] = ReadBehaviour(kv.second, path, name);
  }
  top.Finish();
  return out;
}

}  // namespace

std::map<std::string, BehaviourSpec> LoadBehaviours(const std::string& path,
                                                    const ModelOverrides& o) {
  return ReadModelWith(o, [&] {
    return ParseBehaviours(ApplyModelOverrides(LoadYamlFile(path), o, "behaviours", path), path);
  });
}

}  // namespace legi::scenario
