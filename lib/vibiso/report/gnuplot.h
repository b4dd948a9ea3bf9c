// Rendering of report figures (report/figure.h) with gnuplot (Debian package gnuplot-nox).
//
// All figures of a report are drawn by ONE gnuplot process reading one generated script: each
// figure's data go into an inline data block ($d<i>_<j> << EOD), the plot is drawn once on the
// svg terminal (figures/<name>.svg, for the HTML report) and replotted on the pdfcairo terminal
// (figures/<name>.pdf, for papers). One style for every figure: the Okabe-Ito colour-blind safe
// palette, one font, grid, legend top right. Text is drawn literally (noenhanced), so channel
// names such as strut_1 and units such as m/s^2 are not reinterpreted as sub/superscripts.
//
// gnuplot is run through posix_spawnp (no shell) with the script as its one argument and its
// stdout/stderr captured in a file beside the script; a failure is reported with the figure
// whose commands gnuplot stopped at (the script line in its message maps to the figure).
#pragma once

#include <string>
#include <vector>

#include "vibiso/report/figure.h"

namespace vibiso {

struct GnuplotOptions {
  // The program: empty = $VIBISO_GNUPLOT when set, else "gnuplot" found on PATH.
  std::string executable;
  bool svg = true;  // figures/<name>.svg
  bool pdf = true;  // figures/<name>.pdf (pdfcairo)
  int svg_width_px = 760, svg_height_px = 420;
  double pdf_width_in = 5.0, pdf_height_in = 3.0;  // fits a single column with margins
  std::string font = "Helvetica";
  int svg_font_pt = 11, pdf_font_pt = 8;
};

// The palette, in the order series take their colours (#rrggbb).
const std::vector<std::string>& FigurePalette();

// Where the figures' lines start and end in a script (1-based, inclusive), to name the figure
// gnuplot failed on.
struct ScriptFigureLines {
  std::string name;
  int first_line = 0, last_line = 0;
};

// The whole script that draws `figures` into `figure_dir` (a path gnuplot sees; files
// <figure_dir>/<name>.svg / .pdf). Pure: no I/O. Every figure is Check()ed first (UsageError).
// `lines`, when given, receives each figure's line range.
std::string GnuplotScript(const std::vector<Figure>& figures, const std::string& figure_dir,
                          const GnuplotOptions& options,
                          std::vector<ScriptFigureLines>* lines = nullptr);

// The gnuplot program to run (see GnuplotOptions::executable), as an absolute path. Throws
// OutputError "gnuplot not found ...: install the Debian package gnuplot-nox" when missing.
std::string FindGnuplot(const GnuplotOptions& options);

// Writes the script to `work_dir`/figures.gp, runs gnuplot once, checks every expected file was
// written and is not empty, then removes the script and its log. Throws OutputError: gnuplot
// missing (naming the package), gnuplot failing (naming the figure and quoting gnuplot's first
// error line), an expected file missing. Nothing is run when `figures` is empty.
void RenderFigures(const std::vector<Figure>& figures, const std::string& figure_dir,
                   const std::string& work_dir, const GnuplotOptions& options);

}  // namespace vibiso
