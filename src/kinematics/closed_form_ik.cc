// Closed-form inverse kinematics of a leg of the robot's shape (ik_seed.h): the guess SolveIk
// and the reach search start from, and the exact solutions SolveIk tries before any descent.
#include <algorithm>
#include <cmath>

#include "ik_seed.h"
#include "legi/kinematics/leg_chain.h"

namespace legi::kinematics {
namespace {

// angle of v about the unit axis a, from e1 towards e2 = a x e1
double AngleIn(const Eigen::Vector3d& v, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2) {
  return std::atan2(v.dot(e2), v.dot(e1));
}

double Wrap(double a) { return std::remainder(a, 2 * M_PI); }  // to [-pi, pi]

constexpr double kEps = 1e-9;  // what is smaller than this in the shape's tests is zero

// the shape AnalyticIkSolutions needs (ik_seed.h): the coxat joint on the coxa axis and square
// to it, the pitch joints about one axis square to the coxat axis, every link offset in their
// plane
bool RobotShaped(const std::vector<ChainJoint>& jt, const Eigen::Isometry3d& tip_off) {
  // coxa axis a0, coxat axis b1 (both in the coxa joint's frame), the pitch axis ac (in the
  // coxat joint's frame) and a (in the pitch joints' own frames)
  const Eigen::Vector3d a0 = jt[0].axis, a1 = jt[1].axis, a = jt[2].axis;
  const Eigen::Vector3d b1 = jt[1].origin.linear() * a1;
  const Eigen::Vector3d ac = jt[2].origin.linear() * a;
  bool shape = jt[1].origin.translation().cross(a0).norm() < kEps &&
               std::abs(b1.dot(a0)) < kEps && std::abs(ac.dot(a1)) < kEps &&
               std::abs(ac.dot(jt[2].origin.translation())) < kEps &&
               std::abs(a.dot(tip_off.translation())) < kEps &&
               std::abs(a.dot(tip_off.linear().col(0))) < kEps;
  for (int i = 3; i < kJointsPerLeg; ++i) {
    shape = shape && jt[i].axis.isApprox(a, kEps) && jt[i].origin.linear().isIdentity(kEps) &&
            std::abs(a.dot(jt[i].origin.translation())) < kEps;
  }
  return shape;
}

// The planar chain in the femur joint's frame: e1 along the femur link, e2 = a x e1; the tibia
// link, the tip offset and the tarsus direction (the tip's x axis) as angles from e1.
struct PlanarChain {
  double l1 = 0, l2 = 0, lt = 0;  // femur and tibia links, tip offset: metre
  Eigen::Vector3d e1, e2;
  double alpha2 = 0, alpha_t = 0, alpha_d = 0;  // radian
};

// false when the femur or the tibia link has no length
bool PlanarChainOf(const std::vector<ChainJoint>& jt, const Eigen::Isometry3d& tip_off,
                   PlanarChain* pc) {
  const Eigen::Vector3d t3 = jt[3].origin.translation(), t4 = jt[4].origin.translation();
  pc->l1 = t3.norm();
  pc->l2 = t4.norm();
  pc->lt = tip_off.translation().norm();
  if (pc->l1 < kEps || pc->l2 < kEps) return false;
  pc->e1 = t3 / pc->l1;
  pc->e2 = jt[2].axis.cross(pc->e1);
  pc->alpha2 = AngleIn(t4, pc->e1, pc->e2);
  pc->alpha_t = AngleIn(tip_off.translation(), pc->e1, pc->e2);
  pc->alpha_d = AngleIn(tip_off.linear().col(0), pc->e1, pc->e2);
  return true;
}

// The leg's plane holds the coxat joint (hip), the target and the direction: its normal m, in
// the frame the coxa turns in (base); or the plane is given, and the direction is the nearest
// in it. False when the plane is not determined, or the given one misses the target.
bool LegPlane(const Eigen::Isometry3d& base, const Eigen::Vector3d& hip,
              const Eigen::Vector3d& target_position, const Eigen::Vector3d& preferred_direction,
              const Eigen::Vector3d* plane_normal, Eigen::Vector3d* m_out,
              Eigen::Vector3d* direction_out) {
  Eigen::Vector3d m, direction = preferred_direction;
  if (plane_normal) {
    m = plane_normal->normalized();
    if (std::abs(m.dot(target_position - hip)) > kEps) return false;
    direction -= m.dot(direction) * m;
    if (direction.norm() < kEps) return false;
    direction.normalize();
    m = base.linear().transpose() * m;
  } else {
    m = base.linear().transpose() * (target_position - hip).cross(direction);
    if (m.norm() < kEps) return false;
    m.normalize();
  }
  *m_out = m;
  *direction_out = direction;
  return true;
}

bool Within(const std::vector<ChainJoint>& jt, int i, double q) {
  return q >= jt[i].lower && q <= jt[i].upper;
}

// In the plane of coxa angle c and coxat angle y: the tarsus joint is the target less the
// tarsus along the direction; femur and tibia reach it knee up, then knee down, and the tarsus
// turns to the direction. Those within the limits are appended to out from *n on.
void AddPlaneSolutions(const std::vector<ChainJoint>& jt, const PlanarChain& pc,
                       const Eigen::Isometry3d& base, double c, double y,
                       const Eigen::Vector3d& target_position, const Eigen::Vector3d& direction,
                       std::array<LegVector, 8>* out, int* n) {
  const Eigen::Vector3d a0 = jt[0].axis, a1 = jt[1].axis;
  const double l1 = pc.l1, l2 = pc.l2, lt = pc.lt;
  const Eigen::Matrix3d rc = Eigen::AngleAxisd(c, a0).toRotationMatrix() *
                             jt[1].origin.linear();
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(y, a1).toRotationMatrix();
  const Eigen::Matrix3d r = base.linear() * rc * ry * jt[2].origin.linear();
  const Eigen::Vector3d femur =
      base * (jt[1].origin.translation() + rc * (ry * jt[2].origin.translation()));
  const Eigen::Vector3d u1 = r * pc.e1, u2 = r * pc.e2;  // the plane's axes, body frame
  const Eigen::Vector3d p = target_position - femur;
  const double sum = std::atan2(direction.dot(u2), direction.dot(u1)) - pc.alpha_d;
  const double px = p.dot(u1) - lt * std::cos(sum + pc.alpha_t);
  const double pz = p.dot(u2) - lt * std::sin(sum + pc.alpha_t);
  const double dist = std::hypot(px, pz);
  if (dist > l1 + l2 + kEps || dist < std::abs(l1 - l2) - kEps || dist < kEps) return;

  const double bend =
      std::acos(std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2 * l1 * dist), -1.0, 1.0));
  const double to_tarsus = std::atan2(pz, px);
  for (double knee : {1.0, -1.0}) {
    if (knee < 0 && bend < kEps) break;  // stretched: one solution
    LegVector q;
    q << c, y, Wrap(to_tarsus + knee * bend), 0, 0;
    const double link2 = std::atan2(pz - l1 * std::sin(q[2]), px - l1 * std::cos(q[2]));
    q[3] = Wrap(link2 - pc.alpha2 - q[2]);
    q[4] = Wrap(sum - q[2] - q[3]);
    if (Within(jt, 2, q[2]) && Within(jt, 3, q[3]) && Within(jt, 4, q[4])) (*out)[(*n)++] = q;
  }
}

}  // namespace

