# ident: clear-box identification (ARX least squares, canonical and modal forms).
add_library(vibiso_ident
  arx.cc
  canonical.cc
  modes.cc
  disturbance_free.cc
)
add_library(vibiso::ident ALIAS vibiso_ident)
target_link_libraries(vibiso_ident PUBLIC vibiso::core)
