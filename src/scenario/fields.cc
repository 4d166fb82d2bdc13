#include "legi/scenario/fields.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "legi/common/robot_layout.h"

#include "yaml_reader.h"

namespace legi::scenario {

// ---- the sections' fields ----------------------------------------------------------------

void VisitRobot(Scenario& s, FieldVisitor& v) {
  v.Number("x_mm", &s.robot_x_m, NumberRule().Scale(kMm),
           {"millimetre", "the torso centre's x in the world"});
  v.Number("y_mm", &s.robot_y_m, NumberRule().Scale(kMm),
           {"millimetre", "the torso centre's y in the world"});
  v.Number("yaw_deg", &s.robot_yaw_rad, NumberRule().Scale(kDeg),
           {"degree", "the robot's heading in the world"});
}

namespace {
void VisitPlant(PlantSpread& p, FieldVisitor& v) {
  const NumberRule frac = NumberRule().AtLeast(0).Below(0.9);
  v.Number("stall_torque_frac", &p.stall_torque_frac, frac, {"fraction", "each servo's stall torque"});
  v.Number("torque_constant_frac", &p.torque_constant_frac, frac,
           {"fraction", "each servo's torque constant (its current reading)"});
  v.Number("kp_frac", &p.kp_frac, frac, {"fraction", "each servo's realised P gain"});
  v.Number("no_load_speed_frac", &p.no_load_speed_frac, frac,
           {"fraction", "each servo's no-load speed"});
  v.Number("joint_friction_frac", &p.joint_friction_frac, frac,
           {"fraction", "each joint's dry friction"});
  v.Number("joint_damping_frac", &p.joint_damping_frac, frac,
           {"fraction", "each joint's viscous damping"});
  v.Number("link_mass_frac", &p.link_mass_frac, frac,
           {"fraction", "each link's mass (its inertia scaled with it)"});
  v.Number("scale", &p.scale, NumberRule().AtLeast(0).AtMost(5),
           {"factor", "every fraction times this (0: the nominal robot)"});
}
}  // namespace

void VisitRandomize(Randomize& r, FieldVisitor& v) {
  v.Number("position_mm", &r.position_m, NumberRule().AtLeast(0).Scale(kMm),
           {"millimetre", "every object's x and y each move by a uniform draw in [-v, +v)"});
  v.Number("yaw_deg", &r.yaw_rad, NumberRule().AtLeast(0).Scale(kDeg),
           {"degree", "every object's yaw moves by a uniform draw in [-v, +v)"});
  v.Number("friction_frac", &r.friction_frac, NumberRule().AtLeast(0).Below(1),
           {"fraction", "the surface's object friction is multiplied by 1 + a draw in [-v, +v)"});
  v.Section("plant", "the robot as built, drawn per trial (below)",
            [&](FieldVisitor& inner) { VisitPlant(r.plant, inner); });
}

void VisitWalk(WalkSpec& w, FieldVisitor& v) {
  v.Number("distance_m", &w.distance_m, NumberRule().Above(0).AtMost(20).Required(),
           {"metre", "the body's commanded travel, ramps included"});
  v.Word("gait", &w.gait, {"tripod", "wave"}, false,
         "`tripod` (AR CR BL and AL CL BR in turn), `wave` (one leg at a time: CR BR AR CL BL AL)",
         {"word", "the order the legs step in"});
  v.Number("speed_m_s", &w.speed_m_s, NumberRule().Above(0).AtMost(0.3),
           {"metre per second",
            "the cruise speed; with the stride it sets the step frequency (a stance lasts stride "
            "/ speed; a tripod cycle is two stances, a wave cycle 6/5 of one)"});
  v.Number("stride_m", &w.stride_m, NumberRule().Above(0).Also("within every leg's reach"),
           {"metre", "a stance tip's travel per step at cruise: the diameter of the leg's stance "
                     "circle"});
  v.Number("step_height_m", &w.step_height_m,
           NumberRule().Above(0).Also("within every leg's reach"),
           {"metre", "the swing's apex above the ground"});
  v.Number("lane_m", &w.lane_m, NumberRule().Above(0).AtMost(1),
           {"metre", "the lane: the torso centre's largest offset from the line ahead of the "
                     "robot at start (its heading then) for the walk to count; beyond it the "
                     "walk left its lane and the trial is `blocked`"});
}

void VisitExpect(Expect& e, FieldVisitor& v) {
  std::string outcome = OutcomeName(e.outcome);
  std::string allowed = "an outcome of [outcomes.md](outcomes.md):";
  for (const auto& o : Outcomes()) allowed += std::string(allowed.back() == ':' ? " `" : ", `") + o + "`";
  v.Word("outcome", &outcome, Outcomes(), true, allowed.c_str(),
         {"word", "a trial succeeds when its outcome equals this"});
  e.outcome = OutcomeFromName(outcome);
  v.Number("min_success_rate", &e.min_success_rate, NumberRule().AtLeast(0).AtMost(1),
           {"fraction", "`batch` exits 1 when the scenario's success rate is below this"});
}

namespace {
void VisitNoise(DepthNoiseParams& n, FieldVisitor& v) {
  v.Bool("enabled", &n.enabled, {"boolean", "off: the renderer's ideal depth, nothing below applies"});
  v.Bool("axial", &n.axial, {"boolean", "Gaussian depth noise, sigma_z = z^2 * subpixel / (f * B)"});
  v.Number("subpixel", &n.subpixel, NumberRule().AtLeast(0),
           {"pixel", "RMS disparity error (0.08 textured to 0.2)"});
  v.Number("focal_baseline_px_mm", &n.focal_baseline_px_mm, NumberRule().Above(0),
           {"pixel millimetre", "f * B at 848 px wide, scaled to `width_px`"});
  v.Number("min_depth_mm", &n.min_depth_m, NumberRule().AtLeast(0).Scale(kMm).Also("0: off"),
           {"millimetre", "closer pixels are invalid"});
  v.Number("max_depth_m", &n.max_depth_m,
           NumberRule().AtLeast(0).Also("0: off; above `min_depth_mm`"),
           {"metre", "farther pixels are invalid"});
  v.Bool("dead_band", &n.dead_band,
         {"boolean", "left columns the right imager cannot see are invalid"});
  v.Bool("flying_pixels", &n.flying_pixels, {"boolean", "depth edges blend the two sides"});
  v.Number("flying_edge_mm", &n.flying_edge_m, NumberRule().Above(0).Scale(kMm),
           {"millimetre", "neighbour depth jump that makes an edge"});
  v.Number("flying_probability", &n.flying_probability, NumberRule().AtLeast(0).AtMost(1),
           {"fraction", "chance that an edge pixel flies"});
  v.Number("depth_unit_mm", &n.depth_unit_m, NumberRule().AtLeast(0).Scale(kMm).Also("0: off"),
           {"millimetre", "output quantisation"});
}

// an int field through the visitors' whole-number type
void IntField(FieldVisitor& v, const char* key, int* value, long long lo, long long hi,
              const FieldText& text) {
  long long x = *value;
  v.Integer(key, &x, lo, hi, text);
  *value = static_cast<int>(x);
}
}  // namespace

void VisitCamera(CameraParams& c, FieldVisitor& v) {
  // mujoco's offscreen buffer and llvmpipe both handle this range; beyond is a typo
  IntField(v, "width_px", &c.width_px, 16, 4096, {"pixel", "image width"});
  IntField(v, "height_px", &c.height_px, 16, 4096, {"pixel", "image height"});
  v.Number("rate_hz", &c.rate_hz, NumberRule().Above(0).AtMost(1000),
           {"hertz, simulation time", "frames at k / rate"});
  v.Bool("rgb", &c.rgb, {"boolean", "also read back the colour image"});
  v.Section("noise", "the D435's artefacts (below)",
            [&](FieldVisitor& inner) { VisitNoise(c.noise, inner); });
}

void VisitPerception(PerceptionParams& p, FieldVisitor& v) {
  constexpr long long kMost = 1000000000;
  IntField(v, "pixel_stride", &p.pixel_stride, 1, kMost,
           {"pixel", "use every n-th pixel in u and v"});
  v.Section("edge_filter", "the depth-edge (flying pixel) filter", [&](FieldVisitor& e) {
    e.Bool("enabled", &p.edge_filter, {"boolean", "drop flying pixels before back-projection"});
    e.Number("jump_per_m", &p.edge_jump_per_m, NumberRule().Above(0),
             {"metre per metre", "a pixel whose depth differs from both opposite neighbours by "
                                 "more than this times its depth is dropped"});
    IntField(e, "reach_px", &p.edge_reach_px, 1, kMost,
             {"pixel", "neighbours 1..reach away along rows and columns are tested"});
  });
  v.Section("passthrough", "the front legs' workspace", [&](FieldVisitor& w) {
    w.Range("x_m", &p.workspace.x_min_m, &p.workspace.x_max_m,
            {"[min, max] m", "the front legs' workspace, forward"});
    w.Range("y_m", &p.workspace.y_min_m, &p.workspace.y_max_m, {"[min, max] m", "sideways"});
    w.Range("z_m", &p.workspace.z_min_m, &p.workspace.z_max_m,
            {"[min, max] m", "vertical (the floor is near -0.215)"});
  });
  v.Section("voxel_grid", "the voxel grid", [&](FieldVisitor& g) {
    g.Number("leaf_m", &p.voxel_leaf_m, NumberRule().Above(0),
             {"metre", "voxel side (the paper's 1 cm)"});
  });
  v.Section("ground", "the RANSAC ground plane", [&](FieldVisitor& g) {
    g.Number("distance_m", &p.ground_distance_m, NumberRule().Above(0),
             {"metre", "RANSAC inlier band either side of the plane"});
    g.Number("max_tilt_deg", &p.ground_max_tilt_rad, NumberRule().Above(0).Below(90).Scale(kDeg),
             {"degree", "the plane's normal within this of body z"});
    IntField(g, "max_iterations", &p.ground_max_iterations, 1, kMost,
             {"count", "RANSAC samples at most"});
    g.Number("probability", &p.ground_probability, NumberRule().Above(0).Below(1),
             {"probability", "stop once this sure of the best plane"});
    IntField(g, "min_points", &p.ground_min_points, 3, kMost, {"voxels", "fewer inliers: no plane"});
    long long seed = static_cast<long long>(p.ground_seed);
    g.Integer("seed", &seed, 0, std::numeric_limits<long long>::max(),
              {"integer", "RANSAC's own seed"});
    p.ground_seed = static_cast<uint64_t>(seed);
  });
  v.Section("clusters", "the Euclidean clusters", [&](FieldVisitor& c) {
    c.Number("tolerance_m", &p.cluster_tolerance_m, NumberRule().Above(0).Also(">= leaf / 2"),
             {"metre", "points closer than this join a cluster"});
    IntField(c, "min_points", &p.cluster_min_points, 1, kMost,
             {"voxels", "smaller clusters are noise (at most `max_points`)"});
    IntField(c, "max_points", &p.cluster_max_points, 1, kMost,
             {"voxels", "larger clusters are not an object"});
    c.Number("min_height_m", &p.min_obstacle_height_m, NumberRule().AtLeast(0),
             {"metre", "lower clusters are stepped over, not manipulated"});
    c.Number("fringe_fraction", &p.cluster_fringe_fraction, NumberRule().AtLeast(0).Below(1),
             {"fraction", "voxels of the chosen cluster with fewer points than this times its "
                          "median are left out of the box (0: off)"});
  });
  v.Section("search", "the octree radius search", [&](FieldVisitor& s) {
    s.Number("radius_m", &p.search_radius_m, NumberRule().Above(0),
             {"metre", "radius of each search for the closest cluster"});
    s.Number("step_m", &p.search_step_m, NumberRule().Above(0).Also("<= sqrt(2) * radius"),
             {"metre", "spacing of the search locations"});
  });
}

namespace {
void VisitCameraFaults(CameraFaults& c, FieldVisitor& v) {
  const NumberRule frac = NumberRule().AtLeast(0).Below(1);
  v.Number("drop_fraction", &c.drop_fraction, frac,
           {"fraction", "that share of due frames never arrives"});
  v.Number("stale_fraction", &c.stale_fraction, frac,
           {"fraction", "that share of frames is the previous frame again, with its stamp (the "
                        "controller ignores a frame no newer than the last one it used)"});
  v.Number("extra_noise_mm", &c.extra_noise_m, NumberRule().AtLeast(0).Scale(kMm),
           {"millimetre", "sigma of Gaussian noise added to every valid depth pixel, on top of "
                          "the D435's"});
  v.Section("pose_error", "the camera's true mount against its calibration", [&](FieldVisitor& p) {
    p.Numbers("position_mm", c.pose_error_m.data(), 3, NumberRule().Scale(kMm), "[x, y, z]",
              {"millimetre", "the true mount is the calibrated one moved by this, body frame"});
    p.Numbers("rpy_deg", c.pose_error_rad.data(), 3, NumberRule().Scale(kDeg),
              "[roll, pitch, yaw]",
              {"degree", "and turned by R = Rz(yaw) Ry(pitch) Rx(roll): true pose = (R, "
                         "position) * calibrated pose, in the body frame (the turn is about the "
                         "body origin). The camera renders from its model mount; the frames "
                         "carry the calibrated pose, that mount moved back by the error"});
  });
}

// every servo a fault may shut down: <leg>_<joint>, or the first manipulating leg's
std::vector<std::string> ShutdownJoints() {
  std::vector<std::string> out;
  std::vector<std::string> legs(kLegNames.begin(), kLegNames.end());
  legs.push_back("manipulating");
  for (const auto& leg : legs) {
    for (const auto& joint : kJointTypeNames) out.push_back(leg + "_" + joint);
  }
  return out;
}

void VisitServoFaults(ServoFaults& f, FieldVisitor& v) {
  v.Number("effort_noise_counts", &f.effort_noise_counts, NumberRule().AtLeast(0),
           {"register counts", "sigma of extra Gaussian noise on every effort reading (one count "
                               "is 4.5 mA)"});
  v.Number("dropout_fraction", &f.dropout_fraction, NumberRule().AtLeast(0).Below(1),
           {"fraction", "per servo and 10 ms bus cycle, the status packet is lost (its position "
                        "and effort readings stay the last ones); a manipulating joint silent "
                        "for more than 5 cycles abandons the motion"});
  v.Optional("shutdown", &f.has_shutdown, "a servo that goes limp", [&](FieldVisitor& s) {
    std::string joint =
        f.shutdown_leg.empty() ? "" : f.shutdown_leg + "_" + kJointTypeNames[f.shutdown_joint];
    s.Word("joint", &joint, ShutdownJoints(), true,
           "`<leg>_<joint>` (leg AR, BR, CR, CL, BL, AL; joint coxa, coxat, femur, tibia, tarsus) "
           "or `manipulating_<joint>`",
           {"word", "this servo goes limp (torque off, as an input-voltage error would) and stays "
                    "off; `manipulating` is the first manipulating leg (AR when both legs work)"});
    if (!joint.empty()) {
      const size_t cut = joint.rfind('_');
      f.shutdown_leg = joint.substr(0, cut);
      f.shutdown_joint = JointTypeIndex(joint.substr(cut + 1));
    }
    s.Number("after_motion_s", &f.shutdown_after_motion_s, NumberRule().AtLeast(0).Required(),
             {"second", "that long after the first manipulation's motion phase begins (at the "
                        "first 10 ms bus cycle at or past it)"});
  });
}

void VisitPatch(SlipperyPatch& p, FieldVisitor& v) {
  std::vector<std::string> legs(kLegNames.begin(), kLegNames.end());
  v.Word("leg", &p.leg, legs, true, "",
         {"word", "a 2 mm thick square sheet lies under this foot's stance position"});
  v.Number("friction", &p.friction, NumberRule().Above(0),
           {"dimensionless", "sliding friction of the feet on the sheet"});
  v.Number("size_mm", &p.size_m, NumberRule().Above(0).AtMost(1000).Scale(kMm),
           {"millimetre", "side of the square (a patch under one foot), turned with the robot"});
}
}  // namespace

void VisitFaults(FaultParams& f, FieldVisitor& v) {
  v.Section("camera", "the camera's faults",
            [&](FieldVisitor& c) { VisitCameraFaults(f.camera, c); });
  v.Section("servos", "the servos' and the bus's faults",
            [&](FieldVisitor& s) { VisitServoFaults(f.servos, s); });
  v.Optional("slippery_patch", &f.slippery_patch.enabled, "a slippery sheet under one foot",
             [&](FieldVisitor& p) { VisitPatch(f.slippery_patch, p); });
}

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
    *value = OneOf(r_, full, r_.Get<std::string>(key, "a string"), allowed);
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

std::vector<std::pair<std::string, std::string>> DocumentedFieldTables() {
  return {
      {"robot", FieldTable([](FieldVisitor& v) { Scenario s; VisitRobot(s, v); }, "")},
      {"randomize",
       FieldTable([](FieldVisitor& v) { Randomize r; VisitRandomize(r, v); }, "")},
      {"randomize.plant",
       FieldTable([](FieldVisitor& v) { PlantSpread p; VisitPlant(p, v); }, "")},
      {"walk", FieldTable([](FieldVisitor& v) { WalkSpec w; VisitWalk(w, v); }, "walk.")},
      {"expect", FieldTable([](FieldVisitor& v) { Expect e; VisitExpect(e, v); }, "")},
      {"camera", FieldTable([](FieldVisitor& v) { CameraParams c; VisitCamera(c, v); }, "")},
      {"camera.noise",
       FieldTable([](FieldVisitor& v) { DepthNoiseParams n; VisitNoise(n, v); }, "")},
      {"perception", FieldTable([](FieldVisitor& v) { PerceptionParams p; VisitPerception(p, v); },
                                "", true)},
      {"faults", FieldTable([](FieldVisitor& v) { FaultParams f; VisitFaults(f, v); }, "", true)},
  };
}

}  // namespace legi::scenario
