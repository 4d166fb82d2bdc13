add_library(legi_experiment STATIC trial.cc)
target_link_libraries(legi_experiment PUBLIC legi_sim legi_control nlohmann_json::nlohmann_json)
