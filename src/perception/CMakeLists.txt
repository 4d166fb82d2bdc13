find_package(PCL 1.13 REQUIRED
             COMPONENTS common filters segmentation search kdtree octree sample_consensus features)

# obstacle identification; PCL stays inside reference_pipeline.cc (.pcd files are read and written
# without it: pcd_io.cc)
add_library(legi_perception STATIC
  cloud.cc
  obstacle_detector.cc
  pcd_io.cc
  perceive.cc
  reference_pipeline.cc
  stages.cc
  synthetic_scene.cc)
target_include_directories(legi_perception PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(legi_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(legi_perception
  PUBLIC legi_common legi_scenario Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${PCL_LIBRARIES})
