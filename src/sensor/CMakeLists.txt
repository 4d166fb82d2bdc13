find_package(ZLIB REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# OSMesa is not linked: gl_context.cc loads it by its soname when the first GL context is made,
# so that a command that renders nothing does not pay for loading it (and LLVM) at start
find_library(LEGI_OSMESA_LIBRARY NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
get_filename_component(osmesa_file ${LEGI_OSMESA_LIBRARY} REALPATH)
get_filename_component(osmesa_file ${osmesa_file} NAME)
string(REGEX MATCH "^lib[^.]+[.]so[.][0-9]+" osmesa_soname ${osmesa_file})
if(NOT osmesa_soname)
  set(osmesa_soname ${osmesa_file})
endif()

add_library(legi_sensor STATIC gl_context.cc offscreen_scene.cc depth_renderer.cc d435_noise.cc
            depth_camera.cc image_io.cc)
target_include_directories(legi_sensor PRIVATE ${OSMESA_INCLUDE_DIRS})
target_compile_definitions(legi_sensor PRIVATE LEGI_OSMESA_SONAME="${osmesa_soname}")
target_link_libraries(legi_sensor PUBLIC legi_sim legi_scenario mujoco::mujoco Eigen3::Eigen
                      PRIVATE ZLIB::ZLIB ${CMAKE_DL_LIBS})
