legi_add_test(mission_test SOURCES mission_test.cc LIBS legi_mission)

# the decisions cannot reach the simulation: the binary above links legi_mission alone; the
# check's own control runs it on a test binary that links the simulation
set(mission_includes ${PROJECT_SOURCE_DIR}/include
    "$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>"
    "$<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>"
    "$<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>")
add_test(NAME mission/Isolation.ReachesNoSimulation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/isolation.sh $<TARGET_FILE:mission_test>
                 ${PROJECT_SOURCE_DIR}/include/legi/mission/mission.h ${CMAKE_CXX_COMPILER}
                 ${mission_includes})
add_test(NAME mission/Isolation.CheckSeesASimulationWhereThereIsOne
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/isolation.sh --expect-reach
                 $<TARGET_FILE:control_test> ${PROJECT_SOURCE_DIR}/include/legi/sim/world.h
                 ${CMAKE_CXX_COMPILER} ${mission_includes})
legi_add_test(mission_walk_path_test SOURCES walk_path_test.cc LIBS legi_mission)
