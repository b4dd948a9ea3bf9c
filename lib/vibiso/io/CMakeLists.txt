# io: the only module that links HDF5, matio and libsndfile.
add_library(vibiso_io
  atomic_output.cc
  checksum.cc
  # --- log format and file description (HDF5) ---
  hdf5_util.cc
  log_file.cc
  file_info.cc
  # --- ingest of recorded data ---
  table_reader.cc
  mat_reader.cc
  wav_reader.cc
  ingest.cc
)
add_library(vibiso::io ALIAS vibiso_io)
vibiso_use_pch(vibiso_io LIB)
target_link_libraries(vibiso_io
  PUBLIC vibiso::core nlohmann_json::nlohmann_json
  PRIVATE vibiso_hdf5 OpenSSL::Crypto PkgConfig::MATIO PkgConfig::SNDFILE fmt::fmt)
