# Fault: the manipulating femur servo shuts down 1 s into the motion (input voltage error); otherwise the paper's object2_carpet (scenarios/paper/object2_carpet.yaml).
name: servo_shutdown
description: "The manipulating femur servo shuts down 1 s into the motion (input voltage error) (object2_carpet)"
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
  servos:
    shutdown:
      joint: manipulating_femur
      after_motion_s: 1.0
expect:
  outcome: fault_abort
  min_success_rate: 0.8
