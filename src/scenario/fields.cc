#include "legi/scenario/fields.h"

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

namespace {
// an int field through the visitors' whole-number type
void IntField(FieldVisitor& v, const char* key, int* value, long long lo, long long hi,
              const FieldText& text) {
  long long x = *value;
  v.Integer(key, &x, lo, hi, text);
  *value = static_cast<int>(x);
}
}  // namespace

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
  v.Bool("around", &w.around,
         {"boolean",
          "on: the robot looks before it walks and plans its path from what it sees "
          "([outcomes.md](outcomes.md#the-walk-and-the-feets-path)): straight when the legs' "
          "path is clear, else a step aside within the lane, past and back to the line; a box "
          "it cannot pass is pushed again while `attempts` allow, else the walk is not made "
          "(`blocked`). Off: straight ahead, unseen"});
  v.Number("look_every_m", &w.look_every_m, NumberRule().Above(0),
           {"metre", "with `around`: how far the robot walks straight before it stops and looks "
                     "again (a look covers the passthrough's 0.65 m ahead of the body, 0.45 m "
                     "ahead of the front feet)"});
  v.Range("look_y_m", &w.look_y_min_m, &w.look_y_max_m,
          {"[min, max] m", "with `around`: the walk looks' passthrough across, body y (their "
                           "`x_m` and `z_m` are `perception.passthrough`'s): wider than the "
                           "manipulation's, for a box beside the feet's line is met whole, not cut "
                           "by the passthrough's edge. The camera's view bounds it (a box the "
                           "image's edge cuts is planned as going on beyond it)"});
  v.Word("at_feet_behaviour", &w.at_feet_behaviour, {}, false,
         "a name in `models/behaviours.yaml`",
         {"word", "with `around`: the behaviour run on a box the plan finds at the front feet "
                  "(within half a stride and its margin), where a step aside would take them "
                  "along its face; the default pushes it straight ahead, clear of them"});
  IntField(v, "pushes", &w.pushes, 0, 20,
           {"count", "with `around`: manipulations the walk may make on boxes in its way, over "
                     "the whole walk, beyond the scenario's `attempts` (none after an overload "
                     "abort, nor with a servo off)"});
}

void VisitExpect(Expect& e, FieldVisitor& v) {
  std::string outcome = OutcomeName(e.outcome);
  std::string allowed = "an outcome of [outcomes.md](outcomes.md):";
  for (const auto& o : Outcomes()) allowed += std::string(allowed.back() == ':' ? " `" : ", `") + o + "`";
  v.Word("outcome", &outcome, Outcomes(), true, allowed.c_str(),
         {"word", "a trial succeeds when its outcome equals this (or `also`)"});
  e.outcome = OutcomeFromName(outcome);
  std::vector<std::string> also_allowed{"none"};
  for (const auto& o : Outcomes()) also_allowed.push_back(o);
  std::string also = e.has_also ? OutcomeName(e.also) : "none";
  v.Word("also", &also, also_allowed, false, "`none` or an outcome, as `outcome`",
         {"word", "a second outcome that also counts as a success (a generated benchmark's "
                  "`overload_abort`: the leg gave up and is back at stance, no servo off, no "
                  "fall; [benchmark.md](benchmark.md))"});
  e.has_also = also != "none";
  if (e.has_also) e.also = OutcomeFromName(also);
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
