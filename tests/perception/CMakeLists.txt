legi_add_test(perception_test
  SOURCES obstacle_detector_test.cc real_capture_test.cc io_test.cc params_test.cc
  LIBS legi_perception)
# rendered frames of the simulated D435 against the simulation's ground truth
legi_add_test(perception_sim_test SOURCES sim_truth_test.cc LIBS legi_perception legi_sensor)
