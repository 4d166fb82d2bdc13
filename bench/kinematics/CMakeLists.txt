legi_add_bench(ik_bench SOURCES ik_bench.cc LIBS legi_kinematics)
# the analytic seed and the single-seed try (internal to legi_kinematics), for the restart counts
target_include_directories(ik_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/kinematics)
