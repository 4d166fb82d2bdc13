# a build without Debian's rosbag (src/rosbag/CMakeLists.txt): these tests cannot run, and say so
if(NOT LEGI_HAVE_ROSBAG)
  add_test(NAME rosbag/NotBuilt
           COMMAND sh -c "echo 'skipped: legipulate was built without librosbag-dev (ROS bags)'; exit 77")
  set_tests_properties(rosbag/NotBuilt PROPERTIES SKIP_RETURN_CODE 77)
  return()
endif()

# the bag writer alone, and a trial's bag, read back with rosbag's C++ API (legi_ros: ROS's
# headers and libraries)
legi_add_test(rosbag_test SOURCES bag_test.cc LIBS legi_rosbag legi_ros)
legi_add_test(rosbag_trial_test SOURCES trial_bag_test.cc
              LIBS legi_experiment legi_ros nlohmann_json::nlohmann_json)
add_dependencies(rosbag_trial_test legipulate)

# the same bags read by an independent reader, Debian's python3-rosbag: the counts against the
# record, the TF tree, and a trial killed with SIGKILL (exit 77, skipped, without python3-rosbag)
add_test(NAME rosbag/PythonReadsTheBags
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_bags.py
                 $<TARGET_FILE:legipulate> ${PROJECT_SOURCE_DIR})
set_tests_properties(rosbag/PythonReadsTheBags PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
