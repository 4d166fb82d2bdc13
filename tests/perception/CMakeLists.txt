legi_add_test(perception_test
  SOURCES obstacle_detector_test.cc real_capture_test.cc io_test.cc params_test.cc
  LIBS legi_perception)
