add_library(legi_sim STATIC plant.cc servo.cc world.cc world_builder.cc)
target_link_libraries(legi_sim PUBLIC legi_scenario mujoco::mujoco nlohmann_json::nlohmann_json
                       PRIVATE PkgConfig::TINYXML2)
