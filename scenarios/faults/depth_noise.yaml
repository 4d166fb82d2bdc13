# Fault: 5 mm of extra gaussian depth noise on every pixel; otherwise the paper's object2_concrete (scenarios/paper/object2_concrete.yaml).
name: depth_noise
description: "5 mm of extra Gaussian depth noise on every pixel (object2_concrete)"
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
faults:
  camera:
    extra_noise_mm: 5
expect:
  outcome: cleared
  min_success_rate: 0.8
