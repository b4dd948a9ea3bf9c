# ident: clear-box identification (ARX least squares, canonical and modal forms, disturbance
# modes, disturbance-free model), OKID/ERA, tone refinement (Ceres) and validation. In-memory
# types only: the model file is files/model_file.h, the identify stage stages/identify_stage.h.
vibiso_module(ident
  arx.cc
  canonical.cc
  modes.cc
  disturbance_free.cc
  okid.cc
  order_selection.cc
  subspace.cc
  tone_fit.cc
  lines.cc
  validation.cc
  model_evidence.cc
  frequency_points.cc
  identify.cc
)
target_link_libraries(vibiso_ident
  PUBLIC vibiso::core vibiso::dsp nlohmann_json::nlohmann_json
  PRIVATE Ceres::ceres vibiso::plant)
