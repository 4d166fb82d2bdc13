# The fuzz targets' checks (fuzz/*_fuzz.cc) over their committed corpora, in every build (no
# libFuzzer needed): each corpus input must be accepted or rejected cleanly, and the named seeds
# (ok_*, bad_*) must get their verdict. tests/fuzz/README.md says how the corpora were grown.
foreach(target scenario pcd)
  set(libs legi_scenario)
  if(target STREQUAL "pcd")
    set(libs legi_perception)
  endif()
  legi_add_test(fuzz_${target}_corpus_test
    SOURCES corpus_test.cc ${PROJECT_SOURCE_DIR}/fuzz/${target}_fuzz.cc LIBS ${libs})
  target_include_directories(fuzz_${target}_corpus_test PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
  target_compile_definitions(fuzz_${target}_corpus_test PRIVATE LEGI_FUZZ_CORPUS="${target}")
endforeach()
