# Paper Object 3 (heavy large box) on carpet: the paper's leg cannot move it (overload abort), so
# the path stays blocked (the paper's outcome; this simulation's push moves it: results/walk.md).
# The walk is planned around what the robot sees (walk.around)
name: walk_object3_carpet
description: "Paper Object 3 on carpet: too heavy to push aside; the walk after it is blocked"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 1.45, position_mm: [360, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
walk: {distance_m: 1.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: blocked, min_success_rate: 0.9}
