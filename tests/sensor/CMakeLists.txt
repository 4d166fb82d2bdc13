legi_add_test(sensor_camera_params_test SOURCES camera_params_test.cc LIBS legi_scenario)
legi_add_test(sensor_render_test SOURCES render_test.cc LIBS legi_sensor)
legi_add_test(sensor_noise_test SOURCES noise_test.cc LIBS legi_sensor)
legi_add_test(sensor_camera_test SOURCES camera_test.cc LIBS legi_sensor)
