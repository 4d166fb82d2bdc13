add_executable(legipulate main.cc options.cc)
target_link_libraries(legipulate PRIVATE legi_batch legi_optimize legi_experiment CLI11::CLI11)
# only the shared libraries the program calls are loaded at its start (Debian's linker does so by
# default; others may not): the libraries' own dependencies, PCL's for the reference pipeline
# among them, stay out of `perceive --cloud`'s start (tests/cli/perceive_cloud_test.cc)
target_link_options(legipulate PRIVATE LINKER:--as-needed)
# the executable sits at build/legipulate (docs/architecture.md)
set_target_properties(legipulate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
