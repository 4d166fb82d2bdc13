add_library(legi_batch STATIC batch.cc manifest.cc report.cc stats.cc shared_folder.cc slurm.cc status.cc
                               sweep.cc sweep_stats.cc sweep_variants.cc worker_pool.cc)
target_link_libraries(legi_batch PUBLIC legi_experiment nlohmann_json::nlohmann_json
                      PRIVATE mujoco::mujoco yaml-cpp)
