add_library(legi_experiment STATIC trial.cc trial_walk.cc trial_setup.cc record.cc record_fields.cc score.cc
            control_loop.cc perceive.cc trial_bag.cc)
target_link_libraries(legi_experiment PUBLIC legi_sim legi_control legi_mission legi_sensor legi_perception legi_media
                      legi_rosbag
                      nlohmann_json::nlohmann_json)
