# report: `vibiso report`: figure specifications rendered by gnuplot, CSV/booktabs tables, the
# self-contained HTML and Markdown documents, and the report stage (docs/report.md).
add_library(vibiso_report
  figure.cc
  gnuplot.cc
  report_inputs.cc
  report_tables.cc
  report_html.cc
  report_sections.cc
  report_stage.cc
)
add_library(vibiso::report ALIAS vibiso_report)
vibiso_use_pch(vibiso_report LIB)
target_link_libraries(vibiso_report
  PUBLIC vibiso::core nlohmann_json::nlohmann_json
  PRIVATE vibiso::io vibiso_hdf5 vibiso::dsp vibiso::control)
