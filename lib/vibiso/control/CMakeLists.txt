# control: the cancellation controllers (multiple-error LMS, clear-box sine/cosine and adaptive
# basis with RLS), the plant FIR they filter through, the feedforward file and the synthesize
# stage.
add_library(vibiso_control
  plant_fir.cc
  band_filter.cc
  me_lms.cc
  rls.cc
  disturbance_effect_filter.cc
  basis_delays.cc
  frequency_tracker.cc
  sine_cosine.cc
  adaptive_basis.cc
  feedforward_file.cc
  synthesize_stage.cc
)
add_library(vibiso::control ALIAS vibiso_control)
target_link_libraries(vibiso_control
  PUBLIC vibiso::core vibiso::dsp vibiso::ident nlohmann_json::nlohmann_json
  PRIVATE vibiso::io vibiso_hdf5)
