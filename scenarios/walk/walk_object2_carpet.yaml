# Paper Object 2 (light large box) on carpet, pushed aside, then walked past: 1 m of tripod walking
# planned around what the robot sees (walk.around)
name: walk_object2_carpet
description: "Paper Object 2 on carpet pushed aside, then a 1 m tripod walk past it"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 0.39, position_mm: [360, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
walk: {distance_m: 1.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: cleared, min_success_rate: 0.9}
