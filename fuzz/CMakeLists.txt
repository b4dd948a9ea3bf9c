# Fuzz harnesses, one per reader (docs/build.md, "Fuzzing"): each <name>_fuzz.cc defines
# LLVMFuzzerTestOneInput. Every tree builds each as fuzz_<name>_replay (replay_main.cc: runs the
# files it is given once each, no libFuzzer), and the suite replays tests/fuzz/<name>/ (the
# regression inputs of the defects found, and a few seeds) with it. The sanitizer tree built with
# clang (`make test SANITIZE=1`) also builds each as the libFuzzer target fuzz_<name>, which
# `make fuzz` (scripts/fuzz.sh) runs; there the libraries holding the readers are compiled with
# coverage instrumentation (-fsanitize=fuzzer-no-link) so that coverage guides the fuzzer. The
# instrumentation only adds counters: the tests linking these libraries run as before.
set(VIBISO_FUZZ_HARNESSES table mat wav hdf5 study set)
set(_vibiso_fuzz_libs_table vibiso::files)
set(_vibiso_fuzz_libs_mat vibiso::files)
set(_vibiso_fuzz_libs_wav vibiso::files)
set(_vibiso_fuzz_libs_hdf5 vibiso::files vibiso::report)
set(_vibiso_fuzz_libs_study vibiso::files vibiso::stages)
set(_vibiso_fuzz_libs_set vibiso::files tomlplusplus::tomlplusplus)

set(VIBISO_LIBFUZZER OFF)
if(VIBISO_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(VIBISO_LIBFUZZER ON)
  # files holds every reader; report holds the report's readers of replay, model and ff files.
  foreach(lib vibiso_files vibiso_report)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

foreach(h IN LISTS VIBISO_FUZZ_HARNESSES)
  add_executable(fuzz_${h}_replay ${h}_fuzz.cc replay_main.cc)
  target_link_libraries(fuzz_${h}_replay PRIVATE ${_vibiso_fuzz_libs_${h}})
  target_include_directories(fuzz_${h}_replay PRIVATE ${PROJECT_SOURCE_DIR})
  vibiso_use_pch(fuzz_${h}_replay LIB)
  if(VIBISO_LIBFUZZER)
    add_executable(fuzz_${h} ${h}_fuzz.cc)
    target_link_libraries(fuzz_${h} PRIVATE ${_vibiso_fuzz_libs_${h}})
    target_include_directories(fuzz_${h} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endif()
  if(VIBISO_BUILD_TESTS)
    add_test(NAME fuzz_${h}_regressions
      COMMAND fuzz_${h}_replay "${PROJECT_SOURCE_DIR}/tests/fuzz/${h}")
  endif()
endforeach()
