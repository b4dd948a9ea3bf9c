# replay: the closed loop (plant + disturbance + controller, sample by sample) and the attenuation
# and repetition metrics. The replay file is files/replay_file.h, the stage stages/replay_stage.h.
vibiso_module(replay
  closed_loop.cc
  metrics.cc
  repetition_metrics.cc
  replay_summary.cc
  uncontrolled_record.cc
  batch_metrics.cc
  model_error.cc
  clip_repair.cc
)
target_link_libraries(vibiso_replay
  PUBLIC vibiso::core vibiso::dsp vibiso::control nlohmann_json::nlohmann_json)
# uncontrolled_record: the plant response (plant/simulate.h).
target_link_libraries(vibiso_replay PUBLIC vibiso::plant)
