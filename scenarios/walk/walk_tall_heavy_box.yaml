# A heavy box taller than the torso's clearance (300 mm high, 8 kg), in the middle of the path:
# too heavy to push aside (the overload monitor aborts) and too tall to straddle, so the walk
# (planned around what the robot sees, walk.around) finds no way past: blocked, at stance, never
# cleared. (Object 2's box, 115 mm high, is low enough for
# the robot to walk over it between its legs: scenarios/extra/heavy_box.yaml.)
name: walk_tall_heavy_box
description: "A box the leg cannot move and the robot cannot straddle, walked into: blocked"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 300], mass_kg: 8.0, position_mm: [360, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
walk: {distance_m: 1.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: blocked, min_success_rate: 0.9}
