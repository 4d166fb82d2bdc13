add_library(legi_sim STATIC servo.cc world.cc)
target_link_libraries(legi_sim PUBLIC legi_scenario mujoco::mujoco PRIVATE PkgConfig::TINYXML2)
