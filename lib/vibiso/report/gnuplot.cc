#include "vibiso/report/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

extern char** environ;

namespace vibiso {
namespace {

namespace fs = std::filesystem;

constexpr const char* kPackage = "gnuplot-nox";

// A gnuplot single-quoted string: only the quote itself needs doubling.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "''";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "NaN";
  return ShortNumber(v, 9);
}

// The range and ticks of one axis of one panel (or of every panel of a shared grid).
struct Scale {
  double min = 0.0, max = 1.0;
  std::vector<std::pair<double, std::string>> tics;
};

// Data extent along one axis of a panel: finite values (positive on a log axis) of every
// series; on y also the horizontal marker lines (limits, levels), and 0 for bar charts, whose
// bars start at 0.
void Extent(const FigurePanel& p, bool y_axis, double& lo, double& hi) {
  const FigureAxis& a = y_axis ? p.y : p.x;
  auto take = [&](double v) {
    if (!std::isfinite(v) || (a.log && !(v > 0.0))) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const FigureSeries& ser : p.series) {
    for (std::size_t k = 0; k < ser.x.size(); ++k) {
      if (!std::isfinite(ser.x[k]) || !std::isfinite(ser.y[k])) continue;
      if ((p.x.log && !(ser.x[k] > 0.0)) || (p.y.log && !(ser.y[k] > 0.0))) continue;
      take(y_axis ? ser.y[k] : ser.x[k]);
    }
    if (y_axis && ser.style == SeriesStyle::kBars && !a.log) take(0.0);
  }
  if (y_axis)
    for (const MarkerLine& m : p.markers)
      if (m.orientation == MarkerLine::Orientation::kHorizontal) take(m.value);
}

Scale MakeScale(const FigureAxis& a, double lo, double hi) {
  Scale s;
  const bool given = a.min < a.max;
  if (given) {
    lo = a.min;
    hi = a.max;
  }
  if (!(lo <= hi)) {  // nothing drawable (Check() prevents it); a harmless default
    lo = a.log ? 1.0 : 0.0;
    hi = a.log ? 10.0 : 1.0;
  }
  const AxisScale t = AxisTicks(lo, hi, a.log);
  s.min = given ? lo : t.min;
  s.max = given ? hi : t.max;
  if (!a.tics.empty()) {
    s.tics = a.tics;
  } else {
    // A given range may cut the computed ticks: keep those inside (with rounding slack).
    for (const auto& [v, label] : t.tics) {
      const bool inside =
          a.log ? v >= s.min * (1 - 1e-9) && v <= s.max * (1 + 1e-9)
                : v >= s.min - 1e-9 * (s.max - s.min) && v <= s.max + 1e-9 * (s.max - s.min);
      if (inside) s.tics.emplace_back(v, label);
    }
  }
  return s;
}

// The script lines for one axis (which = "x" or "y"). `labels` = false draws the ticks without
// their labels (inner panels of a shared grid); `title` = false leaves out the axis label.
void AxisCommands(const FigureAxis& a, const Scale& sc, const char* which, bool labels, bool title,
                  std::ostringstream& s) {
  if (title) s << "set " << which << "label " << Quote(a.Label()) << "\n";
  if (a.log) {
    s << "set logscale " << which << " 10\n";
    // Minor ticks help reading a few decades; over many they are a smear (and SVG weight).
    const double decades = std::log10(sc.max / sc.min);
    if (decades <= 5.0 + 1e-9) {
      s << "set m" << which << "tics 10\n";
    } else {
      s << "unset m" << which << "tics\n";
    }
  }
  s << "set " << which << "range [" << Num(sc.min) << ":" << Num(sc.max) << "]\n";
  s << "set " << which << "tics (";
  for (std::size_t i = 0; i < sc.tics.size(); ++i) {
    if (i) s << ", ";
    s << Quote(labels ? sc.tics[i].second : std::string()) << " " << Num(sc.tics[i].first);
  }
  s << ")";
  if (a.rotate_tics && labels) s << " rotate by 45 right";
  s << "\n";
}

std::string StyleClause(const FigureSeries& ser, int lt) {
  std::string lts = " lt " + std::to_string(lt);
  if (ser.width > 0.0) lts += " lw " + ShortNumber(1.2 * ser.width, 3);
  switch (ser.style) {
    case SeriesStyle::kLine:
      return "with lines" + lts;
    case SeriesStyle::kDashedLine:
      return "with lines" + lts + " dt 2";
    case SeriesStyle::kPoints:
      return "with points" + lts;
    case SeriesStyle::kLinePoints:
      return "with linespoints" + lts;
    case SeriesStyle::kOpenPoints:
      return "with points" + lts + " pt 6 ps 1.1";
    case SeriesStyle::kBars:
      return "with boxes" + lts + " fs solid 0.75 noborder";
  }
  return "with lines" + lts;
}

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

bool IsExecutable(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

const std::vector<std::string>& FigurePalette() {
  // Okabe & Ito (2008), colour-blind safe; black last for references.
  static const std::vector<std::string> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                    "#E69F00", "#56B4E9", "#F0E442", "#000000"};
  return kPalette;
}

// The legend of a grid: each labelled series of the first panel as a short sample of its line
// (or a point) followed by its label, in rows centred under the title (as many entries per row
// as fit the figure's width). Text widths are estimated at 0.6 em per character: Helvetica's
// average is 0.5, the DejaVu Sans a browser may draw instead is wider.
struct LegendEntry {
  const FigureSeries* series;
  int color;
  double width_in;
};
std::vector<std::vector<LegendEntry>> GridLegendRows(const Figure& f, const GnuplotOptions& o) {
  std::vector<std::vector<LegendEntry>> rows;
  const std::vector<const FigurePanel*> drawn = f.Drawn();
  if (f.panels.empty() || !drawn.front()->legend) return rows;
  const double em = o.font_pt / 72.0, sample = 2.2 * em, gap = 0.5 * em, between = 1.4 * em;
  const int colors = static_cast<int>(FigurePalette().size());
  int next_color = 0;
  double used = 0.0;
  for (const FigureSeries& ser : drawn.front()->series) {
    const int color = ser.color >= 0 ? ser.color : next_color++;
    if (ser.label.empty()) continue;
    const double w = sample + gap + 0.6 * em * static_cast<double>(ser.label.size());
    if (rows.empty() || used + between + w > o.width_in - 2 * em) {
      rows.emplace_back();
      used = 0.0;
    } else {
      used += between;
    }
    used += w;
    rows.back().push_back({&ser, color % colors, w});
  }
  return rows;
}

std::string GridLegend(const Figure& f, const FigureSize& z, const GnuplotOptions& o) {
  const double em = o.font_pt / 72.0, sample = 2.2 * em, gap = 0.5 * em, between = 1.4 * em;
  const std::vector<std::string>& palette = FigurePalette();
  std::ostringstream c;
  int tag = 80;
  auto sx = [&](double in) { return Num(in / z.width_in); };
  double y = z.height_in - (0.35 * em + (f.title.empty() ? 0.0 : 1.6 * em) + 0.9 * em);
  for (const std::vector<LegendEntry>& row : GridLegendRows(f, o)) {
    double total = 0.0;
    for (const LegendEntry& e : row) total += (total > 0 ? between : 0.0) + e.width_in;
    double x = std::max(0.05, 0.5 * (z.width_in - total));
    const std::string sy = Num(y / z.height_in);
    for (const LegendEntry& e : row) {
      const std::string rgb = "'" + palette[static_cast<std::size_t>(e.color)] + "'";
      const SeriesStyle st = e.series->style;
      if (st == SeriesStyle::kPoints || st == SeriesStyle::kOpenPoints) {
        c << "set label " << tag++ << " '' at screen " << sx(x + 0.5 * sample) << ", screen " << sy
          << " point pt " << (st == SeriesStyle::kOpenPoints ? 6 : 7) << " lc rgb " << rgb << "\n";
      } else {
        const double lw = 1.2 * (e.series->width > 0 ? e.series->width : 1.0);
        c << "set arrow " << tag++ << " from screen " << sx(x) << ", screen " << sy << " to screen "
          << sx(x + sample) << ", screen " << sy << " nohead front lc rgb " << rgb << " lw "
          << ShortNumber(lw, 3) << (st == SeriesStyle::kDashedLine ? " dt 2" : " dt 1") << "\n";
      }
      c << "set label " << tag++ << " " << Quote(e.series->label) << " at screen "
        << sx(x + sample + gap) << ", screen " << sy << " left\n";
      x += e.width_in + between;
    }
    y -= 1.3 * em;
  }
  return c.str();
}

FigureSize FigureSizeOf(const Figure& f, const GnuplotOptions& o) {
  FigureSize z;
  z.width_in = o.width_in;
  const double c = o.font_pt / 72.0;  // one line of text, in inches
  const std::vector<const FigurePanel*> drawn = f.Drawn();
  if (f.panels.empty()) {
    z.height_in = o.width_in * (f.panel_aspect > 0 ? f.panel_aspect : o.aspect);
    return z;
  }
  const int rows = f.Rows();
  const std::size_t legend_rows = GridLegendRows(f, o).size();
  // Room is estimated, not measured, and a browser may draw the SVG's text in a wider font
  // than gnuplot assumed (DejaVu Sans for Helvetica): margins err on the generous side.
  z.top_in = 0.35 * c + (f.title.empty() ? 0.0 : 1.6 * c) +
             (legend_rows > 0 ? 0.5 * c + 1.3 * c * static_cast<double>(legend_rows) : 0.0);
  // gnuplot's svg terminal leaves out an axis label that it reckons falls off the canvas, and
  // it reckons text wider than the PDF's: own axis labels (not shared) need the wider margins.
  z.bottom_in = (f.shared_axes ? 3.6 : 5.0) * c;
  z.left_in = (f.shared_axes ? 5.2 : 7.4) * c;
  z.right_in = 1.8 * c;  // half of a last tick label ("1000") centred on the right edge
  // Shared axes: room for half of two neighbouring tick labels ("1000" beside "1").
  z.spacing_x_in = f.shared_axes ? 2.6 * c : 5.5 * c;
  z.spacing_y_in = f.shared_axes ? 1.3 * c : 5.6 * c;  // tick labels, the x label, half a tick label
  const double panel_h =
      o.width_in * (f.panel_aspect > 0 ? f.panel_aspect : (f.shared_axes ? 0.3 : 0.36));
  z.height_in = z.top_in + z.bottom_in + rows * panel_h + (rows - 1) * z.spacing_y_in;
  return z;
}

std::string GnuplotScript(const std::vector<Figure>& figures, const std::string& figure_dir,
                          const GnuplotOptions& o, std::vector<ScriptFigureLines>* lines) {
  for (const Figure& f : figures) f.Check();
  if (!(o.width_in > 0.5 && o.width_in <= 20.0))
    throw UsageError("figure width " + ShortNumber(o.width_in, 4) +
                     " in: expected 0.5 to 20 inches");
  if (!(o.font_pt >= 4.0 && o.font_pt <= 24.0))
    throw UsageError("figure font size " + ShortNumber(o.font_pt, 4) +
                     " pt: expected 4 to 24 points");
  const std::vector<std::string>& palette = FigurePalette();
  std::ostringstream s;
  s << "# vibiso report: " << figures.size() << " figure(s); generated, do not edit\n";
  s << "set encoding utf8\n";
  for (std::size_t i = 0; i < palette.size(); ++i) {
    s << "set linetype " << i + 1 << " lc rgb '" << palette[i] << "' lw 1.2 pt 7 ps 0.5 dt 1\n";
  }
  s << "set linetype cycle " << palette.size() << "\n";
  // SVG: 96 px per inch, as browsers lay out CSS inches; text in px of the same size as the
  // PDF's points.
  const double px_per_in = 96.0;
  const std::string svg_font = Quote(o.font + "," + ShortNumber(o.font_pt * px_per_in / 72.0, 4));
  const std::string pdf_font = Quote(o.font + "," + ShortNumber(o.font_pt, 4));
  int line = CountLines(s.str()) + 1;
  for (std::size_t fi = 0; fi < figures.size(); ++fi) {
    const Figure& f = figures[fi];
    const std::vector<const FigurePanel*> drawn = f.Drawn();
    const bool grid = !f.panels.empty();
    const int columns = grid ? std::max(1, f.columns) : 1;
    const int rows = f.Rows();
    const FigureSize z = FigureSizeOf(f, o);
    std::ostringstream b;
    b << "# figure " << f.name << "\n";
    b << "reset\n";
    // Data blocks first: one per series of each panel.
    for (std::size_t pi = 0; pi < drawn.size(); ++pi) {
      const FigurePanel& p = *drawn[pi];
      for (std::size_t si = 0; si < p.series.size(); ++si) {
        const FigureSeries& ser = p.series[si];
        b << "$d" << fi << "_" << pi << "_" << si << " << EOD\n";
        for (std::size_t k = 0; k < ser.x.size(); ++k) {
          double xv = ser.x[k], yv = ser.y[k];
          if (p.x.log && !(xv > 0.0)) xv = NAN;
          if (p.y.log && !(yv > 0.0)) yv = NAN;
          b << Num(xv) << " " << Num(yv) << "\n";
        }
        b << "EOD\n";
      }
    }
    // Ranges: per panel, or one over all panels of a shared grid.
    std::vector<Scale> xs, ys;
    {
      const double inf = std::numeric_limits<double>::infinity();
      double xl = inf, xh = -inf, yl = inf, yh = -inf;
      for (const FigurePanel* p : drawn) {
        double pxl = inf, pxh = -inf, pyl = inf, pyh = -inf;
        Extent(*p, false, pxl, pxh);
        Extent(*p, true, pyl, pyh);
        xs.push_back(MakeScale(p->x, pxl, pxh));
        ys.push_back(MakeScale(p->y, pyl, pyh));
        xl = std::min(xl, pxl);
        xh = std::max(xh, pxh);
        yl = std::min(yl, pyl);
        yh = std::max(yh, pyh);
      }
      if (grid && f.shared_axes) {
        const Scale x = MakeScale(drawn.front()->x, xl, xh);
        const Scale y = MakeScale(drawn.front()->y, yl, yh);
        for (std::size_t pi = 0; pi < drawn.size(); ++pi) {
          xs[pi] = x;
          ys[pi] = y;
        }
      }
    }
    // Each panel's commands and plot, emitted once per terminal.
    std::ostringstream panels;
    for (std::size_t pi = 0; pi < drawn.size(); ++pi) {
      const FigurePanel& p = *drawn[pi];
      const int col = static_cast<int>(pi) % columns;
      const bool left = col == 0;
      const bool bottom = static_cast<int>(pi) + columns >= static_cast<int>(drawn.size());
      const bool shared = grid && f.shared_axes;
      std::ostringstream c;
      if (grid) c << "reset\n";
      c << "set style line 100 lc rgb '#d9d9d9' lw 0.5 dt 1\n";
      c << "set grid back ls 100\n";
      c << "set border 3 lw 0.8\n";
      c << "set tics nomirror out scale 0.5\n";
      c << "set style textbox opaque noborder\n";
      if (!grid && !p.title.empty()) c << "set title " << Quote(p.title) << "\n";
      if (grid && !p.title.empty())
        c << "set label 99 " << Quote(p.title) << " at graph 0.03, graph 0.9 left front boxed\n";
      AxisCommands(p.x, xs[pi], "x", !shared || bottom, !shared, c);
      AxisCommands(p.y, ys[pi], "y", !shared || left, !shared, c);
      if (shared && pi == 0) {
        // One axis label each for the whole grid, centred on the panels.
        const double w = z.width_in, h = z.height_in;
        const double cx = (z.left_in + 0.5 * (w - z.left_in - z.right_in)) / w;
        const double cy = (z.bottom_in + 0.5 * (h - z.bottom_in - z.top_in)) / h;
        const double ch = o.font_pt / 72.0;
        c << "set label 97 " << Quote(p.x.Label()) << " at screen " << Num(cx) << ", screen "
          << Num(0.8 * ch / h) << " center\n";
        c << "set label 98 " << Quote(p.y.Label()) << " at screen " << Num(0.75 * ch / w)
          << ", screen " << Num(cy) << " center rotate by 90\n";
      }
      if (grid) {
        // One legend for the grid, in the margin above it and drawn by hand: gnuplot sizes a
        // key to one panel's width and would stack the entries.
        c << "unset key\n";
        if (pi == 0) c << GridLegend(f, z, o);
      } else if (p.legend && (p.series.size() > 3 || p.legend_position == "below")) {
        // Many entries would hide the curves: the legend goes below the plot.
        c << "set key below horizontal samplen 2 spacing 1 maxrows 3\n";
      } else if (p.legend) {
        c << "set key " << p.legend_position << " opaque samplen 2 spacing 1\n";
      } else {
        c << "unset key\n";
      }
      bool bars = false;
      for (const FigureSeries& ser : p.series) bars = bars || ser.style == SeriesStyle::kBars;
      if (bars) c << "set boxwidth 0.7 relative\n";
      int tag = 1;
      for (const MarkerLine& m : p.markers) {
        if (m.orientation == MarkerLine::Orientation::kVertical) {
          // A line outside the panel's range (a zoom) is left out rather than drawn at the edge.
          if ((p.x.log && !(m.value > 0.0)) || m.value < xs[pi].min || m.value > xs[pi].max)
            continue;
          c << "set arrow " << tag++ << " from first " << Num(m.value) << ", graph 0 to first "
            << Num(m.value) << ", graph 1 nohead back lc rgb '#666666' lw 0.8 dt 2\n";
          if (!m.label.empty() && (!grid || pi == 0)) {
            c << "set label " << tag << " " << Quote(m.label) << " at first " << Num(m.value)
              << ", graph " << (grid ? "0.72" : "0.97")
              << " left offset character 0.3,0 textcolor rgb '#444444'\n";
          }
        } else {
          if (p.y.log && !(m.value > 0.0)) continue;
          c << "set arrow " << tag++ << " from graph 0, first " << Num(m.value)
            << " to graph 1, first " << Num(m.value) << " nohead back lc rgb '#B00000' lw 1 dt 3\n";
          if (!m.label.empty()) {
            c << "set label " << tag << " " << Quote(m.label) << " at graph 0.01, first "
              << Num(m.value) << " left offset 0,character 0.5 textcolor rgb '#B00000'\n";
          }
        }
      }
      std::string plot = "plot ";
      int next_color = 0;
      for (std::size_t si = 0; si < p.series.size(); ++si) {
        const FigureSeries& ser = p.series[si];
        const int color = ser.color >= 0 ? ser.color : next_color++;
        if (si) plot += ", \\\n     ";
        plot += "$d" + std::to_string(fi) + "_" + std::to_string(pi) + "_" + std::to_string(si) +
                " using 1:2 " + StyleClause(ser, color % static_cast<int>(palette.size()) + 1) +
                (ser.label.empty() || (grid && pi > 0) ? std::string(" notitle")
                                                       : " title " + Quote(ser.label));
      }
      c << plot << "\n";
      panels << c.str();
    }
    auto draw = [&](const std::string& terminal, const std::string& ext) {
      b << terminal << "set output " << Quote(figure_dir + "/" + f.name + ext) << "\n";
      if (grid) {
        const double w = z.width_in, h = z.height_in;
        b << "set multiplot layout " << rows << "," << columns << " margins " << Num(z.left_in / w)
          << "," << Num(1.0 - z.right_in / w) << "," << Num(z.bottom_in / h) << ","
          << Num(1.0 - z.top_in / h) << " spacing " << Num(z.spacing_x_in / w) << ","
          << Num(z.spacing_y_in / h);
        if (!f.title.empty()) b << " title " << Quote(f.title);
        b << "\n";
      }
      b << panels.str();
      if (grid) b << "unset multiplot\n";
    };
    if (o.svg) {
      draw("set terminal svg size " +
               std::to_string(static_cast<int>(std::lround(z.width_in * px_per_in))) + "," +
               std::to_string(static_cast<int>(std::lround(z.height_in * px_per_in))) +
               " dynamic noenhanced font " + svg_font + " background rgb 'white'\n",
           ".svg");
    }
    if (o.pdf) {
      draw("set terminal pdfcairo size " + Num(z.width_in) + "in," + Num(z.height_in) +
               "in noenhanced font " + pdf_font + "\n",
           ".pdf");
    }
    b << "unset output\n";
    for (std::size_t pi = 0; pi < drawn.size(); ++pi)
      for (std::size_t si = 0; si < drawn[pi]->series.size(); ++si)
        b << "undefine $d" << fi << "_" << pi << "_" << si << "\n";
    const std::string block = b.str();
    const int n = CountLines(block);
    if (lines) lines->push_back({f.name, line, line + n - 1});
    line += n;
    s << block;
  }
  return s.str();
}

std::string LightenSvg(const std::string& svg, const std::string& title) {
  std::string out;
  out.reserve(svg.size());
  // The document's <title> (gnuplot writes "Gnuplot"): the first one, before any <g>.
  std::size_t from = 0;
  const std::size_t t0 = svg.find("<title>"), g0 = svg.find("<g");
  if (t0 != std::string::npos && (g0 == std::string::npos || t0 < g0)) {
    const std::size_t t1 = svg.find("</title>", t0);
    if (t1 != std::string::npos) {
      out.append(svg, 0, t0);
      out += "<title>";
      for (char ch : title) {
        switch (ch) {
          case '&':
            out += "&amp;";
            break;
          case '<':
            out += "&lt;";
            break;
          case '>':
            out += "&gt;";
            break;
          case '\n':
            out += ' ';
            break;
          default:
            out += ch;
        }
      }
      out += "</title>";
      from = t1 + 8;
    }
  }
  // Coordinates in path data: gnuplot writes hundredths of a pixel; a tenth is below what any
  // screen or printer shows at these sizes. Only inside d='...' attributes.
  bool in_path = false;
  for (std::size_t k = from; k < svg.size(); ++k) {
    const char ch = svg[k];
    if (!in_path) {
      out += ch;
      if (ch == '\'' && k >= 2 && svg[k - 1] == '=' && svg[k - 2] == 'd') in_path = true;
      continue;
    }
    if (ch == '\'') in_path = false;
    if (ch == '.' && k + 2 < svg.size() && std::isdigit(static_cast<unsigned char>(svg[k + 1])) &&
        std::isdigit(static_cast<unsigned char>(svg[k + 2])) &&
        !std::isdigit(static_cast<unsigned char>(k + 3 < svg.size() ? svg[k + 3] : ' '))) {
      // x.yz -> x.y (truncated; at most 0.09 px off)
      out += '.';
      out += svg[k + 1];
      k += 2;
      continue;
    }
    out += ch;
  }
  return out;
}

std::string FindGnuplot(const GnuplotOptions& o) {
  std::string name = o.executable;
  if (name.empty()) {
    const char* env = std::getenv("VIBISO_GNUPLOT");
    name = env && *env ? env : "gnuplot";
  }
  const std::string hint = std::string(": install the Debian package ") + kPackage +
                           " (scripts/install-deps.sh) or set VIBISO_GNUPLOT";
  if (name.find('/') != std::string::npos) {
    if (!IsExecutable(name)) throw OutputError("gnuplot not found at " + name + hint);
    return name;
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    std::size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    std::string dir = dirs.substr(start, end - start);
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    if (IsExecutable(candidate)) return candidate;
    start = end + 1;
  }
  throw OutputError("'" + name + "' not found on PATH, needed to draw the report's figures" + hint);
}

void RenderFigures(const std::vector<Figure>& figures, const std::string& figure_dir,
                   const std::string& work_dir, const GnuplotOptions& o) {
  if (figures.empty() || (!o.svg && !o.pdf)) return;
  std::vector<ScriptFigureLines> lines;
  const std::string script = GnuplotScript(figures, figure_dir, o, &lines);
  const std::string exe = FindGnuplot(o);
  const std::string script_path = work_dir + "/figures.gp";
  const std::string log_path = work_dir + "/figures.gp.log";
  {
    std::ofstream out(script_path, std::ios::binary);
    out << script;
    out.close();
    if (!out) throw OutputError(script_path + ": cannot write the gnuplot script");
  }

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::string arg0 = exe, arg1 = "-d", arg2 = script_path;  // -d: ignore ~/.gnuplot
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw OutputError(exe + ": cannot start gnuplot (" + std::strerror(rc) +
                      "): install the Debian package " + kPackage);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw OutputError(exe + ": waiting for gnuplot failed");
  }
  const std::string log = ReadText(log_path);
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    // gnuplot names the script line it stopped at: "figures.gp" line 123: <message>.
    std::smatch m;
    std::string figure = "?";
    std::string message = log;
    static const std::regex kLine("line ([0-9]+): *([^\n]*)");
    if (std::regex_search(log, m, kLine)) {
      const int at = std::stoi(m[1].str());
      message = m[2].str();
      for (const ScriptFigureLines& l : lines)
        if (at >= l.first_line && at <= l.last_line) figure = l.name;
    } else {
      const std::size_t nl = message.find_first_not_of(" \n");
      message = nl == std::string::npos ? "" : message.substr(nl);
      message = message.substr(0, message.find('\n'));
    }
    const std::string how = WIFEXITED(status)
                                ? "exit " + std::to_string(WEXITSTATUS(status))
                                : "killed by signal " + std::to_string(WTERMSIG(status));
    throw OutputError("gnuplot failed on figure '" + figure + "' (" + how + "): " + message);
  }
  for (const Figure& f : figures) {
    if (o.svg) {
      const std::string p = figure_dir + "/" + f.name + ".svg";
      const std::string text = ReadText(p);
      if (!text.empty()) {
        std::ofstream out(p, std::ios::binary | std::ios::trunc);
        out << LightenSvg(text, f.caption);
        out.close();
        if (!out) throw OutputError(p + ": cannot rewrite the figure");
      }
    }
    for (const char* ext : {".svg", ".pdf"}) {
      if ((ext[1] == 's' && !o.svg) || (ext[1] == 'p' && !o.pdf)) continue;
      const std::string p = figure_dir + "/" + f.name + ext;
      std::error_code ec;
      const auto size = fs::file_size(p, ec);
      if (ec || size == 0)
        throw OutputError("gnuplot wrote no " + std::string(ext + 1) + " for figure '" + f.name +
                          "' (" + p + ")");
    }
  }
  std::error_code ec;
  fs::remove(script_path, ec);
  fs::remove(log_path, ec);
}

}  // namespace vibiso
