# Log format, checksums, atomic output and file description.
vibiso_test(NAME files_log_test
  SOURCES atomic_output_test.cc checksum_test.cc log_file_test.cc file_info_test.cc
  LIBS vibiso::files vibiso_hdf5)
# Ingest of recorded data (CSV/.dat, .mat, WAV).
vibiso_test(NAME files_ingest_test
  SOURCES table_reader_test.cc mat_reader_test.cc wav_reader_test.cc ingest_test.cc
  LIBS vibiso::files PkgConfig::MATIO PkgConfig::SNDFILE vibiso_hdf5)
# Test-only helper that writes a small sample log through LogWriter; used by tests/cli/info_test.sh
# (which finds it beside the vibiso binary's build tree, or via $VIBISO_SAMPLE_LOG_WRITER).
add_executable(files_write_sample_log write_sample_log.cc)
target_link_libraries(files_write_sample_log PRIVATE vibiso::files)
# The HDF5 helpers shared by every vibiso file kind.
vibiso_test(NAME files_hdf5_util_test SOURCES hdf5_util_test.cc field_hdf5_test.cc
  LIBS vibiso::files vibiso::control vibiso_hdf5)
# The feedforward file's writer and reader, field by field.
vibiso_test(NAME files_feedforward_file_test SOURCES feedforward_file_test.cc
  LIBS vibiso::files vibiso::control vibiso_hdf5)
# Scenario files: parsing, checking and resolving study-file TOML.
vibiso_test(NAME files_scenario_file_test SOURCES scenario_file_test.cc field_toml_test.cc
  LIBS vibiso::files vibiso::scenario vibiso::plant vibiso::ident tomlplusplus::tomlplusplus)
