# The stages on files made by the real writers.
vibiso_test(NAME stages_report_test SOURCES report_stage_test.cc
  LIBS vibiso::stages vibiso::report vibiso::files vibiso::replay vibiso::control vibiso_hdf5)
