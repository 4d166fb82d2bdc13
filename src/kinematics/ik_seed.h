// Internal to legi_kinematics (and its bench/tests): the pieces SolveIk is made of (the
// closed-form ones in closed_form_ik.cc, the descents in numeric_ik.cc).
#pragma once

#include <Eigen/Geometry>
#include <array>

#include "legi/kinematics/leg_chain.h"

namespace legi::kinematics::internal {

// Closed-form guess for the common case, from the chain's own geometry (joint origins and axes,
// the tip offset): coxa 0, coxat aimed at the target, femur and tibia from the planar two-link
// solution (knee up) that puts the tarsus joint where the tarsus, pointing along `direction`
// (straight down when null) projected into the leg's plane, reaches the target; tarsus to that
// direction. Clamped to the limits. False when the chain is not of that shape (pitch joints
// 2-4 not parallel), and *q is left alone.
bool AnalyticIkSeed(const LegChain& chain, const Eigen::Vector3d& target_position,
                    const Eigen::Vector3d* target_direction, LegVector* q);

// Closed-form inverse kinematics of the position and the tarsus direction, for a chain of the
// robot's shape, from its own geometry: the coxat joint on the coxa axis and square to it, the
// pitch joints (femur, tibia, tarsus) about one axis square to the coxat axis, every link
// offset in their plane. The leg's plane must hold the coxat joint, the target and the
// direction, which leaves two planes (its normal either way) and two coxa-coxat pairs for each;
// in a plane, the tarsus joint is the target less the tarsus along the direction, and the femur
// and tibia reach it knee up or knee down. With plane_normal, the plane is that one instead
// (it must hold the coxat joint and the target) and the direction is the nearest in it: for a
// position alone. Writes the exact solutions within the joint limits (up to 8, angles in
// [-pi, pi]) and returns how many; 0 when the chain is not of that shape, the plane is not
// determined (the direction points at the coxat joint) or no solution is within the limits.
int AnalyticIkSolutions(const LegChain& chain, const Eigen::Vector3d& target_position,
                        const Eigen::Vector3d& direction, std::array<LegVector, 8>* solutions,
                        const Eigen::Vector3d* plane_normal = nullptr);

// SolveIk's closed-form candidates (within the limits) from the seed's frames. For a position
// alone, those of the first of these tarsus directions that has any: in the leg's plane through
// the target nearest the seed's, the seed's direction (the nearest in that plane), then along
// the line from the coxat joint to the target and turned from it by 45 and 90 degrees either
// way; in the upright plane through the target, along that line and 45 degrees from it. Those
// of one direction only (the first that has any), so at most 8, held without allocation.
// direction: unit or null.
struct Candidates {
  std::array<LegVector, 8> q;
  int n = 0;
};
Candidates ClosedFormCandidates(const LegChain& chain, const Eigen::Vector3d& target_position,
                                const Eigen::Vector3d* direction, const LegFrames& seed);

// One SolveIk try from one seed, without restarts: position and direction together, then
// position alone when the position was not reached that way. direction: unit or null.
IkResult SolveIkFrom(const LegChain& chain, const Eigen::Vector3d& target_position,
                     const Eigen::Vector3d* direction, const LegVector& seed,
                     const IkOptions& options);

}  // namespace legi::kinematics::internal
