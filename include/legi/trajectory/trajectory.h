// Tip trajectories: a sequence of Bezier segments (each fitted through its desired points) with
// Slerp orientation, timed so that the tip's speed and acceleration stay within limits.
//
// Every segment starts and ends at rest (so corners between segments are safe); along a
// segment the tip follows its arc length with the fastest profile that keeps |v| <= v_max and
// |a| <= a_max, the centripetal part included. Orientation moves by Slerp in step with the
// fraction of the segment's length travelled (or alone, for a segment that only turns the tip).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "legi/trajectory/bezier.h"

namespace legi::trajectory {

struct MotionLimits {
  double v_max_mps = 0.2;          // metre per second: tip speed
  double a_max_mps2 = 1.0;         // metre per second squared: tip acceleration (whole vector)
  double w_max_radps = 1.5;        // radian per second: tip angular speed
  double alpha_max_radps2 = 6.0;   // radian per second squared: tip angular acceleration
};

// One movement, as a behaviour lists it (plain data). The segment starts where the previous one
// ended (or at the trajectory's start) and ends at `end`; its curve of `order` passes through
// `desired_points` at `desired_t` (general fit, or the paper's equations 3 to 5).
struct Segment {
  std::string name;                                // label for logs, e.g. "to_safe"
  int order = 2;                                   // Bezier order, >= 1
  Eigen::Vector3d end = Eigen::Vector3d::Zero();   // metre
  std::vector<Eigen::Vector3d> desired_points;     // metre
  std::vector<double> desired_t;                   // curve parameter of each, in (0, 1)
  Eigen::Quaterniond end_orientation = Eigen::Quaterniond::Identity();  // tip at the end
  bool paper_formula = false;  // order 2 with one point (eq. 3), order 3 with two (eqs. 4, 5)
};

// A segment made concrete: its curve, timing and orientation.
struct PlannedSegment {
  std::string name;
  Bezier curve;
  double residual_m = 0;  // metre: how far the curve misses its desired points
  double length_m = 0;    // metre: arc length
  double start_s = 0;     // second: start time within the trajectory
  double duration_s = 0;  // second
  Eigen::Quaterniond start_orientation = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond end_orientation = Eigen::Quaterniond::Identity();
};

struct TipSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // metre
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // metre per second
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();      // metre per second squared
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // radian per second, world frame
  int segment = 0;                                             // index of the segment
};

class Trajectory {
 public:
  // throws std::invalid_argument on a bad segment (order, sizes, t) or non-positive limits
  static Trajectory Build(const Eigen::Vector3d& start_position,
                          const Eigen::Quaterniond& start_orientation,
                          const std::vector<Segment>& segments,
                          const MotionLimits& limits = MotionLimits());

  double duration() const { return duration_s_; }  // second
  // the tip at time t (second; clamped to [0, duration])
  TipSample Sample(double t) const;

  const std::vector<PlannedSegment>& segments() const { return planned_; }
  double max_residual_m() const;  // metre: worst pass-through residual over the segments
  const MotionLimits& limits() const { return limits_; }

 private:
  // the timing of one segment on a grid of curve parameters: arc length, speed and time at
  // each node (progress is arc length, or the turned angle for a segment that only turns)
  struct Profile {
    bool rotation_only = false;
    double angle_rad = 0;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    std::vector<double> u, s, v, t;
    Bezier hodograph;  // the curve's derivative, for the arc length at a sample
  };

  MotionLimits limits_;
  std::vector<PlannedSegment> planned_;
  std::vector<Profile> profiles_;
  double duration_s_ = 0;
};

}  // namespace legi::trajectory
