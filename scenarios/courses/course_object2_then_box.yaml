# The paper's Object 2 in front, pushed aside, then a box on the left feet's line at 1.8 m
name: course_object2_then_box
description: "3 m: the paper's Object 2 pushed aside, then a box beside the path at 1.8 m"
seed: 1
trials: 10
surface: marble
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 0.39, position_mm: [360, -30]}
  - {name: small_box, shape: box, size_mm: [60, 80, 120], mass_kg: 0.3, position_mm: [1800, 320]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
walk: {distance_m: 3.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: cleared, min_success_rate: 0.9}
