legi_add_test(legipulation_sim_test SOURCES legipulation_sim_test.cc
              LIBS legi_experiment legi_control legi_sim legi_legipulation)
