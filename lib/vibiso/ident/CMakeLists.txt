# ident: clear-box identification (ARX least squares, canonical and modal forms, disturbance
# modes, disturbance-free model), OKID/ERA, tone refinement (Ceres), validation, and the
# identify stage with its model file.
add_library(vibiso_ident
  arx.cc
  canonical.cc
  modes.cc
  disturbance_free.cc
  okid.cc
  tone_fit.cc
  validation.cc
  identify.cc
  model_groups.cc
  model_file.cc
  identify_stage.cc
)
add_library(vibiso::ident ALIAS vibiso_ident)
vibiso_use_pch(vibiso_ident LIB)
target_link_libraries(vibiso_ident
  PUBLIC vibiso::core vibiso::dsp nlohmann_json::nlohmann_json
  PRIVATE vibiso::io vibiso_hdf5 vibiso::scenario tomlplusplus::tomlplusplus Ceres::ceres)
