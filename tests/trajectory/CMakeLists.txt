legi_add_test(trajectory_test SOURCES bezier_test.cc orientation_test.cc trajectory_test.cc
              LIBS legi_trajectory)
