# Mirrors lib/vibiso/control/: adaptive/, batch/, lq/.
vibiso_test(NAME control_adaptive_test
  SOURCES plant_fir_test.cc adaptive/me_lms_test.cc adaptive/band_filter_test.cc
          adaptive/rls_test.cc adaptive/disturbance_effect_filter_test.cc
          adaptive/basis_delays_test.cc adaptive/frequency_tracker_test.cc
          adaptive/sine_cosine_test.cc adaptive/adaptive_basis_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test(NAME control_batch_test
  SOURCES batch/learning_gain_test.cc batch/partial_cancellation_test.cc
          batch/frequency_domain_clear_box_test.cc batch/adjoint_rc_test.cc
          batch/robust_convergence_test.cc
  LIBS vibiso::control vibiso::plant)
vibiso_test_path(control_reference "${CMAKE_CURRENT_SOURCE_DIR}/batch/reference")
target_compile_definitions(control_batch_test PRIVATE
  VIBISO_CONTROL_REFERENCE_DIR="${control_reference}")
vibiso_test(NAME control_lq_test
  SOURCES lq/riccati_test.cc lq/lq_preview_test.cc lq/lqff_controller_test.cc
          lq/lqff_implementation_test.cc lq/lqff_predictor_test.cc
  LIBS vibiso::control vibiso::plant)
# The large CAREX cases are committed compressed; unpacked into the build tree at configure time.
file(ARCHIVE_EXTRACT INPUT "${PROJECT_SOURCE_DIR}/data/riccati-benchmarks/carex_large_sparse.json.tar.gz"
  DESTINATION "${CMAKE_CURRENT_BINARY_DIR}/riccati")
vibiso_test_path(riccati_cases "${PROJECT_SOURCE_DIR}/data/riccati-benchmarks/riccati_cases.json")
target_compile_definitions(control_lq_test PRIVATE
  VIBISO_RICCATI_CASES="${riccati_cases}"
  VIBISO_RICCATI_LARGE="riccati/carex_large_sparse.json")
