# Fault: a wet sheet (friction 0.1) under the middle left stance foot; otherwise the paper's object2_carpet (scenarios/paper/object2_carpet.yaml).
name: slippery_patch
description: "A wet sheet (friction 0.1) under the middle left stance foot (object2_carpet)"
seed: 1
trials: 20
surface: carpet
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
faults:
  slippery_patch:
    leg: CL
    friction: 0.1
    size_mm: 200
expect:
  outcome: cleared
  min_success_rate: 0.8
