vibiso_test(NAME core_test
  SOURCES signals_test.cc state_space_test.cc log_test.cc error_test.cc toml_text_test.cc
          format_test.cc checks_test.cc fields_test.cc enum_names_test.cc
          checked_name_at_test.cc child_process_test.cc resources_test.cc
  LIBS vibiso::core tomlplusplus::tomlplusplus)
