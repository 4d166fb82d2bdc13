# ROS 1 bags of a trial (legi/rosbag/bag.h), with Debian 12's rosbag C++ library. Its pkg-config
# file requires a pluginlib.pc that Debian's ROS 2 pluginlib does not ship, so the headers and
# libraries are found one by one (docs: shared PITFALLS "ROS 1 bags from Debian 12's packages").
# ROS's headers reach bag_writer.cc and bag_info.cc alone; urdfdom's urdf_frames.cc alone.
find_path(LEGI_ROSBAG_INCLUDE rosbag/bag.h)
set(LEGI_ROS_LIBS "")
foreach(lib rosbag_storage rostime roscpp_serialization cpp_common console_bridge class_loader
            boost_filesystem)
  find_library(LEGI_LIB_${lib} ${lib})
  list(APPEND LEGI_ROS_LIBS ${LEGI_LIB_${lib}})
endforeach()
option(LEGI_ROSBAG "Write ROS 1 bags (run --bag) with Debian's rosbag" ON)
set(LEGI_HAVE_ROSBAG ON PARENT_SCOPE)
if(NOT LEGI_ROSBAG OR NOT LEGI_ROSBAG_INCLUDE OR NOT LEGI_LIB_rosbag_storage
   OR NOT LEGI_LIB_class_loader OR NOT LEGI_LIB_cpp_common)
  # without them: the program builds, and --bag and bag-info are refused saying what to install
  if(LEGI_ROSBAG)
    message(WARNING "no ROS bags (run --bag): Debian's librosbag-dev, libsensor-msgs-dev, "
                    "libvisualization-msgs-dev, libtf2-msgs-dev and pluginlib-dev are missing "
                    "(tools/setup.sh installs them)")
  endif()
  set(LEGI_HAVE_ROSBAG OFF PARENT_SCOPE)
  add_library(legi_rosbag_urdf OBJECT urdf_frames.cc)
  target_link_libraries(legi_rosbag_urdf PUBLIC legi_common Eigen3::Eigen
                        PRIVATE urdfdom::urdfdom_model)
  add_library(legi_rosbag STATIC bag_stub.cc $<TARGET_OBJECTS:legi_rosbag_urdf>)
  target_link_libraries(legi_rosbag PUBLIC legi_common Eigen3::Eigen
                        PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge)
  return()
endif()

# ROS's headers and libraries, for the two files here and for the tests that read bags back
add_library(legi_ros INTERFACE)
target_include_directories(legi_ros SYSTEM INTERFACE
                           /usr/include/pluginlib /usr/include/class_loader
                           /usr/include/rcpputils /usr/include/rcutils
                           /usr/include/ament_index_cpp)
target_link_libraries(legi_ros INTERFACE ${LEGI_ROS_LIBS})

add_library(legi_rosbag_ros OBJECT bag_writer.cc bag_info.cc)
target_link_libraries(legi_rosbag_ros PUBLIC legi_common Eigen3::Eigen PRIVATE legi_ros)
add_library(legi_rosbag_urdf OBJECT urdf_frames.cc)
target_link_libraries(legi_rosbag_urdf PUBLIC legi_common Eigen3::Eigen
                      PRIVATE urdfdom::urdfdom_model)
add_library(legi_rosbag STATIC $<TARGET_OBJECTS:legi_rosbag_ros>
                               $<TARGET_OBJECTS:legi_rosbag_urdf>)
target_link_libraries(legi_rosbag PUBLIC legi_common Eigen3::Eigen
                      PRIVATE legi_ros urdfdom::urdfdom_model console_bridge::console_bridge)
