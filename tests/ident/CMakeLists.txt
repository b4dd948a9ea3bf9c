vibiso_test(NAME ident_test
  SOURCES arx_test.cc canonical_test.cc modes_test.cc disturbance_free_test.cc okid_test.cc
          subspace_test.cc tone_fit_test.cc validation_test.cc identify_test.cc
          identify_preprocessing_test.cc lines_test.cc order_selection_test.cc
          model_evidence_test.cc identify_memory_test.cc frequency_points_test.cc
  LIBS vibiso::ident vibiso::scenario vibiso::files vibiso::stages vibiso::plant)
