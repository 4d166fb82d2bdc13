# A course with nothing on it: 2 m of tripod walking, looking every 0.4 m (walk.around)
name: course_nothing
description: "2 m, nothing on the way: looks every 0.4 m and walks on"
seed: 1
trials: 10
surface: carpet
objects: []
walk: {distance_m: 2.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: no_obstacle, min_success_rate: 0.9}
