# The paper's Object 1 in front, pushed aside, then a box on the right feet's line at 1.6 m
name: course_object1_then_box
description: "3 m: the paper's Object 1 pushed aside, then a box beside the path at 1.6 m"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: cylinder, shape: cylinder, size_mm: [66.2, 115.2], mass_kg: 0.013, position_mm: [360, -30]}
  - {name: box, shape: box, size_mm: [60, 80, 120], mass_kg: 0.3, position_mm: [1600, -320]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
walk: {distance_m: 3.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: cleared, min_success_rate: 0.9}
