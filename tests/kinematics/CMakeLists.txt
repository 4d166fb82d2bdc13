legi_add_test(kinematics_test SOURCES leg_chain_test.cc reach_test.cc LIBS legi_kinematics)
