include(GoogleTest)
# -O0 for the test sources in the sanitizer build (cmake/BuildSpeed.cmake says why).
add_compile_options(${VIBISO_TEST_COMPILE_OPTIONS})

# vibiso_test_path(<var> <absolute path>): <var> = the path relative to the current test folder of
# the build tree, where CTest runs the tests (their working directory). The data paths compiled
# into the tests are relative so that their compile commands are the same in every clone (a clone
# in another folder then hits the compiler cache); a test binary run by hand is run from its own
# build folder (e.g. `cd build/tests/ident && ./ident_test`).
function(vibiso_test_path var path)
  file(RELATIVE_PATH rel "${CMAKE_CURRENT_BINARY_DIR}" "${path}")
  set(${var} "${rel}" PARENT_SCOPE)
endfunction()

set(VIBISO_SANITIZE_SHARDS 4 CACHE STRING "CTest entries per test executable under the sanitizers")

# vibiso_test(NAME <target> SOURCES <files...> LIBS <targets...>): one gtest binary per module
# file group, discovered into CTest. Tests may read data/ (VIBISO_DATA_DIR) and ../shared/data
# (VIBISO_SHARED_DATA_DIR, skipped when absent).
function(vibiso_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  vibiso_test_path(data "${PROJECT_SOURCE_DIR}/data")
  get_filename_component(shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
  vibiso_test_path(shared_data "${shared_data}")
  target_compile_definitions(${T_NAME} PRIVATE
    VIBISO_DATA_DIR="${data}" VIBISO_SHARED_DATA_DIR="${shared_data}")
  vibiso_use_pch(${T_NAME} TEST)
  if(VIBISO_SANITIZE)
    # Under ASan + UBSan each test executable runs as VIBISO_SANITIZE_SHARDS CTest entries, each
    # a gtest shard (every shard-th test) in one process, rather than one process per test:
    # there a process start and exit costs about 0.7 s of CPU (the sanitizers' static data is
    # relocated at start and scanned for leaks at exit), which over a thousand one-test
    # processes was half of the sanitizer run. The shards keep both cores busy. The Release
    # build keeps one entry per test. --gtest_brief prints the failures only.
    foreach(shard RANGE 1 ${VIBISO_SANITIZE_SHARDS})
      math(EXPR index "${shard} - 1")
      add_test(NAME ${T_NAME}_shard${shard} COMMAND ${T_NAME} --gtest_brief=1
        WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
      set_tests_properties(${T_NAME}_shard${shard} PROPERTIES TIMEOUT 1500
        ENVIRONMENT "GTEST_TOTAL_SHARDS=${VIBISO_SANITIZE_SHARDS};GTEST_SHARD_INDEX=${index}")
    endforeach()
  else()
    gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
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
