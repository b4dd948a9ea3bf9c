#include "vibiso/report/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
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

// The script lines for one axis (which = "x" or "y").
void AxisCommands(const FigureAxis& a, const char* which, std::ostringstream& s) {
  s << "set " << which << "label " << Quote(a.Label()) << "\n";
  if (a.log) {
    s << "set logscale " << which << " 10\n";
    s << "set format " << which << " '%g'\n";
  }
  if (a.min < a.max) s << "set " << which << "range [" << Num(a.min) << ":" << Num(a.max) << "]\n";
  if (!a.tics.empty()) {
    s << "set " << which << "tics (";
    for (std::size_t i = 0; i < a.tics.size(); ++i) {
      if (i) s << ", ";
      s << Quote(a.tics[i].second) << " " << Num(a.tics[i].first);
    }
    s << ")";
    if (a.rotate_tics) s << " rotate by 45 right";
    s << "\n";
  }
}

std::string StyleClause(SeriesStyle style, int lt) {
  std::string lts = " lt " + std::to_string(lt);
  switch (style) {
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

std::string GnuplotScript(const std::vector<Figure>& figures, const std::string& figure_dir,
                          const GnuplotOptions& o, std::vector<ScriptFigureLines>* lines) {
  for (const Figure& f : figures) f.Check();
  const std::vector<std::string>& palette = FigurePalette();
  std::ostringstream s;
  s << "# vibiso report: " << figures.size() << " figure(s); generated, do not edit\n";
  s << "set encoding utf8\n";
  for (std::size_t i = 0; i < palette.size(); ++i) {
    s << "set linetype " << i + 1 << " lc rgb '" << palette[i] << "' lw 1.5 pt 7 ps 0.6 dt 1\n";
  }
  s << "set linetype cycle " << palette.size() << "\n";
  const std::string svg_term = "set terminal svg size " + std::to_string(o.svg_width_px) + "," +
                               std::to_string(o.svg_height_px) + " dynamic noenhanced font " +
                               Quote(o.font + "," + std::to_string(o.svg_font_pt)) +
                               " background rgb 'white'\n";
  const std::string pdf_term = "set terminal pdfcairo size " + Num(o.pdf_width_in) + "in," +
                               Num(o.pdf_height_in) + "in noenhanced font " +
                               Quote(o.font + "," + std::to_string(o.pdf_font_pt)) + "\n";
  int line = CountLines(s.str()) + 1;
  for (std::size_t fi = 0; fi < figures.size(); ++fi) {
    const Figure& f = figures[fi];
    std::ostringstream b;
    b << "# figure " << f.name << "\n";
    b << "reset\n";
    // Data blocks first: one per series.
    for (std::size_t si = 0; si < f.series.size(); ++si) {
      const FigureSeries& ser = f.series[si];
      b << "$d" << fi << "_" << si << " << EOD\n";
      for (std::size_t k = 0; k < ser.x.size(); ++k) {
        double xv = ser.x[k], yv = ser.y[k];
        if (f.x.log && !(xv > 0.0)) xv = NAN;
        if (f.y.log && !(yv > 0.0)) yv = NAN;
        b << Num(xv) << " " << Num(yv) << "\n";
      }
      b << "EOD\n";
    }
    b << "set style line 100 lc rgb '#d9d9d9' lw 0.5 dt 1\n";
    b << "set grid back ls 100\n";
    b << "set border lw 0.8\n";
    b << "set tics nomirror out scale 0.6\n";
    b << "set border 3\n";
    if (!f.title.empty()) b << "set title " << Quote(f.title) << "\n";
    AxisCommands(f.x, "x", b);
    AxisCommands(f.y, "y", b);
    if (f.legend && (f.series.size() > 3 || f.legend_position == "below")) {
      // Many entries would hide the curves: the legend goes below the plot.
      b << "set key below horizontal samplen 2.5 spacing 1.1 maxrows 3\n";
    } else if (f.legend) {
      b << "set key " << f.legend_position << " opaque samplen 2.5 spacing 1.1\n";
    } else {
      b << "unset key\n";
    }
    bool bars = false;
    for (const FigureSeries& ser : f.series) bars = bars || ser.style == SeriesStyle::kBars;
    if (bars) b << "set boxwidth 0.7 relative\n";
    int tag = 1;
    for (const MarkerLine& m : f.markers) {
      if (m.orientation == MarkerLine::Orientation::kVertical) {
        if (f.x.log && !(m.value > 0.0)) continue;
        b << "set arrow " << tag++ << " from first " << Num(m.value) << ", graph 0 to first "
          << Num(m.value) << ", graph 1 nohead back lc rgb '#666666' lw 1 dt 2\n";
        if (!m.label.empty()) {
          b << "set label " << Quote(m.label) << " at first " << Num(m.value)
            << ", graph 0.96 left offset character 0.3,0 textcolor rgb '#444444'\n";
        }
      } else {
        if (f.y.log && !(m.value > 0.0)) continue;
        b << "set arrow " << tag++ << " from graph 0, first " << Num(m.value)
          << " to graph 1, first " << Num(m.value) << " nohead back lc rgb '#B00000' lw 1.2 dt 3\n";
        if (!m.label.empty()) {
          b << "set label " << Quote(m.label) << " at graph 0.01, first " << Num(m.value)
            << " left offset 0,character 0.6 textcolor rgb '#B00000'\n";
        }
      }
    }
    std::string plot = "plot ";
    int next_color = 0;
    for (std::size_t si = 0; si < f.series.size(); ++si) {
      const FigureSeries& ser = f.series[si];
      const int color = ser.color >= 0 ? ser.color : next_color++;
      if (si) plot += ", \\\n     ";
      plot += "$d" + std::to_string(fi) + "_" + std::to_string(si) + " using 1:2 " +
              StyleClause(ser.style, color % static_cast<int>(palette.size()) + 1) +
              (ser.label.empty() ? std::string(" notitle") : " title " + Quote(ser.label));
    }
    bool first_terminal = true;
    if (o.svg) {
      b << svg_term << "set output " << Quote(figure_dir + "/" + f.name + ".svg") << "\n";
      b << plot << "\n";
      first_terminal = false;
    }
    if (o.pdf) {
      b << pdf_term << "set output " << Quote(figure_dir + "/" + f.name + ".pdf") << "\n";
      b << (first_terminal ? plot : std::string("replot")) << "\n";
    }
    b << "unset output\n";
    for (std::size_t si = 0; si < f.series.size(); ++si)
      b << "undefine $d" << fi << "_" << si << "\n";
    const std::string block = b.str();
    const int n = CountLines(block);
    if (lines) lines->push_back({f.name, line, line + n - 1});
    line += n;
    s << block;
  }
  return s.str();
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
