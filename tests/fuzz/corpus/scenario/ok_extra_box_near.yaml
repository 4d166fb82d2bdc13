# A smaller box close in front of the robot
name: box_near
description: "A smaller box close in front of the robot"
seed: 1
trials: 10
surface: marble
objects:
  - {name: box, shape: box, size_mm: [200, 150, 100], mass_kg: 0.25, position_mm: [300, -20]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: cleared, min_success_rate: 0.8}
