# What the robot's controller holds of itself beyond the datasheet and the gains it sets:
# figures measured on the robot, as a team measures them on the real one. Read by the controller
# (src/experiment/trial.cc, control/walk.h), never by the simulation.
controller:
  # Calibrated. The body's travel per metre of leg odometry (the stance tips' travel in the body
  # frame, from the encoders through the URDF). The feet give a little on the floor at every
  # stance, so the encoders read more than the body walked. Fitted on straight 1 m walks with
  # nothing in front (scenarios/walk/walk_nothing_*: the walked distance, a tape measure on the
  # robot, over the odometry's), and checked on the courses' multi-part walks, which it was not
  # fitted to. `tools/calibrate_odometry.sh` refits it and prints the value.
  odometry_scale: 0.983
