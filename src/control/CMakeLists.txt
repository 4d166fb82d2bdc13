add_library(legi_control STATIC stance.cc goal_filter.cc manipulation.cc walk.cc)
target_link_libraries(legi_control PUBLIC legi_kinematics legi_legipulation legi_scenario)
