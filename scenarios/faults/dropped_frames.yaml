# Fault: half of the camera frames never arrive; otherwise the paper's object2_carpet (scenarios/paper/object2_carpet.yaml).
name: dropped_frames
description: "Half of the camera frames never arrive (object2_carpet)"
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
  camera:
    drop_fraction: 0.5
expect:
  outcome: cleared
  min_success_rate: 0.8
