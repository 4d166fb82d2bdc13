legi_add_test(cli_test SOURCES cli_test.cc LIBS legi_batch nlohmann_json::nlohmann_json)
add_dependencies(cli_test legipulate)
