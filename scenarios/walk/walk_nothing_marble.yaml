# Nothing in front, on marble: the robot looks, then walks 1 m ahead (tripod, 0.08 m/s), looking
# again every 0.4 m (walk.around)
name: walk_nothing_marble
description: "Nothing in front on marble: a 1 m tripod walk"
seed: 1
trials: 10
surface: marble
objects: []
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
walk: {distance_m: 1.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: no_obstacle, min_success_rate: 0.9}
