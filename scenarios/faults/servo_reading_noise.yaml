# Fault: load readings 30 counts noisier, 5 % of status packets lost; otherwise the paper's object2_marble (scenarios/paper/object2_marble.yaml).
name: servo_reading_noise
description: "Load readings 30 counts noisier, 5 % of status packets lost (object2_marble)"
seed: 1
trials: 20
surface: marble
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
  servos:
    effort_noise_counts: 30
    dropout_fraction: 0.05
expect:
  outcome: cleared
  min_success_rate: 0.8
