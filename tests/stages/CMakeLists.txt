# The stages on files made by the real writers.
vibiso_test(NAME stages_report_test SOURCES report_stage_test.cc
  LIBS vibiso::stages vibiso::report vibiso::files vibiso::replay vibiso::control vibiso_hdf5)
# Names and units checked across the files of a run.
vibiso_test(NAME stages_channel_agreement_test SOURCES channel_agreement_test.cc
  LIBS vibiso::stages)
# The export stage on a simulated, identified, synthesised and replayed study: the generated C
# (compiled with the project's C compiler) reproduces the replay's commands.
vibiso_test(NAME stages_export_controller_test SOURCES export_controller_stage_test.cc
  LIBS vibiso::stages vibiso::files vibiso::replay vibiso::control vibiso_hdf5)
target_compile_definitions(stages_export_controller_test PRIVATE
  VIBISO_C_COMPILER="${CMAKE_C_COMPILER}")
