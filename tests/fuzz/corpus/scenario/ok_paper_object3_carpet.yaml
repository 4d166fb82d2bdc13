# Paper Object 3: heavy large box on carpet (paper, Table 1). Sizes and positions as the paper gives them.
name: object3_carpet
description: "Paper Object 3: heavy large box on carpet"
seed: 1
trials: 20
surface: carpet
robot: {x_mm: 0, y_mm: 0, yaw_deg: 0}
objects:
  - name: box
    shape: box
    size_mm: [300, 224, 115]
    mass_kg: 1.45
    position_mm: [360, -30]
    yaw_deg: 0
randomize:
  position_mm: 10
  yaw_deg: 5
  friction_frac: 0.1
behaviour: push_aside
leg: auto
expect:
  outcome: overload_abort
  min_success_rate: 0.9
