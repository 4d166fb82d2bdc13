legi_add_test(scenario_test SOURCES scenario_test.cc LIBS legi_scenario)
