legi_add_test(cli_test SOURCES cli_test.cc LIBS legi_batch nlohmann_json::nlohmann_json)
add_dependencies(cli_test legipulate)

# label "long": the two tests that run a dozen whole trials through `batch` (1-2 min here, over
# 10 min each under the sanitizers). tools/sanitize.sh leaves them out (ctest -LE long); the
# other batch tests (baseline, JUnit) still run the batch code under the sanitizers.
set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/cli_test_labels.cmake)
file(WRITE ${labels_file} [=[
foreach(t "cli/Cli.BatchIsTheSameWithOneOrTwoJobs" "cli/Cli.ShardsAndResumeAddUpToTheWholeBatch")
  list(FIND cli_test_TESTS ${t} at)
  if(at GREATER -1)
    set_tests_properties(${t} PROPERTIES LABELS long)
  endif()
endforeach()
]=])
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})

# perceive --cloud on a real capture, and against the obvious PCL program when the benchmarks
# are built (bench/perception/pcl_pipeline; its target is defined after this folder's)
legi_add_test(cli_perceive_test SOURCES perceive_cloud_test.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(cli_perceive_test legipulate)
if(LEGI_BUILD_BENCHMARKS)
  target_compile_definitions(cli_perceive_test
                             PRIVATE LEGI_PCL_PIPELINE="$<TARGET_FILE:pcl_pipeline>")
  add_dependencies(cli_perceive_test pcl_pipeline)
endif()
