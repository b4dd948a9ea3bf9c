// Figure specifications for `vibiso report`: what a plot shows, independently of how it is drawn
// (report/gnuplot.h renders them). A Figure is a name (the file stem of figures/<name>.svg and
// .pdf), a caption for people, two axes whose labels carry their units, a list of data series and
// marker lines (vertical lines at disturbance frequencies, horizontal threshold lines).
//
// A figure is one panel, or a grid of panels (small multiples: one PSD panel per sensor; a zoom
// on convergence above the full record). Grid panels may share their axes: one range for all,
// tick labels and axis labels only on the outer panels, one legend above the grid.
//
// Long time histories are decimated before they become a Series (DecimateMinMax), spectra on a
// logarithmic frequency axis by ThinLogX: a report of ten 20 s runs at 2 kHz would otherwise hand
// gnuplot millions of points and SVG files of megabytes for pictures a column wide.
//
// Ticks are computed here, not by gnuplot (AxisTicks), so that every label is in engineering
// notation ("10 µ", never "1e-05") and a bar chart's axis always includes 0.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace vibiso {

struct FigureAxis {
  std::string label;  // quantity, e.g. "Frequency"; non-empty
  std::string unit;   // e.g. "Hz", "V^2/Hz"; "1" for a dimensionless quantity; non-empty
  bool log = false;   // logarithmic axis (values <= 0 are left out of the plot)
  double min = 0.0;   // range; used only when min < max (otherwise automatic)
  double max = 0.0;
  // Tick labels at given positions (e.g. run names on a per-run axis); empty = automatic.
  std::vector<std::pair<double, std::string>> tics;
  bool rotate_tics = false;  // tick labels at 45 degrees (long run names)

  // "Frequency [Hz]"; a dimensionless unit "1" gives "Damping ratio [1]".
  std::string Label() const { return label + " [" + unit + "]"; }
};

enum class SeriesStyle {
  kLine,        // a line through the points
  kDashedLine,  // the same, dashed (predictions, references)
  kPoints,      // markers only
  kLinePoints,  // line and markers
  kBars,        // filled bars centred on x (per-run summaries)
  kOpenPoints,  // larger open circles (reference values drawn under kPoints)
};

struct FigureSeries {
  std::vector<double> x, y;  // same length; non-finite values are gaps
  std::string label;         // legend entry (may be empty: no entry)
  SeriesStyle style = SeriesStyle::kLine;
  // Index into the report's palette (0 = first colour); -1 = next colour in order.
  int color = -1;
  // Line width as a multiple of the report's (0 = 1). A wide light line under a thin one keeps
  // both visible where they coincide (applied vs commanded actuator signal).
  double width = 0.0;
};

struct MarkerLine {
  enum class Orientation { kVertical, kHorizontal };
  Orientation orientation = Orientation::kVertical;
  double value = 0.0;  // x for a vertical line, y for a horizontal one, in axis units
  std::string label;   // drawn beside the line (may be empty)
};

// One set of axes with its curves. In a grid, `title` is drawn inside the panel's top left
// corner (e.g. the sensor's name).
struct FigurePanel {
  std::string title;  // short heading (may be empty)
  FigureAxis x, y;
  std::vector<FigureSeries> series;
  std::vector<MarkerLine> markers;
  bool legend = true;
  // Where the legend goes: "top right", "top left", "bottom right", "bottom left" (inside the
  // plot) or "below" (under it; also used when there are more than three series).
  std::string legend_position = "top right";
};

// A figure: its own FigurePanel is the plot, unless `panels` is non-empty; then the figure is a
// grid of those panels (filled row by row, `columns` wide) and of its own panel only `title` is
// used (the heading above the grid); its series must be empty.
struct Figure : FigurePanel {
  std::string name;     // file stem: [a-z0-9_-]+, unique within a report
  std::string caption;  // one or two sentences for people: what is shown and where from; also
                        // the SVG's <title> (the tooltip a browser shows)
  std::vector<FigurePanel> panels;
  int columns = 1;  // >= 1
  // Grid panels share both axes: one x range and one y range over all panels (so levels
  // compare), tick and axis labels on the left column and bottom row only, and one legend (the
  // first panel's series) above the grid.
  bool shared_axes = false;
  // Height of one panel over the figure's width; 0 = the renderer's default.
  double panel_aspect = 0.0;

  // The panels drawn: `panels`, or the figure's own when there are none.
  std::vector<const FigurePanel*> Drawn() const;
  int Rows() const;  // rows of the grid (1 for a single panel)

  // Throws UsageError naming the figure and the item at fault: bad name, axis label or unit
  // empty, no series, series with x and y of different lengths, a log axis with a non-positive
  // range, a series with no finite point (on a log axis: no positive point), an unknown
  // legend position; a grid with own series or columns < 1 (each panel checked as above).
  void Check() const;
};

// Ticks for an axis holding data in [lo, hi] (lo <= hi, finite; on a log axis lo > 0): the range
// drawn, which includes the data (but for a thousandth of a step or 5 % of a decade at an end)
// and ends on ticks, and the ticks with their labels.
// Linear: 3 to 7 ticks at steps of 1, 2 or 5 x 10^k. Log: the decades (every second or third
// when there are many), minor ticks left to gnuplot. Labels are EngineeringNumber()s.
struct AxisScale {
  double min = 0.0, max = 1.0;
  std::vector<std::pair<double, std::string>> tics;
};
AxisScale AxisTicks(double lo, double hi, bool log);

// A tick label: plain decimal for 0 and for 0.01 <= |v| < 10000 ("0.05", "120", "2500"), else
// mantissa and SI prefix ("10 µ", "2.5 m", "150 k"; "1e-30" only beyond yocto/yotta); at most
// 3 significant digits, no trailing zeros.
std::string EngineeringNumber(double v);

// A file stem usable as a figure or table name: lowercase letters, digits, '_' and '-', other
// characters mapped to '_', runs of '_' collapsed, never empty ("run" when nothing is left).
std::string Slug(const std::string& text);

// Decimation of one series for plotting. When x.size() <= max_points the series is returned as
// is. Otherwise the samples are cut into B = max_points / 2 buckets of consecutive indices and
// each bucket contributes its minimum and its maximum of y, in the order they occur, so every
// local extreme of the original survives (a min/max envelope, what a pixel column would show).
// The first and last samples are always kept. max_points >= 4. Non-finite values are skipped
// when looking for extremes; a bucket with no finite value contributes a gap (NaN).
std::pair<std::vector<double>, std::vector<double>> DecimateMinMax(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& y,
    Eigen::Index max_points);

// Thinning of a spectrum for a logarithmic x axis: the points with x > 0 are grouped into
// buckets of equal width in log10(x) (`per_decade` of them per decade); a bucket with at most
// two points keeps them, a bigger one keeps its minimum and its maximum of y in x order, so
// peaks at tone lines and notches after control survive. Points with x <= 0 are dropped (a log
// axis cannot show them). per_decade >= 1.
std::pair<std::vector<double>, std::vector<double>> ThinLogX(const std::vector<double>& x,
                                                             const std::vector<double>& y,
                                                             int per_decade);

}  // namespace vibiso
