# Build-time helpers that change how fast vibiso builds, never what it builds.
#
# VIBISO_PCH (default ON): the standard, Eigen and (for tests) GoogleTest headers
# that most translation units include are parsed once per build into two precompiled headers,
# one for the libraries and the app and one for the test executables, and every target reuses
# one of them (REUSE_FROM), so the flags match by construction. The sanitizer build has its own
# build tree and so its own PCH. The PCH is force-included: a source that forgets an #include
# still compiles with it, so every source keeps including what it uses; -DVIBISO_PCH=OFF builds
# without it (and shows any such omission).
#
# Measured and left out: lld or gold instead of GNU ld (the same CPU time on these links). The
# Makefile configures new build trees with Ninja when it is installed: with the unity build's
# few long units, make's rule that a target's sources wait for the libraries it links left a
# core idle for much of the build. The tests are grouped into one executable per module or family (tests/*/CMakeLists.txt) so
# that the unity build below has batches to share.

# ccache (Debian package ccache; scripts/install-deps.sh installs it), when it is on the PATH and
# VIBISO_CCACHE is ON (the default): every compile goes through it. CCACHE_BASEDIR is the source
# tree, so the paths it hashes are relative to it: a fresh clone in another folder, with its build
# tree inside it as `make` puts it (build/, build-asan/), hits the cache the earlier clone filled.
# The sloppiness settings let it cache the units that use the precompiled header (their hash then
# covers the header's text, not its time stamps). The cache is ccache's own (~/.cache/ccache, or
# $CCACHE_DIR); `ccache -s` shows its hits.
option(VIBISO_CCACHE "Compile through ccache when it is installed" ON)
find_program(VIBISO_CCACHE_PROGRAM ccache)
if(VIBISO_CCACHE AND VIBISO_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(_vibiso_ccache ${CMAKE_COMMAND} -E env "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}" CCACHE_NOHASHDIR=1
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
      ${VIBISO_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_vibiso_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_vibiso_ccache})
  set(VIBISO_USING_CCACHE ON)
endif()

# Paths relative to the source tree in __FILE__ (assert messages: "lib/vibiso/dsp/real_fft.cc")
# and in the debug information (gdb: run it from the source tree, or `directory` it there): with
# absolute paths every unit that asserts, and every unit of the sanitizer build (-g1), differs
# from clone to clone, and a fresh clone in another folder misses the cache for it. ccache then
# need not hash the working directory either (CCACHE_NOHASHDIR above).
add_compile_options("-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=")

# A clang precompiled header records the absolute paths of the tree it was built in, and ccache
# hashes it whole, so no other folder's build could reuse an object made with it. With clang and
# ccache the units therefore parse their headers (about 1.3 s more a unit, docs/build.md) and a
# fresh clone elsewhere hits the cache; -DVIBISO_PCH=ON overrides.
set(_vibiso_pch_default ON)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND VIBISO_USING_CCACHE)
  set(_vibiso_pch_default OFF)
endif()
option(VIBISO_PCH "Precompile the common standard, Eigen and GoogleTest headers"
       ${_vibiso_pch_default})

# VIBISO_UNITY (default ON): each library and test executable compiles its sources in batches of
# VIBISO_UNITY_BATCH, one translation unit a batch (CMake's unity build). The Eigen
# decompositions and products a batch's files use are then instantiated and compiled once a
# batch instead of once a file, which is where the build's time goes (docs/build.md). It needs
# every file-scope name (anonymous namespace, static) to be unique within its library or test
# executable. -DVIBISO_UNITY=OFF compiles file by file (quicker to rebuild one edited file).
option(VIBISO_UNITY "Compile each target's sources in batches (unity build)" ON)
set(VIBISO_UNITY_BATCH 6 CACHE STRING "Sources per unity-build batch")
if(VIBISO_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE ${VIBISO_UNITY_BATCH})
endif()

