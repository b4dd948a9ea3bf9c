# replay: the closed loop (plant + disturbance + controller, sample by sample), attenuation
# metrics, the replay file and the replay stage.
add_library(vibiso_replay
  closed_loop.cc
  metrics.cc
  repetition_metrics.cc
  replay_file.cc
  replay_stage.cc
)
add_library(vibiso::replay ALIAS vibiso_replay)
vibiso_use_pch(vibiso_replay LIB)
target_link_libraries(vibiso_replay
  PUBLIC vibiso::core vibiso::dsp vibiso::control nlohmann_json::nlohmann_json
  PRIVATE vibiso::io vibiso_hdf5 vibiso::ident vibiso::plant vibiso::scenario)
