# The stages on files made by the real writers.
vibiso_test(NAME stages_report_test SOURCES report_stage_test.cc
  LIBS vibiso::stages vibiso::report vibiso::files vibiso::replay vibiso::control vibiso_hdf5)
# Names and units checked across the files of a run.
vibiso_test(NAME stages_channel_agreement_test SOURCES channel_agreement_test.cc
  LIBS vibiso::stages)
