# Two boxes met on the way, each on a foot's line, one right (1.2 m ahead) and one left (2.2 m):
# each seen from 0.4-0.6 m and stepped past within the lane
name: course_beside
description: "3 m, a box on the right feet's line at 1.2 m and one on the left's at 2.2 m"
seed: 1
trials: 10
surface: concrete
objects:
  - {name: right_box, shape: box, size_mm: [60, 80, 120], mass_kg: 0.3, position_mm: [1200, -320]}
  - {name: left_box, shape: box, size_mm: [60, 80, 120], mass_kg: 0.3, position_mm: [2200, 320]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
walk: {distance_m: 3.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: no_obstacle, min_success_rate: 0.9}
