// The content of a report: from the inputs read by report/report_inputs.h to the document
// blocks (report/report_html.h), the figures (report/figure.h) and the tables
// (report/report_tables.h). No I/O: report_stage.h writes what this builds.
//
// Sections, in order (docs/report.md lists every figure and table and the fields it comes
// from): Overview; Attenuation / Comparison of runs (table `attenuation`, one row per replay;
// figure `attenuation-per-run` for two or more runs); Run <name> for each run read with its time
// series (sensor, tone, actuator, convergence and eigenvalue tables; PSD, time history, RMS
// envelope, repetitions, predicted-vs-measured directions and actuator figures); Identified
// model <name> (measured H1 with coherence behind the model's response, free run on the
// validation part, fit vs order, residual whiteness; mode table with pole radius and residue,
// damping vs frequency, Agrawal & Chen 2004 Fig. 5); Feedforward
// design <name> (lqff Bode, gains, poles; fdcb/adjoint prediction and G G* eigenvalues);
// Table I (Hampton et al. 1992) with --table1; Provenance.
#pragma once

#include <string>
#include <vector>

#include "vibiso/report/figure.h"
#include "vibiso/report/report_html.h"
#include "vibiso/report/report_inputs.h"
#include "vibiso/report/report_tables.h"

namespace vibiso {

struct ReportInputs {
  // `name` is the input's unique file stem (figure and table names start with it).
  struct Run {
    std::string name;
    ReplayInput in;  // in.series is set for the runs shown in detail (the first few)
  };
  struct Model {
    std::string name;
    ModelInput in;
  };
  struct Design {
    std::string name;
    FeedforwardInput in;
  };
  std::vector<Run> runs;
  std::vector<Model> models;
  std::vector<Design> designs;
  std::vector<InputProvenance> provenance;  // every input, in command-line order
};

// Which figures a report draws. kSummary: per run the PSD panels (one figure) and the time
// history (zoom on convergence above the whole record), per batch run its repetition and
// direction plots, per model its FRF and free-run panels, coherence, order fit, damping and
// whiteness, and the comparison of runs: about a dozen for a study of four runs. kAll adds per
// run the RMS envelope and the actuator signals, and per model one figure per channel pair.
enum class FigureSet { kSummary, kAll };
// "summary" / "all"; FromString throws UsageError naming --figures and the choices.
std::string ToString(FigureSet set);
FigureSet FigureSetFromString(const std::string& text);

struct ReportContentOptions {
  std::string title;         // "" = "vibiso report"
  std::string command_line;  // the report's own, for the provenance section
  std::string created_utc;   // ISO 8601
  bool table1 = false;       // add Hampton et al. 1992 Table I
  bool hatonen2007 = false;  // add Hatonen et al. 2007's eq. 20 poles and Table 1
  int max_run_figures = 6;   // as ReportRequest (for the overview's note)
  FigureSet figure_set = FigureSet::kSummary;
  int max_points = 1000;     // points per plotted time-history curve, >= 16
  int max_psd_sensors = 12;  // PSD panels per run (the first sensors)
  // The report's folder: input paths are shown relative to it ("../demo-work/model.h5"), so
  // the report names its files the same wherever it is copied with them; "" = as given.
  std::string report_dir;
};

// `path` as the report shows it: relative to `report_dir` when both can be made absolute,
// else as given.
std::string ShownPath(const std::string& path, const std::string& report_dir);

struct ReportContent {
  ReportDocument doc;
  std::vector<Figure> figures;  // unique names, in report order
  std::vector<Table> tables;    // unique names, in report order
};

// Builds the whole report. Throws UsageError for a figure or table that fails its Check() (a
// bug), InputError when a replay's series are unusable (Welch on non-finite data).
ReportContent BuildReportContent(const ReportInputs& inputs, const ReportContentOptions& options);

}  // namespace vibiso
