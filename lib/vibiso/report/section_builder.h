// Internal to report/: what the section builders share (report_sections.cc assembles the
// report; replay_sections.cc and design_sections.cc build the sections of replay, model and
// feedforward inputs): the Builder that collects blocks, figures and tables in report order,
// and the readers of the metrics JSON a replay file carries.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/report/report_sections.h"

namespace vibiso::report_internal {

using nlohmann::json;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Run = ReportInputs::Run;

// The metrics JSON a replay file carries has every key of `vibiso replay --json`; a key that is
// missing means the file and this vibiso disagree on the schema, so it is an error naming the
// key rather than a blank table cell. A null value (or a null parent block) is a figure the
// replay could not define (e.g. no steady window): NaN, shown as a dash.
inline const json& Member(const json& j, const char* key) {
  static const json kNull;
  if (j.is_null()) return kNull;
  if (!j.is_object()) {
    throw InputError(std::string("replay metrics: expected an object holding '") + key + "'");
  }
  auto it = j.find(key);
  if (it == j.end()) {
    throw InputError(std::string("replay metrics: missing key '") + key +
                     "' (the file was written by a vibiso whose metrics differ from this one's)");
  }
  return *it;
}

// A number from a metrics JSON object; NaN when it or its block is null.
inline double Get(const json& j, const char* key) {
  const json& v = Member(j, key);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) {
    throw InputError(std::string("replay metrics: '") + key + "' is not a number");
  }
  return v.get<double>();
}

// A member of a JSON object (null when it, or its parent block, is null).
inline const json& Sub(const json& j, const char* key) { return Member(j, key); }

inline std::string GetText(const json& j, const char* key) {
  const json& v = Member(j, key);
  return v.is_string() ? v.get<std::string>() : "";
}

inline std::string Or(const std::string& s, const std::string& fallback) {
  return s.empty() ? fallback : s;
}

inline std::string UnitOr1(const std::string& u) { return u.empty() ? "1" : u; }

inline std::string Hz(double f) { return ShortNumber(f, 6) + " Hz"; }

inline std::vector<double> Std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

inline std::vector<double> Sqrt(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = std::sqrt(v(i));
  return out;
}

inline std::vector<double> Indices(Eigen::Index n, double first = 0.0) {
  std::vector<double> out(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    out[static_cast<std::size_t>(i)] = first + static_cast<double>(i);
  return out;
}

// Collects blocks, figures and tables in report order.
struct Builder {
  std::string report_dir;  // ReportContentOptions::report_dir
  ReportDocument doc;
  std::vector<Figure> figures;
  std::vector<Table> tables;
  std::set<std::string> used;

  void Heading(const std::string& text, int level = 2) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::kHeading;
    b.level = level;
    b.text = text;
    doc.blocks.push_back(std::move(b));
  }
  void Para(const std::string& text) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::kParagraph;
    b.text = text;
    doc.blocks.push_back(std::move(b));
  }
  void List(std::vector<std::string> items) {
    if (items.empty()) return;
    ReportBlock b;
    b.kind = ReportBlock::Kind::kList;
    b.items = std::move(items);
    doc.blocks.push_back(std::move(b));
  }
  void Code(const std::string& text) {
    ReportBlock b;
    b.kind = ReportBlock::Kind::kCode;
    b.text = text;
    doc.blocks.push_back(std::move(b));
  }
  // An input's path as the report shows it (ShownPath).
  std::string Path(const std::string& path) const { return ShownPath(path, report_dir); }
  // A sentence with the absolute paths in it (words starting with '/', up to a blank, ')' or
  // ',') shown as Path shows them: "true plant (/tmp/x/log.h5 /truth/plant)" names the log
  // relative to the report. A word that is an HDF5 object path inside a file ("/truth/plant",
  // after another path) is left as it is.
  std::string Paths(const std::string& text) const {
    std::string out;
    bool after_path = false;
    for (std::size_t i = 0; i < text.size();) {
      const bool word_start = i == 0 || text[i - 1] == ' ' || text[i - 1] == '(';
      if (text[i] == '/' && word_start && !after_path) {
        const std::size_t end = text.find_first_of(" ),", i);
        const std::size_t n = (end == std::string::npos ? text.size() : end) - i;
        out += Path(text.substr(i, n));
        i += n;
        after_path = true;
        continue;
      }
      if (text[i] == ')' || text[i] == ',') after_path = false;
      out += text[i++];
    }
    return out;
  }
  // Names are file stems: a clash (an input called like another's figure) gets a suffix.
  std::string Fresh(const std::string& name) {
    std::string n = name;
    for (int k = 2; used.count(n); ++k) n = name + "-" + std::to_string(k);
    used.insert(n);
    return n;
  }
  void Add(Figure f) {
    f.name = Fresh(f.name);
    ReportBlock b;
    b.kind = ReportBlock::Kind::kFigure;
    b.figure_name = f.name;
    b.figure_caption = f.caption;
    doc.blocks.push_back(std::move(b));
    figures.push_back(std::move(f));
  }
  void Add(Table t) {
    t.name = Fresh("table:" + t.name).substr(6);
    t.Check();
    ReportBlock b;
    b.kind = ReportBlock::Kind::kTable;
    b.table = t;
    doc.blocks.push_back(std::move(b));
    tables.push_back(std::move(t));
  }
};

