add_library(legi_kinematics STATIC leg_chain.cc reach.cc track_ik.cc)
target_link_libraries(legi_kinematics PUBLIC legi_common Eigen3::Eigen PRIVATE urdfdom::urdfdom_model
                      console_bridge::console_bridge)
