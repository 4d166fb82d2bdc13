legi_add_test(sim_model_test SOURCES model_test.cc LIBS legi_sim legi_kinematics)
legi_add_test(sim_standing_test SOURCES standing_test.cc LIBS legi_sim legi_control)
legi_add_test(sim_servo_test SOURCES servo_test.cc LIBS legi_sim)
legi_add_test(sim_world_test SOURCES world_test.cc LIBS legi_sim)
