legi_add_test(control_test SOURCES abort_return_test.cc
              LIBS legi_control legi_sim legi_legipulation)
