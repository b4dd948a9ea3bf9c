// `vibiso report` as one library entry point: read replay, model and feedforward files, build
// the figures (report/figure.h) and tables (report/report_tables.h) that apply to them, draw
// every figure with one gnuplot process (report/gnuplot.h), and write the report folder
// atomically (docs/report.md has the layout and where every figure and table comes from):
//
//   DIR/index.html     HTML5 (inline CSS, figures linked from figures/, no script, no network)
//   DIR/report.md      the same in Markdown, linking figures/*.svg and tables/*.csv
//   DIR/figures/       <name>.svg and (unless --no-pdf) <name>.pdf
//   DIR/tables/        <name>.csv and <name>.tex (booktabs)
//
// Many runs: the comparison table (one row per replay file) and, for two or more runs, one
// summary plot are always written; the per-run figures and tables only for the first
// max_run_figures replay files (default 6), so a 50-run sweep gives one table and one plot, not
// 50 copies of every figure. Only those runs' time series are read.
//
// Atomic output: the folder is built in DIR.tmp.<pid>.<n> beside DIR and renamed into place when
// complete; an existing DIR (which must be empty or an earlier report, i.e. hold index.html) is
// moved aside first and removed only after the rename. A failure removes the temporary and leaves
// DIR as it was. Inputs are never modified, and a DIR that contains one of them is refused.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vibiso/report/gnuplot.h"
#include "vibiso/report/report_sections.h"

namespace vibiso {

struct ReportRequest {
  std::vector<std::string> inputs;  // replay, model and ff files, in the order shown
  std::string output;               // -o DIR
  std::string title;                // --title; "" = "vibiso report"
  bool pdf = true;                  // --no-pdf clears it: SVG only
  bool table1 = false;              // --table1: Hampton et al. 1992 Table I beside the paper
  bool hatonen2007 = false;         // --hatonen2007: Hatonen et al. 2007 eq. 20 and Table 1
  int max_run_figures = 6;          // per-run figures for at most this many replays, >= 0
  // --figures: the summary set (about a dozen for four runs) or all (report_sections.h).
  FigureSet figures = FigureSet::kSummary;
  int max_points = 1000;     // points per plotted time-history curve, >= 16
  int max_psd_sensors = 12;  // PSD panels per run (the first sensors), >= 0
  std::string command_line;  // for the provenance section
  bool progress = true;      // phase lines on stderr
  // Figure size and text: gnuplot.width_in (--figure-width, 1 to 20 in, default one paper
  // column, 3.5 in) and gnuplot.font_pt (--font-size, 5 to 24 pt, default 8).
  GnuplotOptions gnuplot;
};

struct ReportSummary {
  std::string output, title;
  std::vector<std::string> files;    // written, relative to output, sorted
  std::vector<std::string> figures;  // figure names, in report order
  std::vector<std::string> tables;   // table names, in report order
  struct Input {
    std::string path, sha256, schema, method;
  };
  std::vector<Input> inputs;
  int runs = 0;               // replay files
  int runs_with_figures = 0;  // of them, shown with per-run figures
  std::vector<std::string> notes;
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

// Throws UsageError (no inputs and no --table1, bad limits), InputError (an input missing, not a
// vibiso file, or a kind the report does not read, e.g. a log), OutputError (DIR's parent
// missing, DIR a file or a non-report directory, DIR holding an input, gnuplot missing or
// failing, a write failing).
ReportSummary RunReport(const ReportRequest& request);

}  // namespace vibiso
