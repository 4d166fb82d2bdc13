# the sweep's values, keys and variants, and its statistics (no simulation)
legi_add_test(sweep_test SOURCES sweep_values_test.cc sweep_stats_test.cc LIBS legi_batch)

# `legipulate sweep` as a user runs it: bad input, and one small real sweep with --resume
legi_add_test(sweep_cli_test SOURCES sweep_cli_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(sweep_cli_test legipulate)

# the Wilson interval every success rate is reported with
legi_add_test(wilson_test SOURCES wilson_test.cc LIBS legi_batch)

# one results folder, many writers: claims and publishing, then real batches sharing a folder,
# killed, stopped and collected (fast scenarios: under a second a trial)
legi_add_test(shared_folder_test SOURCES shared_folder_test.cc
              LIBS legi_batch nlohmann_json::nlohmann_json)
add_dependencies(shared_folder_test legipulate)
