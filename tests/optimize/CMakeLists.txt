# the generated benchmark: reproducible, valid scenario files (no simulation)
legi_add_test(optimize_generate_test SOURCES generate_test.cc LIBS legi_optimize)

# `legipulate optimize` as a user runs it: bad keys and ranges, and a tiny real optimisation
# (2 generations of 4 on 2 generated scenarios) resumed and rerun with another --jobs
if(LEGI_OPTIMIZE)
  legi_add_test(optimize_cli_test SOURCES optimize_cli_test.cc LIBS nlohmann_json::nlohmann_json)
  add_dependencies(optimize_cli_test legipulate)
else()
  add_test(NAME optimize/NotBuilt COMMAND sh -c
           "echo 'optimize: built without pagmo2 (apt-get install libpagmo-dev)'; exit 77")
  set_tests_properties(optimize/NotBuilt PROPERTIES SKIP_RETURN_CODE 77)
endif()
