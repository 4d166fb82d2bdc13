#include "legi/legipulation/sequence.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace legi::legipulation {

double SideSign(int leg) { return leg >= 3 ? 1.0 : -1.0; }

Eigen::Quaterniond TipDown() {
  // rotating the tarsus x axis by +90 deg about y points it along -z
  return Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
}

std::vector<int> ChooseLegs(scenario::LegChoice choice, const scenario::BehaviourSpec& b,
                            const ObstacleView& o, const PerLeg<bool>& unusable) {
  using scenario::LegChoice;
  std::vector<int> legs;
  if (b.both_legs || choice == LegChoice::kBoth) {
    legs = {kLegAR, kLegAL};
  } else if (choice == LegChoice::kAL) {
    legs = {kLegAL};
  } else if (choice == LegChoice::kAR) {
    legs = {kLegAR};
  } else {
    // auto: sweep the obstacle towards the side it already leans to, from the other side (or,
    // own_side, act on it from its own side); the other front leg when that one cannot
    const bool right = o.center_m.y() <= 0;
    int first = right != b.own_side ? kLegAL : kLegAR;
    int other = first == kLegAL ? kLegAR : kLegAL;
    legs = {unusable[first] ? other : first};
  }
  for (int leg : legs) {
    if (unusable[leg]) return {};
  }
  return legs;
}

Eigen::Vector3d KeyPointFor(const scenario::BehaviourSpec& b, int leg, const ObstacleView& o) {
  int k = b.key_point - 1;
  if (SideSign(leg) > 0) return o.key_points_m[k];
  // mirrored for a right leg: its own side face is the right one
  const auto& kp = o.key_points_m;
  switch (k) {
    case 2: return kp[3];
    case 3: return kp[2];
    case 4: return kp[2] + (kp[4] - kp[3]);  // right back centre
    default: return kp[k];
  }
}

LegPlan BuildLegPlan(const scenario::BehaviourSpec& b, int leg, const ObstacleView& o,
                     const Eigen::Vector3d& tip_start, const trajectory::MotionLimits& limits,
                     const ReachFn& reach) {
  LegPlan plan;
  plan.leg = leg;
  plan.key_point_m = KeyPointFor(b, leg, o);
  const double side = SideSign(leg);
  auto point = [&](const std::string& name) {
    const scenario::PointSpec& p = b.points.at(name);
    Eigen::Vector3d off(p.offset_m.x(), side * p.offset_m.y(), p.offset_m.z());
    Eigen::Vector3d at = off;
    switch (p.from) {
      case scenario::PointSpec::From::kKey: at = plan.key_point_m + off; break;
      case scenario::PointSpec::From::kBody: at = off; break;
      case scenario::PointSpec::From::kStart: at = tip_start + off; break;
    }
    return reach ? reach(at) : at;
  };
  std::vector<trajectory::Segment> segments;
  for (const auto& s : b.segments) {
    trajectory::Segment seg;
    seg.name = s.name;
    seg.order = s.order;
    seg.end = point(s.to);
    for (const auto& t : s.through) {
      seg.desired_points.push_back(point(t.point));
      seg.desired_t.push_back(t.t);
    }
    seg.end_orientation = TipDown();
    seg.paper_formula = s.paper_formula;
    segments.push_back(seg);
  }
  plan.trajectory = trajectory::Trajectory::Build(tip_start, TipDown(), segments, limits);
  return plan;
}

trajectory::Trajectory ReturnToStance(const Eigen::Vector3d& from, const Eigen::Vector3d& stance_tip,
                                      const trajectory::MotionLimits& limits, double lift_m,
                                      const Eigen::Vector3d* mount, double bow_m,
                                      const Eigen::Vector3d& back_off) {
  // (back off,) straight up, then a quadratic over to a point above the stance tip, then down
  // onto it
  std::vector<trajectory::Segment> segs;
  Eigen::Vector3d start = from;
  if (back_off.norm() > 1e-3) {
    trajectory::Segment b;
    b.name = "back_off";
    b.order = 1;
    b.end = start = from + back_off;
    segs.push_back(b);
  }
  Eigen::Vector3d up = start + Eigen::Vector3d(0, 0, lift_m);
  Eigen::Vector3d above = stance_tip + Eigen::Vector3d(0, 0, lift_m);
  segs.resize(segs.size() + 3);
  trajectory::Segment* rs = &segs[segs.size() - 3];
  rs[0].name = "return_up";
  rs[0].order = 1;
  rs[0].end = up;
  rs[1].name = "return_over";
  rs[1].order = 2;
  rs[1].end = above;
  Eigen::Vector3d mid = 0.5 * (up + above) + Eigen::Vector3d(0, 0, 0.02);
  if (mount) {
    Eigen::Vector3d out(mid.x() - mount->x(), mid.y() - mount->y(), 0);
    if (out.norm() > 1e-6) mid += bow_m * out.normalized();
  }
  rs[1].desired_points = {mid};
  rs[1].desired_t = {0.5};
  rs[2].name = "return_down";
  rs[2].order = 1;
  rs[2].end = stance_tip;
  for (auto& s : segs) s.end_orientation = TipDown();
  return trajectory::Trajectory::Build(from, TipDown(), segs, limits);
}

std::optional<OverloadEvent> OverloadMonitor::Check(double time_s,
                                                    const JointArray& readings,
                                                    const std::vector<int>& legs) const {
  for (int leg : legs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      int k = JointIndex(leg, j);
      if (std::abs(readings[k]) >= threshold_[j]) {
        return OverloadEvent{time_s, k, readings[k], threshold_[j]};
      }
    }
  }
  return std::nullopt;
}

double OverloadMonitor::LoadRatio(const JointArray& readings,
                                  const std::vector<int>& legs) const {
  double ratio = 0;
  for (int leg : legs) {
    for (int j = 0; j < kJointsPerLeg; ++j) ratio = std::max(ratio, std::abs(readings[JointIndex(leg, j)]) / threshold_[j]);
  }
  return ratio;
}

}  // namespace legi::legipulation
