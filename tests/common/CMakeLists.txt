legi_add_test(common_test SOURCES rng_test.cc robot_layout_test.cc LIBS legi_common)
