# stages: one entry point per subcommand (simulate, identify, synthesize, lqff, replay, report,
# lines): read the input files, call the algorithm modules, write exactly one output file (lines
# writes none: its summary is the result).
vibiso_module(stages
  simulate_stage.cc
  identify_stage.cc
  model_plant.cc
  batch_design.cc
  synthesize_stage.cc
  lqff_stage.cc
  replay_stage.cc
  report_stage.cc
  lines_stage.cc
  channel_agreement.cc
  export_controller_stage.cc
)
target_link_libraries(vibiso_stages
  PUBLIC vibiso::core vibiso::files vibiso::report nlohmann_json::nlohmann_json
  PRIVATE vibiso_hdf5 vibiso::replay vibiso::control vibiso::ident vibiso::scenario vibiso::plant
          vibiso::dsp tomlplusplus::tomlplusplus)
