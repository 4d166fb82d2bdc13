legi_add_test(control_test SOURCES abort_return_test.cc alloc_counter.cc
              LIBS legi_control legi_sim legi_legipulation)
