add_executable(vibiso
  main.cc
  cmd_simulate.cc
  cmd_ingest.cc
  cmd_info.cc
  cmd_identify.cc
  cmd_synthesize.cc
  cmd_replay.cc
  cmd_lqff.cc
  cmd_report.cc
  cmd_lines.cc
  cmd_export.cc
  cmd_export_controller.cc
)
vibiso_use_pch(vibiso LIB)
target_link_libraries(vibiso PRIVATE
  vibiso::stages vibiso::files vibiso::report vibiso::replay vibiso::control vibiso::ident
  vibiso::scenario vibiso::plant vibiso::core
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
