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
//
// Sizes: every figure is `width_in` wide (a paper column by default) with text of `font_pt` at
// that size; a grid grows in height with its rows. Ticks and ranges are computed from the data
// (report/figure.h AxisTicks), not left to gnuplot's autoscale.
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
  // Figure width in inches (0.5 to 20): one paper column (3.5 in = 89 mm) by default, the
  // size at which the PDF is placed in a paper unscaled; 7.16 in spans a two-column page.
  double width_in = 3.5;
  // Text size in points at that width (4 to 24); the SVG uses the same size in CSS pixels
  // (96 per inch), so on screen and on paper text has the size of the paper's.
  double font_pt = 8.0;
  double aspect = 0.62;  // height over width of a single-panel figure
  std::string font = "Helvetica";
};

// A figure's size and, for a grid, the margins around and between its panels (inches).
struct FigureSize {
  double width_in = 0.0, height_in = 0.0;
  double left_in = 0.0, right_in = 0.0, bottom_in = 0.0, top_in = 0.0;
  double spacing_x_in = 0.0, spacing_y_in = 0.0;
  int WidthPx() const { return static_cast<int>(width_in * 96.0 + 0.5); }
  int HeightPx() const { return static_cast<int>(height_in * 96.0 + 0.5); }
};
FigureSize FigureSizeOf(const Figure& figure, const GnuplotOptions& options);

// gnuplot's SVG text made lighter and labelled: the document <title> (the browser's tooltip,
// "Gnuplot" as written) becomes `title` (the caption), and path coordinates are cut from
// hundredths to tenths of a pixel (about a fifth of a curve's bytes).
std::string LightenSvg(const std::string& svg, const std::string& title);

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
// written and is not empty, rewrites each SVG with LightenSvg (its caption as title), removes the
// script and its log. Throws OutputError: gnuplot missing (naming the package), gnuplot failing
// (naming the figure and quoting gnuplot's first error line), an expected file missing. Nothing is
// run when `figures` is empty.
void RenderFigures(const std::vector<Figure>& figures, const std::string& figure_dir,
                   const std::string& work_dir, const GnuplotOptions& options);

}  // namespace vibiso
