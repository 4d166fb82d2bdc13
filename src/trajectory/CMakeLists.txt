add_library(legi_trajectory STATIC bezier.cc orientation.cc trajectory.cc)
target_include_directories(legi_trajectory PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(legi_trajectory PUBLIC Eigen3::Eigen)
