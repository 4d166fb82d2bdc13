cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's VTK dependency (MPI target) needs it at generate time on Debian 12.
project(legipulate VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(LEGI_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LEGI_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(LEGI_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(mujoco 2.2 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto's SHA-256, for the records' provenance
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
# `optimize`: CMA-ES and xNES (Debian's libpagmo-dev); without it `optimize` is bad input saying
# what to install, and its tests are skipped
find_package(pagmo QUIET)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# sanitizers for every target of the project (not for MuJoCo, PCL and the other libraries it
# links): -DLEGI_SANITIZE=address,undefined (tools/sanitize.sh). Undefined behaviour aborts, so
# that a test that hits it fails; tests/CMakeLists.txt gives the tests the sanitizers' options
set(LEGI_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")
if(LEGI_SANITIZE)
  add_compile_options(-fsanitize=${LEGI_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${LEGI_SANITIZE})
  if(LEGI_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  if(LEGI_SANITIZE MATCHES "address")
    # under ASan Eigen stops trusting malloc's alignment and pads its blocks; PCL's libraries
    # (no ASan) do not, and a cloud PCL allocates is freed here: Eigen must allocate as they do
    add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()

# libFuzzer: coverage instrumentation in every target (whose other executables link libFuzzer
# without its main), fuzz/ links the fuzzers' main
if(LEGI_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LEGI_FUZZ needs clang's libFuzzer: configure with CXX=clang++ CC=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()

# where models/ and scenarios/ live unless LEGI_ROOT says otherwise at run time
set(LEGI_DEFAULT_ROOT "${PROJECT_SOURCE_DIR}")

# modules in the order of docs/architecture.md, each using only the ones before it, but for
# media (experiment links it; CMake does not mind the order)
foreach(module common scenario trajectory kinematics perception sim sensor rosbag legipulation
               control mission experiment batch optimize media cli)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()

if(LEGI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LEGI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(LEGI_FUZZ)
  add_subdirectory(fuzz)
endif()

# Installing (cmake --install build --prefix P): the program in P/bin, the data it reads
# (models/, scenarios/), the docs and the tools in P/share/legipulate; the installed program finds
# them relative to itself (src/common/paths.cc), LEGI_ROOT still overrides.
include(GNUInstallDirs)
install(TARGETS legipulate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY models scenarios docs DESTINATION ${CMAKE_INSTALL_DATADIR}/legipulate)
# the tools that work from the installed tree alone (the figures, the reports of a batch
# folder, the CI gate's power); the rest (set-up, sanitizers, fuzzing, benchmarks, comparisons,
# sweeps of a build) take a checkout and its build folder and stay in the checkout
install(PROGRAMS tools/make_figures.sh tools/plot_results.py tools/walk_report.py
                 tools/faults_report.py tools/ci_gate_power.py tools/plot_bag.py
                 tools/plot_optimize.py tools/compare_batches.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/legipulate/tools)
install(FILES tools/legi_python.py DESTINATION ${CMAKE_INSTALL_DATADIR}/legipulate/tools)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/legipulate)

# A Debian package of the installed files (cd build && cpack -G DEB): the shared libraries'
# packages found by dpkg-shlibdeps, ffmpeg (videos) and python3-matplotlib (figures) beside them
set(CPACK_PACKAGE_NAME legipulate)
set(CPACK_PACKAGE_VENDOR "legipulate developers")
set(CPACK_PACKAGE_CONTACT "legipulate developers <legipulate@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Simulation testbed for obstacle legipulation with a hexapod robot (MuJoCo, OSMesa, PCL)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "ffmpeg")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_GENERATOR DEB)
include(CPack)
