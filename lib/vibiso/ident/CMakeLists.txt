# ident: clear-box identification (ARX least squares, canonical and modal forms, disturbance
# modes, disturbance-free model), OKID/ERA, tone refinement (Ceres) and validation.
add_library(vibiso_ident
  arx.cc
  canonical.cc
  modes.cc
  disturbance_free.cc
  okid.cc
  tone_fit.cc
  validation.cc
)
add_library(vibiso::ident ALIAS vibiso_ident)
target_link_libraries(vibiso_ident PUBLIC vibiso::core PRIVATE Ceres::ceres)