namespace internal {

bool AnalyticIkSeed(const LegChain& chain, const Eigen::Vector3d& target_position,
                    const Eigen::Vector3d* target_direction, LegVector* q_out) {
  const std::vector<ChainJoint>& jt = chain.joints();
  if (jt.size() != kJointsPerLeg) return false;
  // femur, tibia and tarsus turn about one axis, their origins only translate
  const Eigen::Vector3d a = jt[2].axis;
  for (int i = 3; i < kJointsPerLeg; ++i) {
    if (!jt[i].axis.isApprox(a, 1e-9) || !jt[i].origin.linear().isIdentity(1e-9)) return false;
  }
  const LegFrames zero = chain.Frames(LegVector::Zero());

  // the leg's plane in the femur joint's frame: e1 along the femur link, e2 = a x e1
  auto in_plane = [&](const Eigen::Vector3d& v) { return v - a.dot(v) * a; };
  Eigen::Vector3d e1 = in_plane(jt[3].origin.translation());
  if (e1.norm() < 1e-9) return false;
  e1.normalize();
  const Eigen::Vector3d e2 = a.cross(e1);
  const double l1 = in_plane(jt[3].origin.translation()).norm();
  const Eigen::Vector3d l2v = in_plane(jt[4].origin.translation());
  const double l2 = l2v.norm(), alpha2 = AngleIn(l2v, e1, e2);
  // tip offset and tarsus direction (the tip's x axis) in the tarsus joint's frame
  const Eigen::Isometry3d tip_off = zero.joint[4].inverse() * zero.tip;
  const Eigen::Vector3d tv = in_plane(tip_off.translation());
  const double lt = tv.norm(), alpha_t = AngleIn(tv, e1, e2);
  const double alpha_d = AngleIn(tip_off.linear().col(0), e1, e2);
  if (l1 < 1e-9 || l2 < 1e-9) return false;

  LegVector q = LegVector::Zero();
  // coxat (coxa 0): aim the leg's plane at the target about the coxat axis
  const Eigen::Isometry3d& c0 = zero.joint[1];  // coxat frame at angle 0
  const Eigen::Vector3d a1 = jt[1].axis;
  Eigen::Vector3d u = jt[2].origin.linear() * e1;
  u -= a1.dot(u) * a1;
  if (u.norm() < 1e-9) return false;
  u.normalize();
  const Eigen::Vector3d p_c = c0.inverse() * target_position;
  Eigen::Vector3d r = p_c - jt[2].origin.translation();
  r -= a1.dot(r) * a1;
  if (r.norm() > 1e-9) q[1] = Wrap(AngleIn(r, u, a1.cross(u)));

  // the femur joint's frame at that coxat angle; target and direction in it
  const Eigen::Isometry3d f =
      c0 * Eigen::AngleAxisd(q[1], a1) * jt[2].origin;
  const Eigen::Vector3d p = f.inverse() * target_position;
  const Eigen::Vector3d dir_body =
      target_direction ? target_direction->normalized() : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d d = f.linear().transpose() * dir_body;
  const double sum = AngleIn(d, e1, e2) - alpha_d;  // femur + tibia + tarsus
  const double px = p.dot(e1) - lt * std::cos(sum + alpha_t);
  const double pz = p.dot(e2) - lt * std::sin(sum + alpha_t);

  // planar two-link to the tarsus joint, knee up
  double dist = std::hypot(px, pz);
  dist = std::clamp(dist, std::abs(l1 - l2) + 1e-9, l1 + l2 - 1e-9);
  const double c = std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2 * l1 * dist), -1.0, 1.0);
  q[2] = std::atan2(pz, px) + std::acos(c);
  const double kx = l1 * std::cos(q[2]), kz = l1 * std::sin(q[2]);
  const double link2 = std::atan2(pz - kz, px - kx);
  q[3] = Wrap(link2 - alpha2 - q[2]);
  q[4] = Wrap(sum - q[2] - q[3]);
  *q_out = chain.Clamp(q);
  return true;
}

