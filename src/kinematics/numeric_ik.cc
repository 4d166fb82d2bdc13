// Numeric inverse kinematics: damped least squares descents from a seed, and SolveIk, which
// tries the closed-form solutions (closed_form_ik.cc) first and restart seeds last.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "ik_seed.h"
#include "legi/kinematics/leg_chain.h"

namespace legi::kinematics {
namespace {

struct Attempt {
  LegVector q;
  double pos_err;
  double dir_err;
  int iterations;
};

// task error at q: position (3) then weighted direction (3, when dir is given)
struct TaskState {
  LegFrames frames;
  Eigen::Vector3d ep, ed, axis;
  double pos_err = 0, dir_err = 0, cost = 0;
};

TaskState Evaluate(const LegChain& chain, const Eigen::Vector3d& target, const Eigen::Vector3d* dir,
                   const LegVector& q, const IkOptions& o) {
  TaskState s;
  s.frames = chain.Frames(q);
  s.ep = target - s.frames.tip.translation();
  s.axis = s.frames.tip.linear().col(0);
  s.ed.setZero();
  s.pos_err = s.ep.norm();
  if (dir) {
    s.ed = s.axis.cross(*dir);
    s.dir_err = std::atan2(s.ed.norm(), s.axis.dot(*dir));
  }
  double wd = o.direction_weight * s.dir_err;
  s.cost = s.ep.squaredNorm() + wd * wd;
  return s;
}

bool Done(const TaskState& s, const Eigen::Vector3d* dir, const IkOptions& o) {
  return s.pos_err < o.position_tolerance_m && (!dir || s.dir_err < o.direction_tolerance_rad);
}

// one damped least squares descent (Levenberg-Marquardt damping schedule: the damping shrinks
// while steps reduce the error and grows when one does not); the direction task is used when
// dir is given
template <int kRows>
Attempt Descend(const LegChain& chain, const Eigen::Vector3d& target, const Eigen::Vector3d* dir,
                const LegVector& seed, const IkOptions& o) {
  using TaskJac = Eigen::Matrix<double, kRows, kJointsPerLeg>;
  using TaskVec = Eigen::Matrix<double, kRows, 1>;
  using TaskMat = Eigen::Matrix<double, kRows, kRows>;
  using JointMat = Eigen::Matrix<double, kJointsPerLeg, kJointsPerLeg>;
  const LegVector lo = chain.Lower(), hi = chain.Upper();
  LegVector q = chain.Clamp(seed);
  TaskState s = Evaluate(chain, target, dir, q, o);
  double lambda = o.damping;
  const double lambda_min = 1e-3 * o.damping, lambda_max = 1e3 * o.damping;
  int it = 0;
  for (; it < o.max_iterations && !Done(s, dir, o); ++it) {
    // stacked task Jacobian: position rows, then the direction rows (rotation about the
    // tarsus axis itself does not change its direction, so it is projected out)
    Eigen::Matrix<double, 6, kJointsPerLeg> j6 = chain.Jacobian(q);
    TaskJac j;
    TaskVec e;
    j.template topRows<3>() = j6.topRows<3>();
    e.template head<3>() = s.ep;
    if constexpr (kRows == 6) {
      Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - s.axis * s.axis.transpose();
      j.template bottomRows<3>() = o.direction_weight * proj * j6.bottomRows<3>();
      e.template tail<3>() = o.direction_weight * s.ed;
    }

    // damped least squares step
    TaskMat jjt = j * j.transpose();
    jjt.diagonal().array() += lambda * lambda;
    Eigen::LDLT<TaskMat> ldlt(jjt);
    LegVector dq = j.transpose() * ldlt.solve(e);

    // joint-limit avoidance in the null space: push away from limits within the margin
    LegVector grad = LegVector::Zero();
    for (int i = 0; i < kJointsPerLeg; ++i) {
      double to_lo = q[i] - lo[i], to_hi = hi[i] - q[i];
      if (to_lo < o.limit_margin_rad) grad[i] = (o.limit_margin_rad - to_lo);
      if (to_hi < o.limit_margin_rad) grad[i] = -(o.limit_margin_rad - to_hi);
    }
    if (grad.squaredNorm() > 0) {
      JointMat jpinv_j = j.transpose() * ldlt.solve(j);
      dq += (JointMat::Identity() - jpinv_j) * grad;
    }

    // bounded step, inside the limits; kept only when it lowers the error
    double m = dq.cwiseAbs().maxCoeff();
    if (m > o.max_step_rad) dq *= o.max_step_rad / m;
    LegVector qn = chain.Clamp(q + dq);
    TaskState sn = Evaluate(chain, target, dir, qn, o);
    if (sn.cost < s.cost) {
      q = qn;
      s = sn;
      lambda = std::max(lambda_min, 0.5 * lambda);
    } else {
      lambda = std::min(lambda_max, 4 * lambda);
      if (lambda >= lambda_max) { ++it; break; }
    }
  }
  return {q, s.pos_err, dir ? s.dir_err : 0.0, it};
}

Attempt DescendTask(const LegChain& chain, const Eigen::Vector3d& target,
                    const Eigen::Vector3d* dir, const LegVector& seed, const IkOptions& o) {
  return dir ? Descend<6>(chain, target, dir, seed, o) : Descend<3>(chain, target, dir, seed, o);
}

// position first, then direction: is a better than b
bool Better(const Attempt& a, const Attempt& b, bool use_dir, const IkOptions& o) {
  bool a_ok = a.pos_err < o.position_tolerance_m, b_ok = b.pos_err < o.position_tolerance_m;
  if (a_ok != b_ok) return a_ok;
  if (a_ok && use_dir) return a.dir_err < b.dir_err;
  return a.pos_err + 1e-9 < b.pos_err;
}

// restart seeds spread over the joint ranges (deterministic)
const std::vector<LegVector>& RestartFractions() {
  static const std::vector<LegVector> kSeeds = [] {
    std::vector<LegVector> v;
    // fractions of each joint's range
    const double f[][5] = {{0.5, 0.5, 0.7, 0.5, 0.5}, {0.5, 0.5, 0.3, 0.8, 0.3},
                           {0.5, 0.5, 0.8, 0.2, 0.7}, {0.5, 0.2, 0.5, 0.5, 0.5},
                           {0.5, 0.8, 0.5, 0.5, 0.5}, {0.3, 0.5, 0.2, 0.3, 0.8},
                           {0.7, 0.5, 0.2, 0.3, 0.2}, {0.5, 0.5, 0.9, 0.9, 0.5}};
    for (const auto& r : f) v.push_back((LegVector() << r[0], r[1], r[2], r[3], r[4]).finished());
    return v;
  }();
  return kSeeds;
}

}  // namespace

namespace internal {

IkResult SolveIkFrom(const LegChain& chain, const Eigen::Vector3d& target_position,
                     const Eigen::Vector3d* d, const LegVector& seed, const IkOptions& options) {
  Attempt a = DescendTask(chain, target_position, d, seed, options);
  int iterations = a.iterations;
  if (d && a.pos_err > options.position_tolerance_m) {
    Attempt b = DescendTask(chain, target_position, nullptr, a.q, options);
    iterations += b.iterations;
    if (b.pos_err + 1e-6 < a.pos_err) {
      Eigen::Vector3d axis = chain.TipPose(b.q).linear().col(0);
      b.dir_err = std::atan2(axis.cross(*d).norm(), axis.dot(*d));
      a = b;
    }
  }
  IkResult r;
  r.q = a.q;
  r.position_error_m = a.pos_err;
  r.direction_error_rad = d ? a.dir_err : 0.0;
  r.iterations = iterations;
  r.converged = a.pos_err < options.position_tolerance_m &&
                (!d || a.dir_err < options.direction_tolerance_rad);
  return r;
}

}  // namespace internal

IkResult SolveIk(const LegChain& chain, const Eigen::Vector3d& target_position,
                 const Eigen::Vector3d* target_direction, const LegVector& seed,
                 const IkOptions& options) {
  Eigen::Vector3d dir;
  if (target_direction) dir = target_direction->normalized();
  const Eigen::Vector3d* d = target_direction ? &dir : nullptr;
  const LegVector lo = chain.Lower(), range = chain.Upper() - chain.Lower();
  int iterations = 0;
  auto attempt = [&](const LegVector& from) {
    IkResult a = internal::SolveIkFrom(chain, target_position, d, from, options);
    iterations += a.iterations;
    return a;
  };
  auto better = [&](const IkResult& a, const IkResult& b) {
    Attempt x{a.q, a.position_error_m, a.direction_error_rad, 0};
    Attempt y{b.q, b.position_error_m, b.direction_error_rad, 0};
    return Better(x, y, d != nullptr, options);
  };
  if (options.analytic_seed) {
    // the seed, when it already solves the task
    const LegVector q0 = chain.Clamp(seed);
    TaskState s0 = Evaluate(chain, target_position, d, q0, options);
    if (Done(s0, d, options)) {
      IkResult r;
      r.q = q0;
      r.position_error_m = s0.pos_err;
      r.direction_error_rad = s0.dir_err;
      r.converged = true;
      return r;
    }
    // the closed-form solutions, the nearest the seed first, each polished by a few damped
    // least squares iterations
    internal::Candidates candidates =
        internal::ClosedFormCandidates(chain, target_position, d, s0.frames);
    // insertion sort: stable, and no buffer as std::stable_sort takes
    auto distance = [&](const LegVector& a) { return (a - q0).squaredNorm(); };
    for (int i = 1; i < candidates.n; ++i) {
      for (int j = i; j > 0 && distance(candidates.q[j]) < distance(candidates.q[j - 1]); --j) {
        std::swap(candidates.q[j], candidates.q[j - 1]);
      }
    }
    IkOptions polish = options;
    polish.max_iterations = std::min(options.max_iterations, 10);
    for (int i = 0; i < candidates.n; ++i) {
      const LegVector& c = candidates.q[i];
      IkResult a = internal::SolveIkFrom(chain, target_position, d, c, polish);
      iterations += a.iterations;
      if (a.converged) {
        a.iterations = iterations;
        return a;
      }
    }
  }
  // from the seed, then from restart seeds until one converges
  IkResult best = attempt(seed);
  for (size_t k = 0; k < RestartFractions().size() && !best.converged; ++k) {
    LegVector from = lo + range.cwiseProduct(RestartFractions()[k]);
    IkResult a = attempt(from);
    if (better(a, best)) best = a;
  }
  best.iterations = iterations;
  return best;
}

}  // namespace legi::kinematics