inline FigureSeries Series(std::vector<double> x, std::vector<double> y, std::string label,
                           SeriesStyle style, int color = -1) {
  FigureSeries s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.label = std::move(label);
  s.style = style;
  s.color = color;
  return s;
}

inline MarkerLine Vertical(double x, std::string label) {
  return {MarkerLine::Orientation::kVertical, x, std::move(label)};
}
inline MarkerLine Horizontal(double y, std::string label) {
  return {MarkerLine::Orientation::kHorizontal, y, std::move(label)};
}

inline FigureAxis Axis(std::string label, std::string unit, bool log = false) {
  FigureAxis a;
  a.label = std::move(label);
  a.unit = std::move(unit);
  a.log = log;
  return a;
}

inline bool AnyPositive(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x > 0; });
}

// Characters of a panel title that fit half a column-wide figure at 8 pt.
inline constexpr std::size_t kHalfColumnTitleChars = 22;

// Single-panel figures as one grid (small multiples): panel i is parts[i]'s own panel titled
// panel_titles[i]; the panels share their axes when all of them have the same axis labels
// (quantity and unit), else each keeps its own (and the grid is one column).
// The grid has two columns when the panels share their axes and the titles are short.
inline Figure GridOf(std::vector<Figure> parts, const std::vector<std::string>& panel_titles,
                     std::string name, std::string title, std::string caption) {
  Figure g;
  g.name = std::move(name);
  g.title = std::move(title);
  g.caption = std::move(caption);
  bool same = true;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    FigurePanel p = static_cast<FigurePanel&>(parts[i]);
    p.title = i < panel_titles.size() ? panel_titles[i] : "";
    same = same && p.x.Label() == parts[0].x.Label() && p.y.Label() == parts[0].y.Label();
    g.panels.push_back(std::move(p));
  }
  g.shared_axes = same;
  // Two columns of shared panels, unless a panel title would run past half a column's width
  // at the report's text size (e.g. "strut1_geophone<-strut1_piezo").
  std::size_t longest = 0;
  for (const std::string& t : panel_titles) longest = std::max(longest, t.size());
  g.columns = same && g.panels.size() > 1 && longest <= kHalfColumnTitleChars ? 2 : 1;
  return g;
}

// Sections (replay_sections.cc): the comparison of several runs, and one run's tables and
// figures.
void Comparison(const std::vector<Run>& runs, const std::string& study_title, Builder& b);
void RunTables(const Run& run, Builder& b);
void RunFigures(const Run& run, const ReportContentOptions& q, Builder& b);
// Sections (design_sections.cc): a model file, a feedforward file, Hampton et al.'s Table I.
void ModelSection(const std::string& name, const ModelInput& in, bool all_figures, Builder& b);
void FeedforwardSection(const std::string& name, const FeedforwardInput& in, Builder& b);
void Table1Section(Builder& b);
// Hatonen et al. 2007: eq. (20)'s z_1, z_5 at the paper's b = 0.2963 (with the N = 180 and
// fs = 400 Hz it implies), Proposition 1's verdict on that b, and Table 1 in the paper's order
// beside the naval-mount plant's and the first adjoint design's 60 Hz eigenvalues of G G*, and per
// adjoint run the predicted against measured periods to -20 dB per direction with its verdict.
void HatonenSection(const std::vector<ReportInputs::Design>& designs,
                    const std::vector<ReportInputs::Run>& runs, Builder& b);

}  // namespace vibiso::report_internal