int AnalyticIkSolutions(const LegChain& chain, const Eigen::Vector3d& target_position,
                        const Eigen::Vector3d& preferred_direction,
                        std::array<LegVector, 8>* out, const Eigen::Vector3d* plane_normal) {
  const std::vector<ChainJoint>& jt = chain.joints();
  if (jt.size() != kJointsPerLeg) return 0;
  PlanarChain pc;
  if (!RobotShaped(jt, chain.tip_offset()) || !PlanarChainOf(jt, chain.tip_offset(), &pc)) {
    return 0;
  }
  const Eigen::Isometry3d base = chain.mount() * jt[0].origin;
  const Eigen::Vector3d hip = base * jt[1].origin.translation();
  Eigen::Vector3d m, direction;
  if (!LegPlane(base, hip, target_position, preferred_direction, plane_normal, &m, &direction)) {
    return 0;
  }

  // the pitch axis at coxat angle y is v0 turned by y about b1 (square to it), at an angle
  // theta0 + y from a0; the coxa then turns it about a0 onto the plane's normal, either way
  const Eigen::Vector3d a0 = jt[0].axis, b1 = jt[1].origin.linear() * jt[1].axis;
  const Eigen::Vector3d ac = jt[2].origin.linear() * jt[2].axis;
  const Eigen::Vector3d v0 = jt[1].origin.linear() * ac, w0 = b1.cross(v0);
  const double theta0 = AngleIn(v0, a0, b1.cross(a0));
  int n = 0;
  for (double sign : {1.0, -1.0}) {
    const Eigen::Vector3d normal = sign * m;
    const Eigen::Vector3d normal_perp = normal - a0.dot(normal) * a0;
    const double theta = std::acos(std::clamp(a0.dot(normal), -1.0, 1.0));
    for (double side : {1.0, -1.0}) {
      if (side < 0 && std::abs(std::sin(theta)) < kEps) break;  // the same angle twice
      const double y = Wrap(side * theta - theta0);
      if (!Within(jt, 1, y)) continue;
      const Eigen::Vector3d v = std::cos(y) * v0 + std::sin(y) * w0;
      const Eigen::Vector3d v_perp = v - a0.dot(v) * a0;
      const double c = std::atan2(a0.dot(v_perp.cross(normal_perp)), v_perp.dot(normal_perp));
      if (!Within(jt, 0, c)) continue;
      AddPlaneSolutions(jt, pc, base, c, y, target_position, direction, out, &n);
    }
  }
  return n;
}

