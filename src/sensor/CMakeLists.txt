find_package(ZLIB REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(legi_sensor STATIC gl_context.cc offscreen_scene.cc depth_renderer.cc d435_noise.cc
            depth_camera.cc image_io.cc)
target_link_libraries(legi_sensor PUBLIC legi_sim legi_scenario mujoco::mujoco Eigen3::Eigen
                      PRIVATE PkgConfig::OSMESA ZLIB::ZLIB)
