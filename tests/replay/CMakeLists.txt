vibiso_test(NAME replay_metrics_test SOURCES metrics_test.cc LIBS vibiso::replay)
vibiso_test(NAME replay_closed_loop_test SOURCES closed_loop_test.cc
  LIBS vibiso::replay vibiso::plant)
vibiso_test(NAME replay_paper_comparison_test SOURCES paper_comparison_test.cc
  LIBS vibiso::replay vibiso::control vibiso::ident vibiso::scenario vibiso::io)
