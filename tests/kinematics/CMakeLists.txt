legi_add_test(kinematics_test SOURCES leg_chain_test.cc reach_test.cc LIBS legi_kinematics)
# the closed-form solutions (internal to legi_kinematics)
target_include_directories(kinematics_test PRIVATE ${PROJECT_SOURCE_DIR}/src/kinematics)
