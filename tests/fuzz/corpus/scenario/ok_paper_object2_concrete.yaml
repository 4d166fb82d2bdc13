# Paper Object 2: light large box on concrete (paper, Table 1). Sizes and positions as the paper gives them.
name: object2_concrete
description: "Paper Object 2: light large box on concrete"
seed: 1
trials: 20
surface: concrete
robot: {x_mm: 0, y_mm: 0, yaw_deg: 0}
objects:
  - name: box
    shape: box
    size_mm: [300, 224, 115]
    mass_kg: 0.39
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
