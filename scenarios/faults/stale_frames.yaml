# Fault: a third of the camera frames arrive twice (the previous frame again); otherwise the paper's object1_carpet (scenarios/paper/object1_carpet.yaml).
name: stale_frames
description: "A third of the camera frames arrive twice (the previous frame again) (object1_carpet)"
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
faults:
  camera:
    stale_fraction: 0.3
expect:
  outcome: cleared
  min_success_rate: 0.8
