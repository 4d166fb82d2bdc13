add_library(legi_scenario STATIC scenario.cc robot_config.cc camera_params.cc perception_params.cc)
target_link_libraries(legi_scenario PUBLIC legi_common PRIVATE yaml-cpp)
