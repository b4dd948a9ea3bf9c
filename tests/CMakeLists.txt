include(GoogleTest)
# -O0 for the test sources in the sanitizer build (cmake/BuildSpeed.cmake says why).
add_compile_options(${VIBISO_TEST_COMPILE_OPTIONS})

# vibiso_test(NAME <target> SOURCES <files...> LIBS <targets...>): one gtest binary per module
# file group, discovered into CTest. Tests may read data/ (VIBISO_DATA_DIR) and ../shared/data
# (VIBISO_SHARED_DATA_DIR, skipped when absent).
function(vibiso_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${T_NAME} PRIVATE
    VIBISO_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    VIBISO_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  vibiso_use_pch(${T_NAME} TEST)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(files)
add_subdirectory(dsp)
add_subdirectory(plant)
add_subdirectory(scenario)
add_subdirectory(ident)
add_subdirectory(control)
add_subdirectory(replay)
add_subdirectory(report)
add_subdirectory(stages)
add_subdirectory(architecture)
add_subdirectory(cli)
