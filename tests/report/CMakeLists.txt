vibiso_test(NAME report_test
  SOURCES figure_test.cc gnuplot_test.cc report_tables_test.cc report_html_test.cc
          model_section_test.cc report_paths_test.cc
  LIBS vibiso::report vibiso::files vibiso::ident vibiso::scenario)
