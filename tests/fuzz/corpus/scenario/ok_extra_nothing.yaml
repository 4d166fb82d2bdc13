# Nothing in front of the robot: the legs do not move
name: nothing
description: "Nothing in front of the robot: the legs do not move"
seed: 1
trials: 10
surface: carpet
objects: []
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: no_obstacle, min_success_rate: 0.8}
