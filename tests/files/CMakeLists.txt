# Every file format: the log format, checksums, atomic output and file description; ingest of
# recorded data (CSV/.dat, .mat, WAV); the HDF5 helpers and field lists shared by every vibiso
# file kind; the feedforward file's writer and reader, field by field; study-file TOML.
vibiso_test(NAME files_test
  SOURCES atomic_output_test.cc checksum_test.cc log_file_test.cc file_info_test.cc
          table_reader_test.cc mat_reader_test.cc wav_reader_test.cc ingest_test.cc
          hdf5_util_test.cc field_hdf5_test.cc feedforward_file_test.cc
          scenario_file_test.cc field_toml_test.cc read_sample_rate_test.cc
          isolated_read_test.cc
  LIBS vibiso::files vibiso::control vibiso::scenario vibiso::plant vibiso::ident
       PkgConfig::MATIO PkgConfig::SNDFILE vibiso_hdf5 tomlplusplus::tomlplusplus)
# Test-only helper that writes a small sample log through LogWriter; used by tests/cli/info_test.sh
# (which finds it beside the vibiso binary's build tree, or via $VIBISO_SAMPLE_LOG_WRITER).
add_executable(files_write_sample_log write_sample_log.cc)
target_link_libraries(files_write_sample_log PRIVATE vibiso::files)
vibiso_use_pch(files_write_sample_log TEST)
# vibiso export signals: each format read back by an independent reader (files/export/).
vibiso_test(NAME files_signal_export_test
  SOURCES signal_export_test.cc
  LIBS vibiso::files PkgConfig::MATIO PkgConfig::SNDFILE vibiso_hdf5)
# The controller export (files/export/): the generated C is compiled with the project's C
# compiler and run beside the library controller.
vibiso_test(NAME files_export_test
  SOURCES export/controller_export_test.cc
  LIBS vibiso::files vibiso::control vibiso::dsp vibiso::ident)
target_compile_definitions(files_export_test PRIVATE VIBISO_C_COMPILER="${CMAKE_C_COMPILER}")
