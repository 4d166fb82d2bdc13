add_library(legi_common STATIC paths.cc)
target_include_directories(legi_common PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(legi_common PRIVATE LEGI_DEFAULT_ROOT="${LEGI_DEFAULT_ROOT}"
                           LEGI_VERSION="${PROJECT_VERSION}")
