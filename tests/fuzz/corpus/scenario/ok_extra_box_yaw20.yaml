# Object 2 turned by 20 degrees
name: box_yaw20
description: "Object 2 turned by 20 degrees"
seed: 1
trials: 10
surface: concrete
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 0.39, position_mm: [360, -30], yaw_deg: 20}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: cleared, min_success_rate: 0.8}
