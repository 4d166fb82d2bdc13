# Object 2 further right: the left front leg sweeps it on to the right
name: box_right
description: "Object 2 further right: the left front leg sweeps it on to the right"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 0.39, position_mm: [360, -80]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: cleared, min_success_rate: 0.8}
