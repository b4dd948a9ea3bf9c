# report: `vibiso report`'s content: figure specifications rendered by gnuplot, CSV/booktabs
# tables, the self-contained HTML and Markdown documents (docs/report.md). The stage is
# stages/report_stage.h.
vibiso_module(report
  figure.cc
  gnuplot.cc
  report_inputs.cc
  report_tables.cc
  report_html.cc
  replay_sections.cc
  design_sections.cc
  report_sections.cc
)
target_link_libraries(vibiso_report
  PUBLIC vibiso::core vibiso::ident nlohmann_json::nlohmann_json
  PRIVATE vibiso::files vibiso_hdf5 vibiso::dsp vibiso::control vibiso::plant)
