cmake_minimum_required(VERSION 3.25)
project(vibiso VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VIBISO_BUILD_TESTS "Build the GoogleTest suite and CLI tests" ON)
option(VIBISO_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(VIBISO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VIBISO_ASSERTIONS "Keep assert() active in optimised builds" ON)
option(VIBISO_BUILD_TOOLS "Build the by-hand tools that no test runs (tests/plant/plant_modes)" ON)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(VIBISO_ASSERTIONS)
  # Release builds define NDEBUG; internal invariants stay checked in every build we test.
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
endif()
if(VIBISO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)
include(cmake/BuildSpeed.cmake)  # precompiled headers; -O0 test sources under sanitizers

configure_file(lib/vibiso/core/version.h.in ${CMAKE_BINARY_DIR}/generated/vibiso/core/version.h @ONLY)

add_subdirectory(lib/vibiso)
add_subdirectory(apps/vibiso)

if(VIBISO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VIBISO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)  # fuzz harnesses (replayed by the suite; libFuzzer targets under ASan)

# Every executable links the Eigen instances' objects itself, ahead of every archive
# (lib/vibiso/core/CMakeLists.txt says why). Walks every folder, so a new executable needs
# nothing.
function(vibiso_link_eigen_instances dir)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_sources(${t} PRIVATE $<TARGET_OBJECTS:vibiso_eigen_instances>)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    vibiso_link_eigen_instances("${d}")
  endforeach()
endfunction()
vibiso_link_eigen_instances("${PROJECT_SOURCE_DIR}")