# Measured per translation unit (g++ 12, -O3): parsing <Eigen/Core> with the standard headers
# costs about 1.7 s, loading it precompiled about 0.6 s; <gtest/gtest.h> adds about 1.5 s parsed.
# nlohmann/json.hpp and gmock are left out: loading them precompiled costs every unit more than
# parsing them costs the few units that include them.
set(VIBISO_PCH_LIB_HEADERS
  <algorithm> <cassert> <cmath> <complex> <cstdint> <cstdio> <cstring> <functional> <limits>
  <memory> <optional> <random> <sstream> <string> <utility> <vector>
  <Eigen/Core> <Eigen/Dense> "${PROJECT_SOURCE_DIR}/lib/vibiso/core/eigen_instances.h")
set(VIBISO_PCH_TEST_HEADERS ${VIBISO_PCH_LIB_HEADERS} <gtest/gtest.h>)

# Test sources (not the libraries they test) compile at a lower optimisation level than the
# libraries: the work of a test is in the library code it calls, and nothing a test checks
# depends on how its own code is optimised. The sanitizer build compiles them at -O0 (half the
# compile time of -O1 under ASan+UBSan, the same test run time, nothing the sanitizers check
# optimised away); the Release build at -O1 (measured on tests/plant/hampton_lq_test.cc, an
# Eigen-heavy unit: 65 s at -O3, 55 s at -O1, 49 s at -O0; -O1 keeps the tests' own loops
# fast). tests/CMakeLists.txt applies it, and the test PCH is built with the same flags.
set(VIBISO_TEST_COMPILE_OPTIONS -O1)
if(VIBISO_SANITIZE)
  set(VIBISO_TEST_COMPILE_OPTIONS -O0)
endif()

# lib/vibiso/core/eigen_instances.h declares the Eigen decompositions and kernels that vibiso_core
# compiles once; every unit must see it (it is in the precompiled header; without one, it is
# force-included).
if(NOT VIBISO_PCH)
  add_compile_options(-include "${PROJECT_SOURCE_DIR}/lib/vibiso/core/eigen_instances.h")
endif()

if(VIBISO_PCH)
  # With ccache, GCC must keep the precompiled header's #pragma in the preprocessed text, or
  # ccache refuses every unit that uses it ("could not use precompiled header"); clang must
  # leave the build time out of the precompiled header, or no later build can reuse an object.
  if(VIBISO_USING_CCACHE OR CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options(-fpch-preprocess)
    elseif(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      add_compile_options("SHELL:-Xclang -fno-pch-timestamp")
    endif()
  endif()
  # Two object libraries that own the precompiled headers; their one source is empty.
  set(_vibiso_pch_stub "${CMAKE_BINARY_DIR}/generated/pch_stub.cc")
  file(CONFIGURE OUTPUT "${_vibiso_pch_stub}"
    CONTENT "// Compiled only so that its target owns the shared precompiled header.\n")
  add_library(vibiso_pch_lib OBJECT "${_vibiso_pch_stub}")
  target_link_libraries(vibiso_pch_lib PRIVATE Eigen3::Eigen)
  target_precompile_headers(vibiso_pch_lib PRIVATE ${VIBISO_PCH_LIB_HEADERS})
  if(VIBISO_BUILD_TESTS)
    add_library(vibiso_pch_test OBJECT "${_vibiso_pch_stub}")
    target_link_libraries(vibiso_pch_test PRIVATE Eigen3::Eigen GTest::gtest)
    target_compile_options(vibiso_pch_test PRIVATE ${VIBISO_TEST_COMPILE_OPTIONS})
    target_precompile_headers(vibiso_pch_test PRIVATE ${VIBISO_PCH_TEST_HEADERS})
  endif()
endif()

# vibiso_use_pch(<target> LIB|TEST): <target> reuses the library or the test PCH.
function(vibiso_use_pch target kind)
  if(NOT VIBISO_PCH)
    return()
  endif()
  if(kind STREQUAL "TEST")
    target_precompile_headers(${target} REUSE_FROM vibiso_pch_test)
  else()
    target_precompile_headers(${target} REUSE_FROM vibiso_pch_lib)
  endif()
endfunction()
