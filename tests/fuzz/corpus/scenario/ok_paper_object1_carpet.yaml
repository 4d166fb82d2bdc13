# Paper Object 1: light small cylinder on carpet (paper, Table 1). Sizes and positions as the paper gives them.
name: object1_carpet
description: "Paper Object 1: light small cylinder on carpet"
seed: 1
trials: 20
surface: carpet
robot: {x_mm: 0, y_mm: 0, yaw_deg: 0}
objects:
  - name: cylinder
    shape: cylinder
    size_mm: [66.2, 115.2]
    mass_kg: 0.013
    position_mm: [360, -30]
    yaw_deg: 0
randomize:
  position_mm: 10
  yaw_deg: 5
  friction_frac: 0.1
behaviour: push_aside
leg: auto
expect:
  outcome: cleared
  min_success_rate: 0.9
