#include "legi/kinematics/leg_chain.h"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "legi/common/error.h"

namespace legi::kinematics {

const std::array<const char*, 6>& LegNames() {
  static const std::array<const char*, 6> kNames = {"AR", "BR", "CR", "CL", "BL", "AL"};
  return kNames;
}

const std::array<const char*, kLegJoints>& JointNames() {
  static const std::array<const char*, kLegJoints> kNames = {"coxa", "coxat", "femur", "tibia",
                                                             "tarsus"};
  return kNames;
}

LegChain::LegChain(std::string leg, Eigen::Isometry3d mount, std::vector<ChainJoint> joints,
                   Eigen::Isometry3d tip_offset)
    : leg_(std::move(leg)), mount_(mount), joints_(std::move(joints)), tip_offset_(tip_offset) {}

LegFrames LegChain::Frames(const LegVector& q) const {
  LegFrames f;
  Eigen::Isometry3d t = mount_;
  for (int i = 0; i < kLegJoints; ++i) {
    t = t * joints_[i].origin * Eigen::AngleAxisd(q[i], joints_[i].axis);
    f.joint[i] = t;
  }
  f.tip = t * tip_offset_;
  return f;
}

Eigen::Matrix<double, 6, kLegJoints> LegChain::Jacobian(const LegVector& q) const {
  LegFrames f = Frames(q);
  Eigen::Matrix<double, 6, kLegJoints> jac;
  Eigen::Vector3d tip = f.tip.translation();
  for (int i = 0; i < kLegJoints; ++i) {
    Eigen::Vector3d z = f.joint[i].linear() * joints_[i].axis;
    jac.block<3, 1>(0, i) = z.cross(tip - f.joint[i].translation());
    jac.block<3, 1>(3, i) = z;
  }
  return jac;
}

LegVector LegChain::Lower() const {
  LegVector v;
  for (int i = 0; i < kLegJoints; ++i) v[i] = joints_[i].lower;
  return v;
}

LegVector LegChain::Upper() const {
  LegVector v;
  for (int i = 0; i < kLegJoints; ++i) v[i] = joints_[i].upper;
  return v;
}

LegVector LegChain::Clamp(const LegVector& q) const { return q.cwiseMax(Lower()).cwiseMin(Upper()); }

namespace {

struct Attempt {
  LegVector q;
  double pos_err;
  double dir_err;
  int iterations;
};

// one damped least squares descent; the direction task is used when dir is given
Attempt Descend(const LegChain& chain, const Eigen::Vector3d& target, const Eigen::Vector3d* dir,
                const LegVector& seed, const IkOptions& o) {
  const LegVector lo = chain.Lower(), hi = chain.Upper();
  LegVector q = chain.Clamp(seed);
  Attempt best{q, 1e9, 1e9, 0};
  double best_cost = 1e18;
  for (int it = 0; it <= o.max_iterations; ++it) {
    // task error at q
    LegFrames f = chain.Frames(q);
    Eigen::Vector3d ep = target - f.tip.translation();
    Eigen::Vector3d axis = f.tip.linear().col(0);
    Eigen::Vector3d ed = Eigen::Vector3d::Zero();
    double dir_err = 0;
    if (dir) {
      ed = axis.cross(*dir);
      dir_err = std::atan2(ed.norm(), axis.dot(*dir));
    }
    double cost = ep.squaredNorm() + (o.direction_weight * dir_err) * (o.direction_weight * dir_err);
    if (cost < best_cost) {
      best_cost = cost;
      best = {q, ep.norm(), dir_err, it};
    }
    if (ep.norm() < o.position_tolerance_m && (!dir || dir_err < o.direction_tolerance_rad)) break;
    if (it == o.max_iterations) break;

    // stacked task Jacobian: position rows, then the direction rows (rotation about the
    // tarsus axis itself does not change its direction, so it is projected out)
    Eigen::Matrix<double, 6, kLegJoints> j6 = chain.Jacobian(q);
    Eigen::Matrix<double, 6, kLegJoints> jt;
    Eigen::Matrix<double, 6, 1> e;
    int rows = 3;
    jt.topRows<3>() = j6.topRows<3>();
    e.head<3>() = ep;
    if (dir) {
      Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - axis * axis.transpose();
      jt.bottomRows<3>() = o.direction_weight * proj * j6.bottomRows<3>();
      e.tail<3>() = o.direction_weight * ed;
      rows = 6;
    }
    Eigen::MatrixXd j = jt.topRows(rows);
    Eigen::VectorXd err = e.head(rows);

    // damped least squares step
    Eigen::MatrixXd jjt = j * j.transpose();
    jjt.diagonal().array() += o.damping * o.damping;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(jjt);
    LegVector dq = j.transpose() * ldlt.solve(err);

    // joint-limit avoidance in the null space: push away from limits within the margin
    LegVector grad = LegVector::Zero();
    for (int i = 0; i < kLegJoints; ++i) {
      double to_lo = q[i] - lo[i], to_hi = hi[i] - q[i];
      if (to_lo < o.limit_margin_rad) grad[i] = (o.limit_margin_rad - to_lo);
      if (to_hi < o.limit_margin_rad) grad[i] = -(o.limit_margin_rad - to_hi);
    }
    if (grad.squaredNorm() > 0) {
      Eigen::Matrix<double, kLegJoints, kLegJoints> jpinv_j =
          j.transpose() * ldlt.solve(j);
      dq += (Eigen::Matrix<double, kLegJoints, kLegJoints>::Identity() - jpinv_j) * grad;
    }

    // bounded step, inside the limits
    double m = dq.cwiseAbs().maxCoeff();
    if (m > o.max_step_rad) dq *= o.max_step_rad / m;
    q = chain.Clamp(q + dq);
  }
  return best;
}

}  // namespace

IkResult SolveIk(const LegChain& chain, const Eigen::Vector3d& target_position,
                 const Eigen::Vector3d* target_direction, const LegVector& seed,
                 const IkOptions& options) {
  Eigen::Vector3d dir;
  if (target_direction) dir = target_direction->normalized();
  // position and direction together; if the position cannot be reached that way, position
  // alone (position first, orientation when reachable)
  Attempt a = Descend(chain, target_position, target_direction ? &dir : nullptr, seed, options);
  int iterations = a.iterations;
  if (target_direction && a.pos_err > options.position_tolerance_m) {
    Attempt b = Descend(chain, target_position, nullptr, a.q, options);
    iterations += b.iterations;
    if (b.pos_err + 1e-6 < a.pos_err) {
      Eigen::Vector3d axis = chain.TipPose(b.q).linear().col(0);
      b.dir_err = std::atan2(axis.cross(dir).norm(), axis.dot(dir));
      a = b;
    }
  }
  IkResult r;
  r.q = a.q;
  r.position_error_m = a.pos_err;
  r.direction_error_rad = target_direction ? a.dir_err : 0.0;
  r.iterations = iterations;
  r.converged = a.pos_err < options.position_tolerance_m &&
                (!target_direction || r.direction_error_rad < options.direction_tolerance_rad);
  return r;
}

namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return t;
}

}  // namespace

