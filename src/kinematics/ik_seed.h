// Internal to legi_kinematics (and its bench/tests): the pieces SolveIk is made of.
#pragma once

#include <Eigen/Geometry>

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

// One SolveIk try from one seed, without restarts: position and direction together, then
// position alone when the position was not reached that way. direction: unit or null.
IkResult SolveIkFrom(const LegChain& chain, const Eigen::Vector3d& target_position,
                     const Eigen::Vector3d* direction, const LegVector& seed,
                     const IkOptions& options);

}  // namespace legi::kinematics::internal
