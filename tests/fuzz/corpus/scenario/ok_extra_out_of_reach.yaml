# Object 2 0.8 m ahead: in the path but beyond the front legs' workspace
name: out_of_reach
description: "Object 2 0.8 m ahead: in the path but beyond the front legs' workspace"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 0.39, position_mm: [800, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: no_obstacle, min_success_rate: 0.8}
