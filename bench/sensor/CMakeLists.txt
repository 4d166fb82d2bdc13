legi_add_bench(sensor_render_bench SOURCES render_bench.cc LIBS legi_sensor PkgConfig::TINYXML2)

# a depth frame of a scenario as PNG, to look at
add_executable(sensor_depth_snapshot depth_snapshot.cc)
target_link_libraries(sensor_depth_snapshot PRIVATE legi_sensor)
