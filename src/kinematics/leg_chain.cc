// Forward kinematics and the Jacobian of a leg's chain. Its inverse kinematics is in
// numeric_ik.cc, closed_form_ik.cc and track_ik.cc, the chains' reading from the URDF in
// urdf_loader.cc.
#include "legi/kinematics/leg_chain.h"

#include <Eigen/Geometry>

namespace legi::kinematics {

LegChain::LegChain(std::string leg, Eigen::Isometry3d mount, std::vector<ChainJoint> joints,
                   Eigen::Isometry3d tip_offset)
    : leg_(std::move(leg)), mount_(mount), joints_(std::move(joints)), tip_offset_(tip_offset) {}

LegFrames LegChain::Frames(const LegVector& q) const {
  LegFrames f;
  Eigen::Isometry3d t = mount_;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    t = t * joints_[i].origin * Eigen::AngleAxisd(q[i], joints_[i].axis);
    f.joint[i] = t;
  }
  f.tip = t * tip_offset_;
  return f;
}

std::array<Eigen::Vector3d, kJointsPerLeg + 2> LegChain::LinkPoints(const LegVector& q) const {
  const LegFrames f = Frames(q);
  std::array<Eigen::Vector3d, kJointsPerLeg + 2> p;
  p[0] = mount_.translation();
  for (int i = 0; i < kJointsPerLeg; ++i) p[i + 1] = f.joint[i].translation();
  p[kJointsPerLeg + 1] = f.tip.translation();
  return p;
}

PerLeg<Eigen::Vector3d> RobotKinematics::Tips(const JointArray& q) const {
  PerLeg<Eigen::Vector3d> tips;
  for (int leg = 0; leg < kLegs; ++leg) tips[leg] = legs_[leg].TipPose(LegSlice(q, leg)).translation();
  return tips;
}

Eigen::Matrix<double, 6, kJointsPerLeg> LegChain::Jacobian(const LegVector& q) const {
  return Jacobian(Frames(q));
}

Eigen::Matrix<double, 6, kJointsPerLeg> LegChain::Jacobian(const LegFrames& f) const {
  Eigen::Matrix<double, 6, kJointsPerLeg> jac;
  Eigen::Vector3d tip = f.tip.translation();
  for (int i = 0; i < kJointsPerLeg; ++i) {
    Eigen::Vector3d z = f.joint[i].linear() * joints_[i].axis;
    jac.block<3, 1>(0, i) = z.cross(tip - f.joint[i].translation());
    jac.block<3, 1>(3, i) = z;
  }
  return jac;
}

LegVector LegChain::Lower() const {
  LegVector v;
  for (int i = 0; i < kJointsPerLeg; ++i) v[i] = joints_[i].lower;
  return v;
}

LegVector LegChain::Upper() const {
  LegVector v;
  for (int i = 0; i < kJointsPerLeg; ++i) v[i] = joints_[i].upper;
  return v;
}

LegVector LegChain::Clamp(const LegVector& q) const { return q.cwiseMax(Lower()).cwiseMin(Upper()); }

}  // namespace legi::kinematics
