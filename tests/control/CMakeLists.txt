vibiso_test(NAME control_me_lms_test SOURCES plant_fir_test.cc me_lms_test.cc band_filter_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_clear_box_test
  SOURCES rls_test.cc disturbance_effect_filter_test.cc basis_delays_test.cc
          frequency_tracker_test.cc sine_cosine_test.cc adaptive_basis_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_feedforward_file_test SOURCES feedforward_file_test.cc
  LIBS vibiso::control vibiso::io vibiso_hdf5)
