// Prioritised damped least squares IK for trajectory tracking (see leg_chain.h).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "legi/kinematics/leg_chain.h"

namespace legi::kinematics {
namespace {

using Mat35 = Eigen::Matrix<double, 3, kJointsPerLeg>;
using Mat55 = Eigen::Matrix<double, kJointsPerLeg, kJointsPerLeg>;
using Jacobian6 = Eigen::Matrix<double, 6, kJointsPerLeg>;
using Locks = Eigen::Matrix<bool, kJointsPerLeg, 1>;

// metre: the lower tasks may leave the tip this far from the target, or no further than the
// position step alone leaves it where that is further. Their step leaves the position task's
// null space only at second order, and the next iteration's position step takes that back; a
// bound of zero would stall the direction task wherever the tip is already on its target,
// and a slack on top of the position step's error would let the error creep at the edge of
// the workspace, where the position step cannot take it back.
constexpr double kPositionSlack = 2e-4;
constexpr int kBacktracks = 6;

// damped pseudo-inverse of a 3 x 5 matrix
Eigen::Matrix<double, kJointsPerLeg, 3> DampedPinv(const Mat35& j, double damping) {
  Eigen::Matrix3d jjt = j * j.transpose();
  jjt.diagonal().array() += damping * damping;
  return j.transpose() * jjt.ldlt().solve(Eigen::Matrix3d::Identity());
}

// the joint range less the margins kept from the limits
struct Range {
  LegVector lo, hi;
};

// `to` within the range, except that a joint already outside it (at `from`) may stay there but
// is never pushed further out; and within the joint limits
LegVector ClampStep(const LegChain& chain, const Range& range, const LegVector& from,
                    const LegVector& to) {
  LegVector out = to;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    out[i] = std::clamp(to[i], std::min(range.lo[i], from[i]), std::max(range.hi[i], from[i]));
  }
  return chain.Clamp(out);
}

double TipError(const LegChain& chain, const Eigen::Vector3d& target, const LegVector& q) {
  return (target - chain.TipPose(q).translation()).norm();
}

// one iteration's step: the position task's, and the lower tasks' (direction, posture) in its
// null space
struct TaskSteps {
  LegVector position = LegVector::Zero();
  LegVector lower = LegVector::Zero();
};

// The tasks' steps at q (tip error ep, tarsus axis; dir: the unit target direction or null),
// with the locked joints taken out of every task.
TaskSteps SolveTasks(const Jacobian6& j6, const Locks& locked, const Eigen::Vector3d& ep,
                     const Eigen::Vector3d& axis, const Eigen::Vector3d* dir, const LegVector& q,
                     double damping, const Posture* posture) {
  Jacobian6 j = j6;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    if (locked[i]) j.col(i).setZero();
  }
  TaskSteps s;
  // primary task: position
  Mat35 jp = j.topRows<3>();
  Eigen::Matrix<double, kJointsPerLeg, 3> jp_pinv = DampedPinv(jp, damping);
  s.position = jp_pinv * ep;
  Mat55 null = Mat55::Identity() - jp_pinv * jp;
  // secondary task: the tarsus direction, in the null space of the position task. More
  // damping: its Jacobian is in radian per radian, and near the stretched (singular)
  // configurations its null-space projection is ill conditioned
  if (dir) {
    Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - axis * axis.transpose();
    Mat35 jd = proj * j.bottomRows<3>();
    Eigen::Vector3d ed = axis.cross(*dir);
    Mat35 jdn = jd * null;
    Eigen::Matrix<double, kJointsPerLeg, 3> jdn_pinv = DampedPinv(jdn, 5 * damping);
    s.lower = jdn_pinv * (ed - jd * s.position);
    // what the direction task leaves free (it is damped: where it is ill conditioned, that
    // is most of the position task's null space)
    null = (Mat55::Identity() - jdn_pinv * jdn) * null;
  }
  // lowest task: the posture, a pull towards the reference configuration, scaled down as a
  // whole (not per joint, which would turn it off the way to the reference) to its bound
  if (posture) {
    LegVector pull = posture->gain * (posture->q - q);
    for (int i = 0; i < kJointsPerLeg; ++i) {
      if (locked[i]) pull[i] = 0;
    }
    const double largest = pull.cwiseAbs().maxCoeff();
    if (largest > posture->max_step_rad) pull *= posture->max_step_rad / largest;
    s.lower += null * pull;
  }
  return s;
}