RobotKinematics RobotKinematics::FromUrdf(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "", "no such file");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ss.str());
  if (!model) throw InputError(path, "", "not a valid URDF (urdfdom could not parse it)");
  if (!model->getRoot() || model->getRoot()->name != "base_link") {
    throw InputError(path, "link base_link", "the root link must be base_link");
  }
  RobotKinematics rk;
  for (const auto& kv : model->links_) {
    if (kv.second->inertial) rk.total_mass_kg_ += kv.second->inertial->mass;
  }
  for (int li = 0; li < 6; ++li) {
    std::string leg = LegNames()[li];
    std::string tip = leg + "_tip";
    urdf::LinkConstSharedPtr link = model->getLink(tip);
    if (!link) throw InputError(path, "link " + tip, "missing");
    // walk from the tip up to the root, then fold fixed joints into their neighbours
    std::vector<urdf::JointConstSharedPtr> up;
    while (link && link->parent_joint) {
      up.push_back(link->parent_joint);
      link = model->getLink(link->parent_joint->parent_link_name);
    }
    std::reverse(up.begin(), up.end());
    Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
    std::vector<ChainJoint> joints;
    for (const auto& j : up) {
      Eigen::Isometry3d origin = pending * ToIsometry(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) {
        pending = origin;
        continue;
      }
      if (j->type != urdf::Joint::REVOLUTE) {
        throw InputError(path, "joint " + j->name, "only revolute and fixed joints are supported");
      }
      if (!j->limits) throw InputError(path, "joint " + j->name, "has no <limit>");
      ChainJoint cj;
      cj.name = j->name;
      cj.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
      cj.lower = j->limits->lower;
      cj.upper = j->limits->upper;
      cj.effort = j->limits->effort;
      cj.velocity = j->limits->velocity;
      if (joints.empty()) {
        mount = origin;
        cj.origin = Eigen::Isometry3d::Identity();
      } else {
        cj.origin = origin;
      }
      joints.push_back(cj);
      pending = Eigen::Isometry3d::Identity();
    }
    if (joints.size() != kLegJoints) {
      throw InputError(path, "leg " + leg,
                       "expected 5 revolute joints, found " + std::to_string(joints.size()));
    }
    for (int k = 0; k < kLegJoints; ++k) {
      std::string want = leg + "_" + JointNames()[k] + "_joint";
      if (joints[k].name != want) {
        throw InputError(path, "joint " + joints[k].name, "expected " + want + " at this place");
      }
    }
    rk.legs_[li] = LegChain(leg, mount, joints, pending);
  }
  return rk;
}

int RobotKinematics::LegIndex(const std::string& name) const {
  for (int i = 0; i < 6; ++i) {
    if (name == LegNames()[i]) return i;
  }
  return -1;
}

}  // namespace legi::kinematics
