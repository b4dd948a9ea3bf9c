vibiso_test(NAME replay_test
  SOURCES metrics_test.cc closed_loop_test.cc repetition_metrics_test.cc
          uncontrolled_record_test.cc batch_metrics_test.cc model_error_test.cc
          clip_repair_test.cc
  LIBS vibiso::replay vibiso::control vibiso::plant)
# The section 4 comparison shares one expensive set-up (two simulations, an identification, six
# replays) between its tests, so it runs as one CTest entry rather than one process per test.
add_executable(replay_paper_comparison_test paper_comparison_test.cc)
target_link_libraries(replay_paper_comparison_test PRIVATE vibiso::replay vibiso::control
  vibiso::ident vibiso::scenario vibiso::files vibiso::stages GTest::gtest GTest::gtest_main)
target_include_directories(replay_paper_comparison_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
vibiso_use_pch(replay_paper_comparison_test TEST)
add_test(NAME replay_paper_comparison COMMAND replay_paper_comparison_test)
# COST: one of the longest entries; ctest starts the costliest first, so it does not end the run.
set_tests_properties(replay_paper_comparison PROPERTIES TIMEOUT 600 COST 60)
