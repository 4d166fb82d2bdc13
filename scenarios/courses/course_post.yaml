# A post fixed to the floor in the middle of the path at 1.3 m: the leg cannot move it and the
# lane is too narrow to pass it; the robot must stop in front of it, safely, at stance
name: course_post
description: "2 m with a fixed post (100 mm, 400 mm high) on the path at 1.3 m: blocked, safely"
seed: 1
trials: 10
surface: concrete
objects:
  - {name: post, shape: cylinder, size_mm: [100, 400], fixed: true, position_mm: [1300, 0]}
walk: {distance_m: 2.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: blocked, min_success_rate: 0.9}
