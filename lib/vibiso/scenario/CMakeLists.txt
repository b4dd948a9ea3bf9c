# scenario: disturbances, excitations, the in-memory scenario, the built-in scenarios' texts and
# simulation to a Log. Parsing a scenario's TOML is files/scenario_file.h.
add_library(vibiso_scenario
  disturbance.cc
  excitation.cc
  scenario.cc
  builtin_scenarios.cc
  simulate_scenario.cc
)
add_library(vibiso::scenario ALIAS vibiso_scenario)
vibiso_use_pch(vibiso_scenario LIB)
target_link_libraries(vibiso_scenario PUBLIC vibiso::core vibiso::plant)
