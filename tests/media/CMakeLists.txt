# media tests, named "media/<Suite>.<Test>" in CTest so that `ctest -R media` runs them all
# (legi_add_test's settings otherwise); they need the ffmpeg and ffprobe programs
function(legi_add_media_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE LEGI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LEGI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TEST_PREFIX "media/"
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

legi_add_media_test(media_ffmpeg_writer_test SOURCES ffmpeg_writer_test.cc LIBS legi_media)
legi_add_media_test(media_trial_video_test SOURCES trial_video_test.cc LIBS legi_media legi_sensor)