Candidates ClosedFormCandidates(const LegChain& chain, const Eigen::Vector3d& target,
                                const Eigen::Vector3d* dir, const LegFrames& seed) {
  Candidates candidates;
  auto add = [&](const Eigen::Vector3d& direction, const Eigen::Vector3d* normal) {
    candidates.n = AnalyticIkSolutions(chain, target, direction, &candidates.q, normal);
    return candidates.n > 0;
  };
  if (dir) {
    add(*dir, nullptr);
    return candidates;
  }
  const Eigen::Vector3d leg = target - seed.joint[1].translation();
  if (leg.norm() < 1e-9) return candidates;
  const Eigen::Vector3d along = leg.normalized();
  const Eigen::Vector3d pitch = seed.joint[2].linear() * chain.joints()[2].axis;
  const Eigen::Vector3d seed_plane = pitch - pitch.dot(along) * along;
  const Eigen::Vector3d upright = along.cross(Eigen::Vector3d::UnitZ());
  // the direction turned from the line by angle about the plane's normal
  auto turned = [&](const Eigen::Vector3d& normal, double angle) {
    return Eigen::Vector3d(std::cos(angle) * along +
                           std::sin(angle) * normal.normalized().cross(along));
  };
  if (seed_plane.norm() > 1e-9) {
    if (add(seed.tip.linear().col(0), &seed_plane)) return candidates;
    for (double angle : {0.0, M_PI / 4, -M_PI / 4, M_PI / 2, -M_PI / 2}) {
      if (add(turned(seed_plane, angle), &seed_plane)) return candidates;
    }
  }
  if (upright.norm() > 1e-9) {
    for (double angle : {0.0, M_PI / 4, -M_PI / 4}) {
      if (add(turned(upright, angle), &upright)) return candidates;
    }
  }
  return candidates;
}

}  // namespace internal
}  // namespace legi::kinematics
