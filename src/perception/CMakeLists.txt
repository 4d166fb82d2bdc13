find_package(PCL 1.13 REQUIRED
             COMPONENTS common filters segmentation search kdtree octree sample_consensus)
# the components' libraries themselves, not PCL_LIBRARIES nor the components' targets: those
# also carry every VTK library PCL was built with (segmentation -> features -> 2d -> vtk),
# rendering, Qt and GLX among them, which a link without --as-needed (the sanitizer build's)
# keeps, and libGLX must not load beside OSMesa
set(LEGI_PCL_LIBRARIES)
foreach(component COMMON FILTERS SEGMENTATION SEARCH KDTREE OCTREE SAMPLE_CONSENSUS)
  list(APPEND LEGI_PCL_LIBRARIES ${PCL_${component}_LIBRARY})
endforeach()

# obstacle identification; PCL stays inside reference_pipeline.cc (.pcd files are read and written
# without it: pcd_io.cc, pcd_header.cc, lzf.cc)
add_library(legi_perception STATIC
  cloud.cc
  clusters.cc
  ground_ransac.cc
  lzf.cc
  obstacle_detector.cc
  passthrough.cc
  pcd_header.cc
  pcd_io.cc
  perceive.cc
  reference_pipeline.cc
  stages.cc
  synthetic_scene.cc
  voxel_grid.cc)
target_include_directories(legi_perception PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(legi_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(legi_perception
  PUBLIC legi_common legi_scenario Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${LEGI_PCL_LIBRARIES})
