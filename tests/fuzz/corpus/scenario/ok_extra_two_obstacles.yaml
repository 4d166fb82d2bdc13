# Two boxes one behind the other: the near one first, then a fresh look finds the second
name: two_obstacles
description: "Two boxes one behind the other: the near one first, then a fresh look finds the second"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: near, shape: box, size_mm: [200, 120, 100], mass_kg: 0.2, position_mm: [300, -30]}
  - {name: far, shape: box, size_mm: [200, 120, 100], mass_kg: 0.2, position_mm: [480, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: cleared, min_success_rate: 0.8}
