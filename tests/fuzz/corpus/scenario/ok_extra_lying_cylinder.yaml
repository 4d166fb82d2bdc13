# A bottle lying across the path (cylinder, axis along y)
name: lying_cylinder
description: "A bottle lying across the path (cylinder, axis along y)"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: bottle, shape: cylinder, size_mm: [70, 220], mass_kg: 0.1, position_mm: [340, -30], lying: true}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: cleared, min_success_rate: 0.8}
