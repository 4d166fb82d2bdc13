# the bag writer alone, read back with rosbag's C++ API (legi_ros: ROS's headers and libraries)
legi_add_test(rosbag_test SOURCES bag_test.cc LIBS legi_rosbag legi_ros)