// The step at q. A joint held at its (margin) limit that the step would push further is taken
// out of every task and the step solved again: clamping alone makes the solution chatter at
// the edge of the workspace.
TaskSteps LockedStep(const Jacobian6& j6, const Eigen::Vector3d& ep, const Eigen::Vector3d& axis,
                     const Eigen::Vector3d* dir, const LegVector& q, const Range& range,
                     double damping, const Posture* posture) {
  Locks locked = Locks::Constant(false);
  TaskSteps s;
  for (int pass = 0; pass < kJointsPerLeg; ++pass) {
    s = SolveTasks(j6, locked, ep, axis, dir, q, damping, posture);
    bool changed = false;
    LegVector dq = s.position + s.lower;
    for (int i = 0; i < kJointsPerLeg; ++i) {
      bool at_lo = q[i] <= range.lo[i] + 1e-9 && dq[i] < 0;
      bool at_hi = q[i] >= range.hi[i] - 1e-9 && dq[i] > 0;
      if (!locked[i] && (at_lo || at_hi)) {
        locked[i] = true;
        changed = true;
      }
    }
    if (!changed) break;
  }
  for (int i = 0; i < kJointsPerLeg; ++i) {
    if (locked[i]) s.position[i] = s.lower[i] = 0;
  }
  return s;
}

// The configuration after the step from q: the position task first; the lower tasks' step is
// halved until the tip ends within the slack or no further off than the position step alone
// leaves it, or dropped.
LegVector TakeStep(const LegChain& chain, const Eigen::Vector3d& target, const Range& range,
                   const LegVector& q, const TaskSteps& s) {
  const LegVector q_position = ClampStep(chain, range, q, q + s.position);
  if (s.lower.squaredNorm() > 0) {
    const double bound = std::max(TipError(chain, target, q_position), kPositionSlack);
    double alpha = 1.0;
    for (int b = 0; b <= kBacktracks; ++b, alpha *= 0.5) {
      LegVector candidate = ClampStep(chain, range, q, q + s.position + alpha * s.lower);
      if (TipError(chain, target, candidate) <= bound) return candidate;
    }
  }
  return q_position;
}

}  // namespace

IkResult TrackIk(const LegChain& chain, const Eigen::Vector3d& target,
                 const Eigen::Vector3d* target_direction, const LegVector& previous,
                 int iterations, double damping, const Posture* posture) {
  // radian: a step smaller than this ends the iteration (the next ones would be smaller still);
  // a servo's resolution is 1.5e-3 rad. Most of a stance's calls settle after one step.
  constexpr double kSettledStepRad = 1e-10;
  Eigen::Vector3d dir = target_direction ? target_direction->normalized() : Eigen::Vector3d::Zero();
  const Eigen::Vector3d* d = target_direction ? &dir : nullptr;
  // keep a margin from the limits: a leg stretched onto its tibia limit (straight) is singular
  // along itself, and damped least squares could not bend it back; elsewhere a small one. A
  // joint already inside a margin may stay there but is never pushed further in.
  LegVector margin = LegVector::Constant(0.01);  // radian
  margin[3] = 0.05;                              // tibia
  const Range range{chain.Lower() + margin, chain.Upper() - margin};
  LegVector q = chain.Clamp(previous);
  IkResult r;
  int last = iterations;
  for (int it = 0; it <= last; ++it) {
    // errors at q
    LegFrames f = chain.Frames(q);
    Eigen::Vector3d ep = target - f.tip.translation();
    Eigen::Vector3d axis = f.tip.linear().col(0);
    r.q = q;
    r.position_error_m = ep.norm();
    r.direction_error_rad = target_direction ? std::atan2(axis.cross(dir).norm(), axis.dot(dir)) : 0;
    r.iterations = it;
    if (it == last) break;

    const TaskSteps s = LockedStep(chain.Jacobian(f), ep, axis, d, q, range, damping, posture);
    const LegVector next = TakeStep(chain, target, range, q, s);
    if ((next - q).cwiseAbs().maxCoeff() < kSettledStepRad) last = it + 1;  // errors at next, then done
    q = next;
  }
  r.converged = r.position_error_m < 1e-4 && (!target_direction || r.direction_error_rad < 1e-3);
  return r;
}

}  // namespace legi::kinematics
