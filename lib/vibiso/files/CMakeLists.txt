# files: every file format vibiso reads or writes, and nothing else. The only module that links
# HDF5, matio, libsndfile, OpenSSL and toml++.
#   HDF5 schemas (docs/hdf5-schema.md): log_file, model_file (+ model_groups), feedforward_file,
#     replay_file, on hdf5_util; file_info describes any of them
#   ingest/: recorded CSV/.dat, .mat (with mat5_structure's check of v5 files) and WAV into a log
#   study files: toml_tree (checked TOML reading), scenario_file
#   export/: signals of a replay file or log out to CSV, WAV, .mat (signal_export)
#   export/: a feedforward design as JSON (controller_json) or portable C99 (controller_c)
#   atomic_output (temporary beside the target, renamed when complete), checksum (SHA-256)
vibiso_module(files
  atomic_output.cc
  checksum.cc
  hdf5_util.cc
  isolated_read.cc
  log_file.cc
  file_info.cc
  model_groups.cc
  model_file.cc
  feedforward_file.cc
  replay_file.cc
  toml_tree.cc
  field_toml.cc
  scenario_file.cc
  ingest/table_reader.cc
  ingest/mat_reader.cc
  ingest/mat5_structure.cc
  ingest/wav_reader.cc
  ingest/ingest.cc
  export/signal_export.cc
  export/controller_json.cc
  export/controller_c.cc
)
target_link_libraries(vibiso_files
  PUBLIC vibiso::core vibiso::dsp vibiso::ident vibiso::control vibiso::scenario vibiso::replay
         nlohmann_json::nlohmann_json
  PRIVATE vibiso_hdf5 vibiso::plant OpenSSL::Crypto PkgConfig::MATIO ZLIB::ZLIB PkgConfig::SNDFILE fmt::fmt
          tomlplusplus::tomlplusplus)
