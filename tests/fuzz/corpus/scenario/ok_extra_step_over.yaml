# A 30 mm high board in the path: low enough to step over, so nothing to manipulate
name: step_over
description: "A 30 mm high board in the path: low enough to step over, so nothing to manipulate"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: board, shape: box, size_mm: [300, 224, 30], mass_kg: 0.3, position_mm: [360, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: no_obstacle, min_success_rate: 0.8}
