# plant: continuous/discrete state space maths and the built-in plants.
vibiso_module(plant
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
target_link_libraries(vibiso_plant PUBLIC vibiso::core PRIVATE fmt::fmt)
