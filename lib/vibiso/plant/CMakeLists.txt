# plant: continuous/discrete state space maths and the built-in plants.
add_library(vibiso_plant
  c2d.cc
  simulate.cc
  frequency_response.cc
  uqp.cc
  naval_mount.cc
  hampton.cc
  hampton_lq.cc
  random_mimo.cc
  builtin.cc
)
add_library(vibiso::plant ALIAS vibiso_plant)
vibiso_use_pch(vibiso_plant LIB)
target_link_libraries(vibiso_plant PUBLIC vibiso::core PRIVATE fmt::fmt)
