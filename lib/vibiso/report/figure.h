// Figure specifications for `vibiso report`: what a plot shows, independently of how it is drawn
// (report/gnuplot.h renders them). A Figure is a name (the file stem of figures/<name>.svg and
// .pdf), a caption for people, two axes whose labels carry their units, a list of data series and
// marker lines (vertical lines at disturbance frequencies, horizontal threshold lines).
//
// Long time histories are decimated before they become a Series (DecimateMinMax): a report of ten
// 20 s runs at 2 kHz would otherwise hand gnuplot millions of points and SVG files of megabytes
// for pictures whose width is under 1000 pixels.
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
};

struct MarkerLine {
  enum class Orientation { kVertical, kHorizontal };
  Orientation orientation = Orientation::kVertical;
  double value = 0.0;  // x for a vertical line, y for a horizontal one, in axis units
  std::string label;   // drawn beside the line (may be empty)
};

struct Figure {
  std::string name;     // file stem: [a-z0-9_-]+, unique within a report
  std::string title;    // short heading drawn above the plot (may be empty)
  std::string caption;  // one or two sentences for people: what is shown and where from
  FigureAxis x, y;
  std::vector<FigureSeries> series;
  std::vector<MarkerLine> markers;
  bool legend = true;
  // Where the legend goes: "top right", "top left", "bottom right", "bottom left" (inside the
  // plot) or "below" (under it; also used when there are more than three series).
  std::string legend_position = "top right";

  // Throws UsageError naming the figure and the item at fault: bad name, axis label or unit
  // empty, no series, series with x and y of different lengths, a log axis with a non-positive
  // range, a series with no finite point (on a log axis: no positive point), an unknown
  // legend position.
  void Check() const;
};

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

}  // namespace vibiso
