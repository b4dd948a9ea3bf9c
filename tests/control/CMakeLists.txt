vibiso_test(NAME control_me_lms_test SOURCES plant_fir_test.cc me_lms_test.cc band_filter_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_clear_box_test
  SOURCES rls_test.cc disturbance_effect_filter_test.cc basis_delays_test.cc
          frequency_tracker_test.cc sine_cosine_test.cc adaptive_basis_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_feedforward_file_test SOURCES feedforward_file_test.cc
  LIBS vibiso::control vibiso::io vibiso_hdf5)
vibiso_test(NAME control_learning_gain_test SOURCES learning_gain_test.cc LIBS vibiso::control)
vibiso_test(NAME control_partial_cancellation_test SOURCES partial_cancellation_test.cc
  LIBS vibiso::control)
target_compile_definitions(control_partial_cancellation_test PRIVATE
  VIBISO_CONTROL_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference")
vibiso_test(NAME control_fdcb_test SOURCES frequency_domain_clear_box_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_adjoint_rc_test SOURCES adjoint_rc_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_riccati_test SOURCES riccati_test.cc LIBS vibiso::control)
vibiso_test(NAME control_lq_preview_test SOURCES lq_preview_test.cc lqff_controller_test.cc
  LIBS vibiso::control vibiso::plant)
# The large CAREX cases are committed compressed; unpacked into the build tree at configure time.
file(ARCHIVE_EXTRACT INPUT "${PROJECT_SOURCE_DIR}/data/riccati-benchmarks/carex_large_sparse.json.tar.gz"
  DESTINATION "${CMAKE_CURRENT_BINARY_DIR}/riccati")
target_compile_definitions(control_riccati_test PRIVATE
  VIBISO_RICCATI_CASES="${PROJECT_SOURCE_DIR}/data/riccati-benchmarks/riccati_cases.json"
  VIBISO_RICCATI_LARGE="${CMAKE_CURRENT_BINARY_DIR}/riccati/carex_large_sparse.json")
