// The closest point of a leg's workspace to a target (see leg_chain.h).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ik_seed.h"
#include "legi/kinematics/leg_chain.h"

namespace legi::kinematics {
namespace {

// the chain with its limits brought in by margin (to the middle of a range narrower than that)
LegChain WithMargin(const LegChain& chain, double margin) {
  std::vector<ChainJoint> joints = chain.joints();
  for (ChainJoint& j : joints) {
    double m = std::min(margin, 0.5 * (j.upper - j.lower));
    j.lower += m;
    j.upper -= m;
  }
  return LegChain(chain.leg(), chain.mount(), joints, chain.tip_offset());
}

// the starts of the distance descents that do not depend on the target, as fractions of each
// joint's range: the middle, then every joint but the coxa (which only rolls the leg's plane)
// at a quarter or three quarters of its range
const std::vector<LegVector>& GridFractions() {
  static const std::vector<LegVector> kGrid = [] {
    std::vector<LegVector> v;
    v.push_back(LegVector::Constant(0.5));
    const double f[2] = {0.25, 0.75};
    for (int k = 0; k < 16; ++k) {
      LegVector q;
      q << 0.5, f[k & 1], f[(k >> 1) & 1], f[(k >> 2) & 1], f[(k >> 3) & 1];
      v.push_back(q);
    }
    return v;
  }();
  return kGrid;
}

// a local minimum of the tip's distance to target over the chain's joint box, from q:
// Levenberg-Marquardt on the position error; a joint at a limit that the error pulls further
// out is held there (taken out of the step), so that the descent slides along the box's faces
// instead of stalling on them
LegVector Closest(const LegChain& chain, const Eigen::Vector3d& target, LegVector q,
                  double* distance_m) {
  using Mat35 = Eigen::Matrix<double, 3, kJointsPerLeg>;
  const LegVector lo = chain.Lower(), hi = chain.Upper();
  const int kIterations = 200;
  const double kMaxStep = 0.3;                      // radian, per iteration and joint
  const double lambda_min = 1e-5, lambda_max = 10;  // metre: damping
  q = chain.Clamp(q);
  LegFrames frames = chain.Frames(q);  // of q, kept from the step that got there
  Eigen::Vector3d e = target - frames.tip.translation();
  double cost = e.squaredNorm();
  double lambda = 0.02;
  for (int it = 0; it < kIterations; ++it) {
    // the descent direction, with the joints held at their limits taken out
    Mat35 j = chain.Jacobian(frames).topRows<3>();
    LegVector g = j.transpose() * e;
    for (int i = 0; i < kJointsPerLeg; ++i) {
      if ((q[i] <= lo[i] && g[i] < 0) || (q[i] >= hi[i] && g[i] > 0)) j.col(i).setZero();
    }
    Eigen::Matrix3d jjt = j * j.transpose();
    jjt.diagonal().array() += lambda * lambda;
    LegVector dq = j.transpose() * jjt.ldlt().solve(e);

    // bounded step, inside the box; kept only when it brings the tip closer
    double m = dq.cwiseAbs().maxCoeff();
    if (m < 1e-12) break;
    if (m > kMaxStep) dq *= kMaxStep / m;
    LegVector qn = chain.Clamp(q + dq);
    LegFrames fn = chain.Frames(qn);
    Eigen::Vector3d en = target - fn.tip.translation();
    if (en.squaredNorm() < cost) {
      double moved = (qn - q).cwiseAbs().maxCoeff();
      q = qn;
      frames = fn;
      e = en;
      cost = en.squaredNorm();
      lambda = std::max(lambda_min, 0.5 * lambda);
      if (moved < 1e-10) break;
    } else {
      lambda *= 4;
      if (lambda > lambda_max) break;
    }
  }
  *distance_m = std::sqrt(cost);
  return q;
}

}  // namespace

ReachResult NearestReachable(const LegChain& chain, const Eigen::Vector3d& target,
                             const Eigen::Vector3d* preferred_direction,
                             const ReachOptions& options) {
  const LegChain inner = WithMargin(chain, options.limit_margin_rad);
  Eigen::Vector3d dir;
  if (preferred_direction) dir = preferred_direction->normalized();
  const Eigen::Vector3d* d = preferred_direction ? &dir : nullptr;

  // the starts, none of them from the preferred direction (the point does not depend on it):
  // closed-form guesses with the tarsus straight down, then pointing from the coxat joint at
  // the target (the leg stretched towards it), then the grid
  std::vector<LegVector> starts;
  LegVector guess;
  if (internal::AnalyticIkSeed(inner, target, nullptr, &guess)) starts.push_back(guess);
  const Eigen::Vector3d coxat = inner.Frames(LegVector::Zero()).joint[1].translation();
  if ((target - coxat).norm() > 1e-9) {
    Eigen::Vector3d towards = (target - coxat).normalized();
    if (internal::AnalyticIkSeed(inner, target, &towards, &guess)) starts.push_back(guess);
  }
  const LegVector lo = inner.Lower(), range = inner.Upper() - inner.Lower();
  for (const LegVector& f : GridFractions()) starts.push_back(lo + range.cwiseProduct(f));

  // the closest of the descents' ends; the first of equally close ones (within a nanometre)
  ReachResult r;
  r.distance_m = HUGE_VAL;
  for (const LegVector& s : starts) {
    double dist;
    LegVector q = Closest(inner, target, s, &dist);
    if (dist + 1e-9 < r.distance_m) {
      r.q = q;
      r.distance_m = dist;
    }
    if (r.distance_m < options.tolerance_m) break;  // reached: nothing is closer
  }
  r.reachable = r.distance_m < options.tolerance_m;
  r.point = r.reachable ? target : Eigen::Vector3d(inner.TipPose(r.q).translation());

  // reachable: a configuration with the tarsus along the preferred direction when there is one
  if (r.reachable && d) {
    IkResult ik = SolveIk(inner, target, d, r.q);
    if (ik.position_error_m < options.tolerance_m) r.q = ik.q;
    Eigen::Vector3d axis = inner.TipPose(r.q).linear().col(0);
    r.direction_reached = std::atan2(axis.cross(dir).norm(), axis.dot(dir)) < 1e-3;
  }
  return r;
}

}  // namespace legi::kinematics
