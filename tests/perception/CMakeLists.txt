# perception tests, named "perception/<Suite>.<Test>" in CTest so that `ctest -R perception`
# runs them all (legi_add_test's settings otherwise)
function(legi_add_perception_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE LEGI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LEGI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TEST_PREFIX "perception/"
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

legi_add_perception_test(perception_test
  SOURCES obstacle_detector_test.cc real_capture_test.cc io_test.cc params_test.cc
  LIBS legi_perception)
# rendered frames of the simulated D435 against the simulation's ground truth
legi_add_perception_test(perception_sim_test SOURCES sim_truth_test.cc
                         LIBS legi_perception legi_sensor)
