find_package(GTest REQUIRED)
include(GoogleTest)

# Under LEGI_SANITIZE every test runs with the sanitizers' options and the suppressions of
# third-party leaks in tools/sanitizers/lsan.supp (CTest's ENVIRONMENT; the CLI that the tests
# start inherits it). tools/sanitize.sh builds and runs that suite.
set(LEGI_TEST_ENVIRONMENT "")
if(LEGI_SANITIZE)
  set(supp ${PROJECT_SOURCE_DIR}/tools/sanitizers)
  set(LEGI_TEST_ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1"
      "LSAN_OPTIONS=suppressions=${supp}/lsan.supp:print_suppressions=0"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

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
  if(LEGI_TEST_ENVIRONMENT)
    # set after discovery (gtest_discover_tests' PROPERTIES cannot carry a list)
    set(env_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_environment.cmake)
    file(WRITE ${env_file} "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} "
                           "PROPERTIES ENVIRONMENT \"${LEGI_TEST_ENVIRONMENT}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${env_file})
  endif()
endfunction()

foreach(dir common scenario kinematics sim control mission experiment batch optimize cli slurm trajectory perception sensor rosbag legipulation
               media tools fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# docs/records.md documents every field a real record and batch summary hold
add_test(NAME docs/RecordFieldsAreDocumented
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/docs/record_fields_documented.py
                 $<TARGET_FILE:legipulate> ${PROJECT_SOURCE_DIR})
set_tests_properties(docs/RecordFieldsAreDocumented PROPERTIES TIMEOUT 300)

# the project's rule on source sizes: no function in src/ over 80 lines, no file over 500
add_test(NAME style/SourceSizes COMMAND ${PROJECT_SOURCE_DIR}/tools/function_lengths.sh 5 80 500)
set_tests_properties(style/SourceSizes PROPERTIES SKIP_RETURN_CODE 77)
