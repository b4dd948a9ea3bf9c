# Log format, checksums, atomic output and file description.
vibiso_test(NAME io_log_test
  SOURCES atomic_output_test.cc checksum_test.cc log_file_test.cc file_info_test.cc
  LIBS vibiso::io vibiso_hdf5)
# Ingest of recorded data (CSV/.dat, .mat, WAV).
vibiso_test(NAME io_ingest_test
  SOURCES table_reader_test.cc mat_reader_test.cc wav_reader_test.cc ingest_test.cc
  LIBS vibiso::io PkgConfig::MATIO PkgConfig::SNDFILE vibiso_hdf5)
