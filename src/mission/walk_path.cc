#include "legi/mission/walk_path.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace legi::mission {
namespace {

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool Overlaps(const Interval& o, double shift) const {
    return lo + shift < o.hi && o.lo < hi + shift;
  }
};

// the box's footprint on the floor, body frame: its extent across (y) and along (x) the path
void Footprint(const perception::Box& b, Interval* across, Interval* along) {
  const Eigen::Vector3d f = b.Forward() * b.size_m.x() / 2, l = b.Left() * b.size_m.y() / 2;
  for (double i : {-1.0, 1.0}) {
    for (double j : {-1.0, 1.0}) {
      const Eigen::Vector3d c = b.center_m + i * f + j * l;
      across->Add(c.y());
      along->Add(c.x());
    }
  }
}

// What of the robot, at its stance, lies lower than `height` above the floor, across the path
// (body y): each leg's links (LegChain::LinkPoints, sampled), and the torso when the obstacle
// reaches its underside. A leg carries its bands along as it walks, for its steps stay on its
// line.
std::vector<Interval> LowBands(const kinematics::RobotKinematics& kin, const JointArray& q,
                               double floor_z, double height, double margin) {
  std::vector<Interval> bands;
  for (int leg = 0; leg < kLegs; ++leg) {
    const auto points = kin.leg(leg).LinkPoints(kinematics::LegSlice(q, leg));
    Interval band;
    for (size_t i = 0; i + 1 < points.size(); ++i) {
      for (int k = 0; k <= 20; ++k) {
        const Eigen::Vector3d p = points[i] + (points[i + 1] - points[i]) * (k / 20.0);
        if (p.z() - floor_z <= height + margin) band.Add(p.y());
      }
    }
    if (band.lo <= band.hi) bands.push_back({band.lo - margin, band.hi + margin});
  }
  const Eigen::Vector3d torso = kin.torso_center(), half = kin.torso_half_extents();
  if (torso.z() - half.z() - floor_z <= height + margin) {
    bands.push_back({torso.y() - half.y() - margin, torso.y() + half.y() + margin});
  }
  return bands;
}

bool Clear(const std::vector<Interval>& bands, const Interval& box, double offset) {
  for (const Interval& b : bands) {
    if (b.Overlaps(box, offset)) return false;
  }
  return true;
}

WalkLeg Leg(double x, double y) {
  WalkLeg l;
  l.distance_m = std::hypot(x, y);
  l.direction = Eigen::Vector2d(x, y) / l.distance_m;
  return l;
}

}  // namespace

WalkPath StraightWalk(const scenario::WalkSpec& walk) {
  WalkPath path;
  path.legs = {Leg(walk.distance_m, 0)};
  return path;
}

namespace {

// "the box seen at (x, y) m, h mm high", for the plan's reason
std::string Seen(const perception::Box& box) {
  char text[96];
  std::snprintf(text, sizeof text, "the box seen at (%.2f, %.2f) m, %.0f mm high",
                box.center_m.x(), box.center_m.y(), box.size_m.z() * 1000);
  return text;
}

WalkPath Straight(double distance, const std::string& why) {
  WalkPath path;
  path.legs = {Leg(distance, 0)};
  path.why = "straight: " + why;
  return path;
}

WalkPath NoWay(const std::string& why) {
  WalkPath path;
  path.passable = false;
  path.why = "no way past " + why;
  return path;
}

// aside by `offset`, ahead until the rear legs (and their half stride behind) are past the box
// (its far side at far_x), back to the line over at most walk.look_every_m (what is beyond was
// not seen: the next look plans it) or at the goal
WalkPath Aside(double offset, double far_x, double rear_x, const scenario::WalkSpec& walk,
               const PathMargins& m) {
  WalkPath path;
  path.offset_m = offset;
  const double past = far_x - rear_x + walk.stride_m / 2 + m.past_m;
  path.legs.push_back(Leg(0, offset));
  if (past < walk.distance_m) {
    path.legs.push_back(Leg(past, 0));
    path.legs.push_back(Leg(std::min(walk.distance_m - past, walk.look_every_m), -offset));
  } else {
    path.legs.push_back(Leg(walk.distance_m, 0));
    path.legs.push_back(Leg(0, -offset));
  }
  return path;
}

}  // namespace

WalkPath PlanWalk(const kinematics::RobotKinematics& kin, const JointArray& stance_q,
                  const std::optional<perception::Detection>& look, const scenario::WalkSpec& walk,
                  const scenario::Workspace& seen, const PathMargins& m) {
  if (!look || !look->detected) return Straight(walk.distance_m, "nothing seen ahead");
  const perception::Box& box = look->box;
  Interval across, along;
  Footprint(box, &across, &along);
  // cut by the edge of what perception sees (its passthrough, or the camera's image): the box
  // may go on beyond it
  constexpr double kOn = std::numeric_limits<double>::infinity();
  if (across.lo <= seen.y_min_m + m.edge_m || look->cut_right) across.lo = -kOn;
  if (across.hi >= seen.y_max_m - m.edge_m || look->cut_left) across.hi = kOn;
  if (along.hi >= seen.x_max_m - m.edge_m || look->cut_top) along.hi = kOn;
  // the front feet's and the rear feet's x at the stance (the rear's at most the body's)
  double front_x = -kOn, rear_x = 0;
  for (const Eigen::Vector3d& tip : kin.Tips(stance_q)) {
    front_x = std::max(front_x, tip.x());
    rear_x = std::min(rear_x, tip.x());
  }
  if (along.lo > walk.distance_m + front_x + m.legs_m) {
    return Straight(walk.distance_m, Seen(box) + ", lies beyond the walk's end");
  }
  const double floor_z = box.center_m.z() - box.size_m.z() / 2;
  const std::vector<Interval> bands = LowBands(kin, stance_q, floor_z, box.size_m.z(), m.legs_m);
  if (Clear(bands, across, 0)) return Straight(walk.distance_m, Seen(box) + ", clears the legs");
  char text[160];
  // at the front feet, within half a stride and the margin: a step aside would take them along
  // its face
  if (along.lo < front_x + walk.stride_m / 2 + m.legs_m) {
    std::snprintf(text, sizeof text, ": it is at the front feet, %.2f m ahead of them",
                  along.lo - front_x);
    WalkPath path = NoWay(Seen(box) + text);
    path.at_feet = true;
    return path;
  }
  // the smallest sideways step within the lane that clears it, left or right
  const double most = walk.lane_m - m.lane_m;
  double best = std::numeric_limits<double>::quiet_NaN();
  for (double d = m.step_m; d <= most + 1e-9 && std::isnan(best); d += m.step_m) {
    if (Clear(bands, across, d)) best = d;
    else if (Clear(bands, across, -d)) best = -d;
  }
  if (std::isnan(best)) {
    std::snprintf(text, sizeof text, ", within the lane (%.2f m): it stays in the legs' path",
                  walk.lane_m);
    return NoWay(Seen(box) + text);
  }
  WalkPath path = Aside(best, along.hi, rear_x, walk, m);
  std::snprintf(text, sizeof text, ": %.3f m %s, ahead, back to the line", std::abs(best),
                best > 0 ? "left" : "right");
  path.why = "past " + Seen(box) + text;
  return path;
}

}  // namespace legi::mission
