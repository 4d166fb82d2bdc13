# Fault: the camera mount is 5 mm and 1-2 deg off its calibration; otherwise the paper's object2_carpet (scenarios/paper/object2_carpet.yaml).
name: camera_pose_error
description: "The camera mount is 5 mm and 1-2 deg off its calibration (object2_carpet)"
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
    pose_error:
      position_mm: [5, -5, 5]
      rpy_deg: [1, 2, 1]
expect:
  outcome: cleared
  min_success_rate: 0.8
