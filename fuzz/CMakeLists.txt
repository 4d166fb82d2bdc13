# libFuzzer targets (LEGI_FUZZ=ON, clang only; tools/fuzz.sh, tests/fuzz/README.md). The
# libraries carry coverage instrumentation (-fsanitize=fuzzer-no-link, top-level CMakeLists.txt);
# only these executables link libFuzzer's main.
function(legi_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

legi_add_fuzzer(scenario_fuzz LIBS legi_scenario)
legi_add_fuzzer(pcd_fuzz LIBS legi_perception)
