# Mirrors lib/vibiso/control/: adaptive/, batch/, lq/.
vibiso_test(NAME control_me_lms_test
  SOURCES plant_fir_test.cc adaptive/me_lms_test.cc adaptive/band_filter_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_clear_box_test
  SOURCES adaptive/rls_test.cc adaptive/disturbance_effect_filter_test.cc
          adaptive/basis_delays_test.cc adaptive/frequency_tracker_test.cc
          adaptive/sine_cosine_test.cc adaptive/adaptive_basis_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_learning_gain_test SOURCES batch/learning_gain_test.cc
  LIBS vibiso::control)
vibiso_test(NAME control_partial_cancellation_test SOURCES batch/partial_cancellation_test.cc
  LIBS vibiso::control)
target_compile_definitions(control_partial_cancellation_test PRIVATE
  VIBISO_CONTROL_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/batch/reference")
vibiso_test(NAME control_fdcb_test SOURCES batch/frequency_domain_clear_box_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_adjoint_rc_test SOURCES batch/adjoint_rc_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_riccati_test SOURCES lq/riccati_test.cc LIBS vibiso::control)
vibiso_test(NAME control_lq_preview_test SOURCES lq/lq_preview_test.cc lq/lqff_controller_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_lqff_implementation_test
  SOURCES lq/lqff_implementation_test.cc lq/lqff_predictor_test.cc LIBS vibiso::control vibiso::plant)
# The large CAREX cases are committed compressed; unpacked into the build tree at configure time.
file(ARCHIVE_EXTRACT INPUT "${PROJECT_SOURCE_DIR}/data/riccati-benchmarks/carex_large_sparse.json.tar.gz"
  DESTINATION "${CMAKE_CURRENT_BINARY_DIR}/riccati")
target_compile_definitions(control_riccati_test PRIVATE
  VIBISO_RICCATI_CASES="${PROJECT_SOURCE_DIR}/data/riccati-benchmarks/riccati_cases.json"
  VIBISO_RICCATI_LARGE="${CMAKE_CURRENT_BINARY_DIR}/riccati/carex_large_sparse.json")
