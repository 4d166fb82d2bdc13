# the robot's decisions (when to look, act, which leg, retry, walk): detections and bus readings
# only. It must not link legi_sim, legi_sensor or MuJoCo (tests/mission checks the binary).
add_library(legi_mission STATIC mission.cc walk_path.cc)
target_link_libraries(legi_mission PUBLIC legi_control legi_perception legi_kinematics legi_scenario)
