# control: the cancellation controllers (multiple-error LMS, clear-box sine/cosine and adaptive
# basis with RLS, the batch frequency-domain clear box and adjoint repetitive control), the plant FIR they filter through, the feedforward file and the synthesize
# stage.
add_library(vibiso_control
  plant_fir.cc
  model_plant.cc
  band_filter.cc
  me_lms.cc
  rls.cc
  disturbance_effect_filter.cc
  basis_delays.cc
  frequency_tracker.cc
  sine_cosine.cc
  adaptive_basis.cc
  feedforward_file.cc
  learning_gain.cc
  partial_cancellation.cc
  frequency_domain_clear_box.cc
  adjoint_rc.cc
  batch_design.cc
  riccati.cc
  lq_preview.cc
  lq_table1.cc
  lqff_controller.cc
  lqff_stage.cc
  synthesize_stage.cc
)
add_library(vibiso::control ALIAS vibiso_control)
vibiso_use_pch(vibiso_control LIB)
target_link_libraries(vibiso_control
  PUBLIC vibiso::core vibiso::dsp vibiso::ident nlohmann_json::nlohmann_json
  PRIVATE vibiso::io vibiso::plant vibiso_hdf5 PkgConfig::NLOPT ${LAPACK_LIBRARIES})
