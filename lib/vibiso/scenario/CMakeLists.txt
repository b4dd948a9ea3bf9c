# scenario: disturbances, excitations, built-in and TOML scenarios, and simulation to a Log.
add_library(vibiso_scenario
  disturbance.cc
  excitation.cc
  toml_tree.cc
  scenario.cc
  builtin_scenarios.cc
  simulate_scenario.cc
)
add_library(vibiso::scenario ALIAS vibiso_scenario)
vibiso_use_pch(vibiso_scenario LIB)
target_link_libraries(vibiso_scenario
  PUBLIC vibiso::core vibiso::plant
  PRIVATE vibiso::io tomlplusplus::tomlplusplus fmt::fmt)
