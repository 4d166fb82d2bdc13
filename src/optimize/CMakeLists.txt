# the generated benchmark and the optimiser over it (pagmo2's CMA-ES and xNES, Debian's
# libpagmo-dev)
add_library(legi_optimize STATIC generate.cc candidates.cc plan.cc history.cc optimize.cc)
target_link_libraries(legi_optimize PUBLIC legi_batch nlohmann_json::nlohmann_json
                      PRIVATE Pagmo::pagmo Eigen3::Eigen yaml-cpp)
