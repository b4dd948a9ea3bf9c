# scenario: disturbances, excitations, the in-memory scenario, the built-in scenarios' texts and
# simulation to a Log. Parsing a scenario's TOML is files/scenario_file.h.
vibiso_module(scenario
  disturbance.cc
  excitation.cc
  scenario.cc
  builtin_scenarios.cc
  simulate_scenario.cc
)
target_link_libraries(vibiso_scenario PUBLIC vibiso::core vibiso::plant)
