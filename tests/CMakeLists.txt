find_package(GTest REQUIRED)
include(GoogleTest)

# legi_add_test(NAME source... LIBS lib...): one GoogleTest binary, registered with CTest as
# "<folder>/<Suite>.<Test>" so that `ctest -R <folder>/` runs one module's tests.
# Tests find the project's data (models, scenarios, tests/data) through LEGI_SOURCE_DIR.
function(legi_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE LEGI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LEGI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TEST_PREFIX "${folder}/"
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

foreach(dir scenario kinematics sim control experiment batch cli trajectory perception sensor legipulation
               media tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
