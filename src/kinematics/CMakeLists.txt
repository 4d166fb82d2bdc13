# the URDF reader (urdf_loader.cc) is the only part that needs urdfdom: an object library of its
# own, so that urdfdom's headers reach that file alone; its objects go into legi_kinematics, and
# urdfdom's libraries into whatever links legi_kinematics
add_library(legi_kinematics_urdf OBJECT urdf_loader.cc)
target_link_libraries(legi_kinematics_urdf PUBLIC legi_common Eigen3::Eigen
                      PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge)
add_library(legi_kinematics STATIC closed_form_ik.cc leg_chain.cc numeric_ik.cc reach.cc
                                   track_ik.cc)
target_link_libraries(legi_kinematics PUBLIC legi_common Eigen3::Eigen
                      PRIVATE legi_kinematics_urdf)
