add_library(legi_scenario STATIC scenario.cc fields.cc field_visitors.cc robot_config.cc
            camera_params.cc perception_params.cc fault_params.cc behaviour_spec.cc corridor.cc)
target_link_libraries(legi_scenario PUBLIC legi_common Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)
