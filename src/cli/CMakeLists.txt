add_executable(legipulate main.cc)
target_link_libraries(legipulate PRIVATE legi_batch legi_experiment CLI11::CLI11)
# the executable sits at build/legipulate (docs/architecture.md)
set_target_properties(legipulate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
