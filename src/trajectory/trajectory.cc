#include "legi/trajectory/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "legi/trajectory/orientation.h"

namespace legi::trajectory {

namespace {

constexpr int kGridIntervals = 100;     // per segment
constexpr double kLateralShare = 0.5;   // of a_max left to the centripetal part
constexpr double kTangentShare = 0.8;   // of a_max left to speeding up and slowing down
constexpr double kMinLength_m = 1e-9;   // metre: shorter segments only turn the tip
constexpr double kMinAngle_rad = 1e-9;  // radian

// 5-point Gauss-Legendre on [-1, 1]
constexpr double kGaussX[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                               0.5384693101056831, 0.9061798459386640};
constexpr double kGaussW[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                               0.4786286704993665, 0.2369268850561891};

// arc length of the curve between parameters a and b (metre)
double ArcLength(const Bezier& hodograph, double a, double b) {
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double sum = 0;
  for (int k = 0; k < 5; ++k) {
    sum += kGaussW[k] * hodograph.Evaluate(mid + half * kGaussX[k]).norm();
  }
  return half * sum;
}

// curvature at u (1 per metre; infinite where the curve stops)
double Curvature(const Bezier& curve, double u) {
  const Eigen::Vector3d d1 = curve.Derivative(u, 1), d2 = curve.Derivative(u, 2);
  const double speed = d1.norm();
  if (speed < 1e-12) return std::numeric_limits<double>::infinity();
  return d1.cross(d2).norm() / (speed * speed * speed);
}

// the curve for a segment from `start`: pass-through fit, or the paper's equations
FittedCurve CurveFor(const Eigen::Vector3d& start, const Segment& seg) {
  if (!seg.paper_formula) {
    return FitThrough(seg.order, start, seg.end, seg.desired_points, seg.desired_t);
  }
  if (seg.desired_points.size() != seg.desired_t.size()) {
    throw std::invalid_argument("segment " + seg.name + ": desired points and t differ in size");
  }
  if (seg.order == 2 && seg.desired_points.size() == 1) {
    return PaperQuadratic(start, seg.desired_points[0], seg.desired_t[0], seg.end);
  }
  if (seg.order == 3 && seg.desired_points.size() == 2) {
    return PaperCubic(start, seg.desired_points[0], seg.desired_t[0], seg.desired_points[1],
                      seg.desired_t[1], seg.end);
  }
  throw std::invalid_argument("segment " + seg.name +
                              ": the paper's formula needs order 2 with one desired point or "
                              "order 3 with two");
}

// the grid: curve parameters u and the arc length s at each node (s[0] = 0)
void ArcLengthGrid(const Bezier& hodograph, std::vector<double>* u, std::vector<double>* s) {
  u->resize(kGridIntervals + 1);
  s->assign(kGridIntervals + 1, 0.0);
  for (int i = 0; i <= kGridIntervals; ++i) (*u)[i] = double(i) / kGridIntervals;
  for (int i = 0; i < kGridIntervals; ++i) {
    (*s)[i + 1] = (*s)[i] + ArcLength(hodograph, (*u)[i], (*u)[i + 1]);
  }
}

// The progress variable's speed cap at each node and its tangential acceleration. The
// orientation moves with the fraction travelled, so its limits cap the tip's progress too.
struct ProgressLimits {
  double a_cap = 0;
  std::vector<double> v_lim;
};

// a segment that only turns: progress is the turned angle
ProgressLimits TurnLimits(const MotionLimits& limits) {
  ProgressLimits p;
  p.a_cap = limits.alpha_max_radps2;
  p.v_lim.assign(kGridIntervals + 1, limits.w_max_radps);
  return p;
}

// a segment along a curve: progress is the arc length, and the centripetal part v^2 kappa
// stays within its share (kappa: at the nodes and half-nodes)
ProgressLimits PathLimits(const Bezier& curve, const std::vector<double>& u, double length_m,
                          double angle_rad, const MotionLimits& limits) {
  ProgressLimits p;
  double v_cap = limits.v_max_mps;
  p.a_cap = kTangentShare * limits.a_max_mps2;
  if (angle_rad > kMinAngle_rad) {
    v_cap = std::min(v_cap, limits.w_max_radps * length_m / angle_rad);
    p.a_cap = std::min(p.a_cap, limits.alpha_max_radps2 * length_m / angle_rad);
  }
  p.v_lim.resize(kGridIntervals + 1);
  std::vector<double> kappa(kGridIntervals + 1), kappa_mid(kGridIntervals);
  for (int i = 0; i <= kGridIntervals; ++i) kappa[i] = Curvature(curve, u[i]);
  for (int i = 0; i < kGridIntervals; ++i) {
    kappa_mid[i] = Curvature(curve, 0.5 * (u[i] + u[i + 1]));
  }
  for (int i = 0; i <= kGridIntervals; ++i) {
    double k = kappa[i];
    if (i > 0) k = std::max(k, kappa_mid[i - 1]);
    if (i < kGridIntervals) k = std::max(k, kappa_mid[i]);
    double v = v_cap;
    if (k > 0) v = std::min(v, std::sqrt(kLateralShare * limits.a_max_mps2 / k));
    p.v_lim[i] = std::max(v, 1e-4);
  }
  return p;
}

// The fastest profile over progress s within the limits: forward pass (speeding up), backward
// pass (slowing down), at rest at both ends; speed squared is linear in progress between nodes
// (constant acceleration). The speed v and the time t at each node.
void FastestProfile(const std::vector<double>& s, const ProgressLimits& lim,
                    std::vector<double>* v, std::vector<double>* t) {
  const int n = static_cast<int>(s.size()) - 1;
  const double a_cap = lim.a_cap;
  std::vector<double> v2(n + 1);
  for (int i = 0; i <= n; ++i) v2[i] = lim.v_lim[i] * lim.v_lim[i];
  v2[0] = 0;
  v2[n] = 0;
  for (int i = 0; i < n; ++i) {
    v2[i + 1] = std::min(v2[i + 1], v2[i] + 2 * a_cap * (s[i + 1] - s[i]));
  }
  for (int i = n; i > 0; --i) {
    v2[i - 1] = std::min(v2[i - 1], v2[i] + 2 * a_cap * (s[i] - s[i - 1]));
  }
  v->resize(n + 1);
  t->assign(n + 1, 0.0);
  for (int i = 0; i <= n; ++i) (*v)[i] = std::sqrt(std::max(0.0, v2[i]));
  for (int i = 0; i < n; ++i) {
    const double ds = s[i + 1] - s[i], vs = (*v)[i] + (*v)[i + 1];
    (*t)[i + 1] = (*t)[i] + (vs > 0 ? 2 * ds / vs : 0.0);
  }
}

}  // namespace

Trajectory Trajectory::Build(const Eigen::Vector3d& start_position,
                             const Eigen::Quaterniond& start_orientation,
                             const std::vector<Segment>& segments, const MotionLimits& limits) {
  if (!(limits.v_max_mps > 0 && limits.a_max_mps2 > 0 && limits.w_max_radps > 0 &&
        limits.alpha_max_radps2 > 0)) {
    throw std::invalid_argument("Trajectory: motion limits must be positive");
  }
  Trajectory traj;
  traj.limits_ = limits;
  Eigen::Vector3d position = start_position;
  Eigen::Quaterniond orientation = start_orientation.normalized();
  double clock_s = 0;
  for (const Segment& seg : segments) {
    // the curve through the segment's desired points
    PlannedSegment p;
    p.name = seg.name;
    FittedCurve fit = CurveFor(position, seg);
    p.curve = fit.curve;
    p.residual_m = fit.residual_m;
    p.start_orientation = orientation;
    p.end_orientation = seg.end_orientation.normalized();
    p.start_s = clock_s;

    // the grid, the limits of the progress along it and the fastest profile within them
    Profile prof;
    prof.hodograph = p.curve.Hodograph();
    ArcLengthGrid(prof.hodograph, &prof.u, &prof.s);
    p.length_m = prof.s.back();
    prof.angle_rad = ShortArcAngle(p.start_orientation, p.end_orientation);
    prof.axis = ShortArcAxis(p.start_orientation, p.end_orientation);
    ProgressLimits lim;
    if (p.length_m < kMinLength_m) {
      // progress is the turned angle, on the same grid
      prof.rotation_only = true;
      for (int i = 0; i <= kGridIntervals; ++i) prof.s[i] = prof.angle_rad * prof.u[i];
      lim = TurnLimits(limits);
    } else {
      lim = PathLimits(p.curve, prof.u, p.length_m, prof.angle_rad, limits);
    }
    FastestProfile(prof.s, lim, &prof.v, &prof.t);
    p.duration_s = prof.t.back();

    // on to the next segment
    clock_s += p.duration_s;
    position = p.curve.end();
    orientation = p.end_orientation;
    traj.planned_.push_back(std::move(p));
    traj.profiles_.push_back(std::move(prof));
  }
  traj.duration_s_ = clock_s;
  return traj;
}

double Trajectory::max_residual_m() const {
  double r = 0;
  for (const PlannedSegment& p : planned_) r = std::max(r, p.residual_m);
  return r;
}

TipSample Trajectory::Sample(double t) const {
  TipSample out;
  if (planned_.empty()) return out;
  t = std::clamp(t, 0.0, duration_s_);

  // the segment: the last one that starts at or before t (skipping ones of zero duration)
  int k = 0;
  for (int i = 0; i < static_cast<int>(planned_.size()); ++i) {
    if (planned_[i].start_s <= t && (planned_[i].duration_s > 0 || i == 0)) k = i;
  }
  const PlannedSegment& p = planned_[k];
  const Profile& prof = profiles_[k];
  out.segment = k;
  const double tl = std::clamp(t - p.start_s, 0.0, p.duration_s);

  // the grid interval, then progress and its rate under constant acceleration
  const int n = static_cast<int>(prof.t.size()) - 1;
  int i = static_cast<int>(std::upper_bound(prof.t.begin(), prof.t.end(), tl) - prof.t.begin());
  --i;
  i = std::clamp(i, 0, std::max(0, n - 1));
  double progress = prof.s.empty() ? 0.0 : prof.s[i], rate = 0, accel = 0;
  if (n > 0) {
    const double ds = prof.s[i + 1] - prof.s[i];
    accel = ds > 0 ? (prof.v[i + 1] * prof.v[i + 1] - prof.v[i] * prof.v[i]) / (2 * ds) : 0.0;
    const double tau = std::clamp(tl - prof.t[i], 0.0, prof.t[i + 1] - prof.t[i]);
    progress = std::min(prof.s[i] + prof.v[i] * tau + 0.5 * accel * tau * tau, prof.s[i + 1]);
    rate = std::max(0.0, prof.v[i] + accel * tau);
    if (tl >= p.duration_s) {
      progress = prof.s.back();
      rate = 0;
      accel = 0;
    }
  }

  // a segment that only turns the tip
  if (prof.rotation_only) {
    const double frac = prof.angle_rad > 0 ? progress / prof.angle_rad : 1.0;
    out.position = p.curve.end();
    out.orientation = Slerp(p.start_orientation, p.end_orientation, frac);
    out.angular_velocity = prof.axis * rate;
    return out;
  }

  // arc length -> curve parameter: Newton on the interval's arc length
  const double length = p.length_m;
  double u = p.curve.order() > 0 ? prof.u[i] : 0.0;
  if (n > 0) {
    const double ds = prof.s[i + 1] - prof.s[i];
    const double lo = prof.u[i], hi = prof.u[i + 1];
    u = ds > 0 ? lo + (hi - lo) * (progress - prof.s[i]) / ds : lo;
    const Bezier& hodo = prof.hodograph;
    for (int iter = 0; iter < 4; ++iter) {
      const double speed = hodo.Evaluate(u).norm();
      if (speed < 1e-12) break;
      const double f = prof.s[i] + ArcLength(hodo, lo, u) - progress;
      u = std::clamp(u - f / speed, lo, hi);
    }
  }

  // position, velocity and acceleration by the chain rule along the unit tangent
  const Eigen::Vector3d d1 = p.curve.Derivative(u, 1), d2 = p.curve.Derivative(u, 2);
  const double speed = d1.norm();
  out.position = p.curve.Evaluate(u);
  if (speed > 1e-12) {
    const Eigen::Vector3d tangent = d1 / speed;
    const Eigen::Vector3d normal_part = (d2 - d2.dot(tangent) * tangent) / (speed * speed);
    out.velocity = rate * tangent;
    out.acceleration = accel * tangent + rate * rate * normal_part;
  }

  // orientation in step with the fraction of the length travelled
  const double frac = length > 0 ? progress / length : 1.0;
  out.orientation = Slerp(p.start_orientation, p.end_orientation, frac);
  if (length > 0) out.angular_velocity = prof.axis * (prof.angle_rad * rate / length);
  return out;
}

}  // namespace legi::trajectory
