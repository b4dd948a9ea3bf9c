# Log format, checksums, atomic output and file description.
vibiso_test(NAME io_log_test
  SOURCES atomic_output_test.cc checksum_test.cc log_file_test.cc file_info_test.cc
  LIBS vibiso::io vibiso_hdf5)
# Ingest of recorded data (CSV/.dat, .mat, WAV).
vibiso_test(NAME io_ingest_test
  SOURCES table_reader_test.cc mat_reader_test.cc wav_reader_test.cc ingest_test.cc
  LIBS vibiso::io PkgConfig::MATIO PkgConfig::SNDFILE vibiso_hdf5)
# Test-only helper that writes a small sample log through LogWriter; used by tests/cli/info_test.sh
# (which finds it beside the vibiso binary's build tree, or via $VIBISO_SAMPLE_LOG_WRITER).
add_executable(io_write_sample_log write_sample_log.cc)
target_link_libraries(io_write_sample_log PRIVATE vibiso::io)
# The HDF5 helpers shared by every vibiso file kind.
vibiso_test(NAME io_hdf5_util_test SOURCES hdf5_util_test.cc LIBS vibiso::io vibiso_hdf5)
