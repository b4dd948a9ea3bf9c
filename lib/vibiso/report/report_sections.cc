#include "vibiso/report/report_sections.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "vibiso/control/lq/lq_table1.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/version.h"
#include "vibiso/dsp/welch.h"

namespace vibiso {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The metrics JSON a replay file carries has every key of `vibiso replay --json`; a key that is
// missing means the file and this vibiso disagree on the schema, so it is an error naming the
// key rather than a blank table cell. A null value (or a null parent block) is a figure the
// replay could not define (e.g. no steady window): NaN, shown as a dash.
const json& Member(const json& j, const char* key) {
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
double Get(const json& j, const char* key) {
  const json& v = Member(j, key);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) {
    throw InputError(std::string("replay metrics: '") + key + "' is not a number");
  }
  return v.get<double>();
}

// A member of a JSON object (null when it, or its parent block, is null).
const json& Sub(const json& j, const char* key) { return Member(j, key); }

std::string GetText(const json& j, const char* key) {
  const json& v = Member(j, key);
  return v.is_string() ? v.get<std::string>() : "";
}

std::string Or(const std::string& s, const std::string& fallback) {
  return s.empty() ? fallback : s;
}

std::string UnitOr1(const std::string& u) { return u.empty() ? "1" : u; }

std::string Hz(double f) { return ShortNumber(f, 6) + " Hz"; }

std::vector<double> Std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

std::vector<double> Sqrt(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = std::sqrt(v(i));
  return out;
}

std::vector<double> Indices(Eigen::Index n, double first = 0.0) {
  std::vector<double> out(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    out[static_cast<std::size_t>(i)] = first + static_cast<double>(i);
  return out;
}

// Collects blocks, figures and tables in report order.
struct Builder {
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

FigureSeries Series(std::vector<double> x, std::vector<double> y, std::string label,
                    SeriesStyle style, int color = -1) {
  FigureSeries s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.label = std::move(label);
  s.style = style;
  s.color = color;
  return s;
}

MarkerLine Vertical(double x, std::string label) {
  return {MarkerLine::Orientation::kVertical, x, std::move(label)};
}
MarkerLine Horizontal(double y, std::string label) {
  return {MarkerLine::Orientation::kHorizontal, y, std::move(label)};
}

FigureAxis Axis(std::string label, std::string unit, bool log = false) {
  FigureAxis a;
  a.label = std::move(label);
  a.unit = std::move(unit);
  a.log = log;
  return a;
}

bool AnyPositive(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x) && x > 0; });
}

// ---------------------------------------------------------------------------------------------
// Several runs: the comparison table and the summary plot.

using Run = ReportInputs::Run;

// The distinct tones of all runs, as their printed labels (6 significant digits, the CSV's
// precision): 120 and 120.0001 Hz are one column, not two with the same header.
std::string ToneLabel(double f) { return ShortNumber(f, 6); }

std::vector<std::string> ToneFrequencies(const std::vector<Run>& runs) {
  std::vector<std::pair<double, std::string>> all;
  for (const Run& r : runs) {
    for (const json& t : Sub(r.in.metrics, "tones")) {
      const double f = Get(t, "frequency_hz");
      if (!std::isfinite(f)) continue;
      const std::string label = ToneLabel(f);
      bool seen = false;
      for (const auto& g : all) seen = seen || g.second == label;
      if (!seen) all.emplace_back(f, label);
    }
  }
  std::sort(all.begin(), all.end());
  std::vector<std::string> labels;
  for (const auto& g : all) labels.push_back(g.second);
  return labels;
}

double ToneReduction(const json& metrics, const std::string& label) {
  for (const json& t : Sub(metrics, "tones")) {
    if (ToneLabel(Get(t, "frequency_hz")) == label) return Get(t, "tone_reduction_db");
  }
  return kNaN;
}

std::string ActuatorUnit(const std::vector<Run>& runs) {
  std::set<std::string> units;
  for (const Run& r : runs)
    for (const std::string& u : r.in.actuator_units) units.insert(u);
  if (units.empty()) return "";
  return units.size() == 1 ? UnitOr1(*units.begin()) : "mixed units";
}

void Comparison(const std::vector<Run>& runs, Builder& b) {
  const std::vector<std::string> tones = ToneFrequencies(runs);
  const std::string au = ActuatorUnit(runs);
  Table t;
  t.name = "attenuation";
  t.caption = runs.size() == 1
                  ? "Attenuation over the steady window (metrics of the replay file)."
                  : "Side-by-side attenuation of the " + std::to_string(runs.size()) +
                        " runs over each run's steady window (metrics of the replay files).";
  t.columns = {{"run", "", 0},    {"file", "", 0},          {"method", "", 0},
               {"status", "", 0}, {"attenuation", "dB", 3}, {"residual over noise", "dB", 3}};
  for (const std::string& f : tones) t.columns.push_back({"tone " + f + " Hz reduction", "dB", 3});
  t.columns.push_back({"convergence", "s", 3});
  t.columns.push_back({"actuator RMS", au, 3});
  t.columns.push_back({"actuator peak", au, 3});
  t.columns.push_back({"saturated fraction", "1", 3});
  for (const Run& r : runs) {
    const json& m = r.in.metrics;
    std::vector<TableCell> row = {TableCell::Text(r.name),
                                  TableCell::Text(r.in.file.path),
                                  TableCell::Text(r.in.file.method),
                                  TableCell::Text(r.in.status),
                                  TableCell::Number(Get(m, "attenuation_db")),
                                  TableCell::Number(Get(m, "residual_over_noise_db"))};
    for (const std::string& f : tones) row.push_back(TableCell::Number(ToneReduction(m, f)));
    row.push_back(TableCell::Number(Get(m, "convergence_time_s")));
    row.push_back(TableCell::Number(Get(m, "actuator_rms")));
    row.push_back(TableCell::Number(Get(m, "actuator_peak")));
    row.push_back(TableCell::Number(Get(m, "saturated_fraction")));
    t.rows.push_back(std::move(row));
  }
  b.Add(std::move(t));
  if (runs.size() < 2) return;

  Figure f;
  f.name = "attenuation-per-run";
  f.title = "Attenuation per run";
  f.x = Axis("Run (row of the attenuation table)", "1");
  f.y = Axis("Reduction", "dB");
  std::vector<double> x = Indices(static_cast<Eigen::Index>(runs.size()), 1.0), att;
  for (const Run& r : runs) att.push_back(Get(r.in.metrics, "attenuation_db"));
  f.series.push_back(Series(x, att, "overall attenuation", SeriesStyle::kBars, 0));
  const std::size_t shown_tones = std::min<std::size_t>(tones.size(), 3);
  for (std::size_t k = 0; k < shown_tones; ++k) {
    std::vector<double> y;
    for (const Run& r : runs) y.push_back(ToneReduction(r.in.metrics, tones[k]));
    if (std::any_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); }))
      f.series.push_back(Series(x, y, tones[k] + " Hz line reduction", SeriesStyle::kPoints,
                                static_cast<int>(k) + 1));
  }
  f.x.min = 0.4;
  f.x.max = static_cast<double>(runs.size()) + 0.6;
  if (runs.size() <= 20) {
    for (std::size_t i = 0; i < runs.size(); ++i)
      f.x.tics.push_back({static_cast<double>(i + 1), runs[i].name});
    f.x.rotate_tics = runs.size() > 4;
  }
  f.markers.push_back(Horizontal(0.0, ""));
  f.caption =
      "Overall attenuation over the steady window (bars) and the line reduction of the "
      "first tones (points) of every run, in the order of the attenuation table; "
      "metrics attenuation_db and tones[].tone_reduction_db of each replay file.";
  b.Add(std::move(f));
}

// ---------------------------------------------------------------------------------------------
// One run in detail.

Eigen::Index SampleAt(double t, double fs, Eigen::Index n) {
  const double k = std::ceil(t * fs - 1e-9);
  return std::clamp<Eigen::Index>(static_cast<Eigen::Index>(k), 0, n);
}

// Welch PSD of one column; the segment length aims at ~1 Hz bins with at least 8 averages.
std::pair<std::vector<double>, std::vector<double>> Psd(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                        double fs) {
  const Eigen::Index n = x.rows();
  Eigen::Index target = 16, most = 16;
  while (static_cast<double>(target) < fs) target *= 2;
  while (static_cast<double>(most * 2) <= static_cast<double>(n) / 4.5) most *= 2;
  WelchOptions o;
  o.segment_length = std::max<Eigen::Index>(16, std::min(target, most));
  const CrossSpectra s = WelchCrossSpectra(x, fs, o);
  std::vector<double> f = Std(s.frequency_hz), p(f.size());
  for (std::size_t j = 0; j < f.size(); ++j) p[j] = s.matrix[j](0, 0).real();
  return {f, p};
}

std::vector<MarkerLine> ToneMarkers(const json& metrics) {
  std::vector<MarkerLine> out;
  if (!metrics.contains("tones")) return out;
  for (const json& t : metrics["tones"]) {
    const double f = Get(t, "frequency_hz");
    if (std::isfinite(f)) out.push_back(Vertical(f, Hz(f)));
  }
  return out;
}

void RunTables(const Run& run, Builder& b) {
  const json& m = run.in.metrics;
  {
    Table t;
    t.name = run.name + "-sensors";
    t.caption = "Per sensor over the steady window " +
                ShortNumber(Get(Sub(m, "steady_window"), "start_s"), 4) + " to " +
                ShortNumber(Get(Sub(m, "steady_window"), "end_s"), 4) + " s (" +
                GetText(Sub(m, "steady_window"), "source") +
                "): RMS before and after control (sensor "
                "units), attenuation, residual over the sensor-noise floor, convergence time.";
    t.columns = {{"sensor", "", 0},      {"unit", "", 0},          {"before RMS", "", 4},
                 {"after RMS", "", 4},   {"attenuation", "dB", 3}, {"residual over noise", "dB", 3},
                 {"convergence", "s", 3}};
    const json& sensors = Sub(m, "sensors");
    for (const std::string& name : run.in.sensor_names) {
      if (!sensors.contains(name)) continue;
      const json& s = sensors[name];
      t.rows.push_back({TableCell::Text(name), TableCell::Text(GetText(s, "unit")),
                        TableCell::Number(Get(s, "before_rms")),
                        TableCell::Number(Get(s, "after_rms")),
                        TableCell::Number(Get(s, "attenuation_db")),
                        TableCell::Number(Get(s, "residual_over_noise_db")),
                        TableCell::Number(Get(s, "convergence_time_s"))});
    }
    t.rows.push_back(
        {TableCell::Text("overall"), TableCell::Text(""), TableCell::Number(Get(m, "before_rms")),
         TableCell::Number(Get(m, "after_rms")), TableCell::Number(Get(m, "attenuation_db")),
         TableCell::Number(Get(m, "residual_over_noise_db")),
         TableCell::Number(Get(m, "convergence_time_s"))});
    b.Add(std::move(t));
  }
  if (m.contains("tones") && !m["tones"].empty()) {
    Table t;
    t.name = run.name + "-tones";
    t.caption =
        "Per disturbance tone over the steady window, summed over the sensors: line "
        "reduction, line level after control over the noise floor, and the line RMS "
        "before and after (Welch PSD over the tone's main lobe).";
    t.columns = {{"frequency", "Hz", 6},        {"line reduction", "dB", 3},
                 {"after over floor", "dB", 3}, {"before line RMS", "", 4},
                 {"after line RMS", "", 4},     {"lobe overlaps another", "", 0}};
    for (const json& x : m["tones"]) {
      const bool overlap = x.contains("lobe_overlaps_other") &&
                           x["lobe_overlaps_other"].is_boolean() &&
                           x["lobe_overlaps_other"].get<bool>();
      t.rows.push_back({TableCell::Number(Get(x, "frequency_hz")),
                        TableCell::Number(Get(x, "tone_reduction_db")),
                        TableCell::Number(Get(x, "after_over_floor_db")),
                        TableCell::Number(Get(x, "before_line_rms")),
                        TableCell::Number(Get(x, "after_line_rms")),
                        TableCell::Text(overlap ? "yes" : "no")});
    }
    b.Add(std::move(t));
  }
}

void RunFigures(const Run& run, const ReportContentOptions& q, Builder& b) {
  const ReplayInput& in = run.in;
  const json& m = in.metrics;
  const ReplaySeries& s = *in.series;
  const Eigen::Index n = s.y.rows(), qn = s.y.cols();
  const double fs = in.fs;
  auto sensor_name = [&](Eigen::Index i) {
    return i < static_cast<Eigen::Index>(in.sensor_names.size())
               ? in.sensor_names[static_cast<std::size_t>(i)]
               : "y" + std::to_string(i + 1);
  };
  auto sensor_unit = [&](Eigen::Index i) {
    return i < static_cast<Eigen::Index>(in.sensor_units.size())
               ? in.sensor_units[static_cast<std::size_t>(i)]
               : std::string();
  };
  const std::vector<MarkerLine> tone_lines = ToneMarkers(m);

  // PSD before / after per sensor over the steady window.
  const json& sw = Sub(m, "steady_window");
  double t0 = Get(sw, "start_s"), t1 = Get(sw, "end_s");
  if (!std::isfinite(t0)) t0 = 0.0;
  if (!std::isfinite(t1)) t1 = static_cast<double>(n) / fs;
  const Eigen::Index k0 = SampleAt(t0, fs, n), k1 = std::max(k0, SampleAt(t1, fs, n));
  const Eigen::Index shown = std::min<Eigen::Index>(qn, q.max_psd_sensors);
  if (k1 - k0 >= 16) {
    for (Eigen::Index i = 0; i < shown; ++i) {
      auto [f, before] = Psd(s.uncontrolled.block(k0, i, k1 - k0, 1), fs);
      auto after = Psd(s.y.block(k0, i, k1 - k0, 1), fs).second;
      Figure fig;
      fig.name = Slug(run.name + "-psd-" + sensor_name(i));
      fig.title = run.name + ": " + sensor_name(i);
      fig.x = Axis("Frequency", "Hz");
      fig.x.min = 0.0;
      fig.x.max = fs / 2;
      fig.y = Axis("PSD", UnitOr1(sensor_unit(i)) + "^2/Hz", true);
      if (!AnyPositive(before) && !AnyPositive(after)) continue;
      if (AnyPositive(before))
        fig.series.push_back(Series(f, before, "uncontrolled", SeriesStyle::kLine, 1));
      if (AnyPositive(after))
        fig.series.push_back(Series(f, std::move(after), "controlled", SeriesStyle::kLine, 0));
      fig.markers = tone_lines;
      fig.caption = "Power spectral density of sensor " + sensor_name(i) +
                    " before (uncontrolled) and after control over the steady window " +
                    ShortNumber(t0, 4) + " to " + ShortNumber(t1, 4) +
                    " s (Welch, Hann, 50 % overlap); dashed lines mark the disturbance tones of "
                    "the metrics.";
      b.Add(std::move(fig));
    }
  }
  if (qn > shown) {
    b.Para("PSD figures are drawn for the first " + std::to_string(shown) + " of " +
           std::to_string(qn) + " sensors (--max-psd-sensors); the tables cover all of them.");
  }

  // Time history of the sensor with the largest uncontrolled RMS.
  if (qn > 0 && n >= 2) {
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < qn; ++i)
      if (s.uncontrolled.col(i).squaredNorm() > s.uncontrolled.col(best).squaredNorm()) best = i;
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / fs);
    auto before = DecimateMinMax(t, s.uncontrolled.col(best), q.max_points);
    auto after = DecimateMinMax(t, s.y.col(best), q.max_points);
    Figure fig;
    fig.name = Slug(run.name + "-time");
    fig.title = run.name + ": " + sensor_name(best);
    fig.x = Axis("Time", "s");
    fig.y = Axis(sensor_name(best), UnitOr1(sensor_unit(best)));
    fig.series.push_back(
        Series(before.first, before.second, "uncontrolled", SeriesStyle::kLine, 1));
    fig.series.push_back(Series(after.first, after.second, "controlled", SeriesStyle::kLine, 0));
    fig.markers.push_back(Vertical(t0, "steady window"));
    fig.legend_position = "below";
    fig.caption = "Time history of sensor " + sensor_name(best) +
                  " (the largest uncontrolled RMS), uncontrolled and controlled; long records "
                  "are drawn as their min/max envelope (at most " +
                  std::to_string(q.max_points) + " points per curve).";
    b.Add(std::move(fig));
  }

  // The overall RMS envelope: convergence of the error norm over time.
  if (in.envelope_time_s.size() > 0) {
    std::string unit = in.envelope_unit;
    if (unit.size() > 2 && unit.compare(unit.size() - 2, 2, "^2") == 0)
      unit.resize(unit.size() - 2);
    Figure fig;
    fig.name = Slug(run.name + "-envelope");
    fig.title = run.name + ": RMS envelope";
    fig.x = Axis("Time", "s");
    fig.y = Axis("RMS over the sensors", UnitOr1(unit), true);
    const std::vector<double> t = Std(in.envelope_time_s);
    std::vector<double> before = Sqrt(in.envelope_before), after = Sqrt(in.envelope_after);
    if (AnyPositive(before))
      fig.series.push_back(Series(t, before, "uncontrolled", SeriesStyle::kLine, 1));
    if (AnyPositive(after))
      fig.series.push_back(Series(t, after, "controlled", SeriesStyle::kLine, 0));
    const double tc = Get(m, "convergence_time_s");
    if (std::isfinite(tc)) fig.markers.push_back(Vertical(tc, "converged"));
    const double final_rms = Get(Sub(m, "convergence"), "final_level_rms");
    if (std::isfinite(final_rms) && final_rms > 0)
      fig.markers.push_back(Horizontal(final_rms, "final level"));
    fig.caption =
        "Convergence of the error norm over time: root of the block power envelope "
        "summed over the sensors (metrics/envelope_before, envelope_after, blocks of " +
        ShortNumber(Get(Sub(m, "convergence"), "block_s"), 3) +
        " s), with the convergence time (within 3 dB of the final level).";
    if (!fig.series.empty()) b.Add(std::move(fig));
  }

  // Batch methods: the error norm per repetition, and the predicted decay beside the measured.
  if (in.repetitions && in.repetitions->error_rms.size() > 0) {
    const RepetitionsInput& r = *in.repetitions;
    Figure fig;
    fig.name = Slug(run.name + "-repetitions");
    fig.title = run.name + ": error per repetition";
    fig.x = Axis("Repetition", "1");
    fig.y = Axis("RMS over the sensors", UnitOr1(sensor_unit(0)), true);
    const std::vector<double> x = Indices(r.error_rms.size());
    const std::vector<double> e = Std(r.error_rms), u = Std(r.uncontrolled_rms);
    if (AnyPositive(u)) fig.series.push_back(Series(x, u, "uncontrolled", SeriesStyle::kLine, 1));
    if (AnyPositive(e))
      fig.series.push_back(Series(x, e, "controlled", SeriesStyle::kLinePoints, 0));
    fig.caption = "Convergence of the error norm over repetitions of " +
                  std::to_string(r.repetition_samples) +
                  " samples (repetitions/error_rms and "
                  "uncontrolled_rms); repetitions to 20 dB: " +
                  (r.repetitions_to_20db >= 0 ? std::to_string(r.repetitions_to_20db) : "never") +
                  ".";
    if (!fig.series.empty()) b.Add(std::move(fig));
  }
  if (!in.directions.empty()) {
    Figure fig;
    fig.name = Slug(run.name + "-directions");
    fig.title = run.name + ": predicted and measured convergence";
    fig.x = Axis("Repetition", "1");
    fig.y = Axis("|c_i| along the predicted direction", UnitOr1(sensor_unit(0)), true);
    int color = 0;
    for (std::size_t k = 0; k < in.directions.size() && k < 3; ++k) {
      const DirectionInput& d = in.directions[k];
      std::vector<Eigen::Index> cols = {0};
      if (k == 0 && d.magnitude.cols() > 1) cols.push_back(d.magnitude.cols() - 1);
      for (Eigen::Index i : cols) {
        if (i >= d.magnitude.cols() || i >= d.predicted_contraction.size()) continue;
        const Eigen::VectorXd mag = d.magnitude.col(i);
        Eigen::Index r0 = 0;
        while (r0 < mag.size() && !(std::isfinite(mag(r0)) && mag(r0) > 0)) ++r0;
        if (r0 == mag.size()) continue;
        const std::vector<double> x = Indices(mag.size());
        std::vector<double> pred(static_cast<std::size_t>(mag.size()), kNaN);
        for (Eigen::Index r = r0; r < mag.size(); ++r)
          pred[static_cast<std::size_t>(r)] =
              mag(r0) * std::pow(d.predicted_contraction(i), static_cast<double>(r - r0));
        const std::string which = Hz(d.frequency_hz) + ", direction " + std::to_string(i + 1);
        fig.series.push_back(Series(x, Std(mag), which + " measured", SeriesStyle::kPoints, color));
        fig.series.push_back(
            Series(x, pred, which + " predicted", SeriesStyle::kDashedLine, color));
        ++color;
      }
    }
    fig.caption =
        "Error phasor along the eigen-directions of the design's predicted repetition "
        "map T = I - G L (directions/<k>/magnitude, slowest direction 1): measured per "
        "repetition (points) beside the prediction |c(r0)| c_pred^(r - r0) "
        "(predicted_contraction, dashed).";
    if (!fig.series.empty()) b.Add(std::move(fig));

    Table t;
    t.name = run.name + "-convergence";
    t.caption =
        "Contraction per repetition along each predicted direction: predicted by the "
        "design beside measured on the replay, and repetitions to 20 dB (inf or missing: "
        "never / too few repetitions above the noise).";
    t.columns = {{"frequency", "Hz", 6},
                 {"direction", "", 0},
                 {"predicted contraction", "1", 5},
                 {"measured contraction", "1", 5},
                 {"predicted reps to 20 dB", "1", 4},
                 {"measured reps to 20 dB", "1", 4},
                 {"observed reps to 20 dB", "1", 4}};
    auto at = [](const Eigen::VectorXd& v, Eigen::Index i) { return i < v.size() ? v(i) : kNaN; };
    for (const DirectionInput& d : in.directions) {
      for (Eigen::Index i = 0; i < d.predicted_contraction.size(); ++i) {
        t.rows.push_back({TableCell::Number(d.frequency_hz), TableCell::Text(std::to_string(i + 1)),
                          TableCell::Number(at(d.predicted_contraction, i)),
                          TableCell::Number(at(d.measured_contraction, i)),
                          TableCell::Number(at(d.predicted_repetitions_to_20db, i)),
                          TableCell::Number(at(d.measured_repetitions_to_20db, i)),
                          TableCell::Number(at(d.observed_repetitions_to_20db, i))});
      }
    }
    b.Add(std::move(t));

    bool eig = false;
    for (const DirectionInput& d : in.directions) eig = eig || d.plant_eigenvalues.size() > 0;
    if (eig) {
      Table e;
      e.name = run.name + "-eigenvalues";
      const std::string gu = "(" + UnitOr1(sensor_unit(0)) + "/" +
                             UnitOr1(in.actuator_units.empty() ? "" : in.actuator_units[0]) + ")^2";
      e.caption =
          "Eigenvalues of G G* at the controlled harmonics, in the order of the "
          "predicted directions, slowest first (directions/<k>/plant_eigenvalues; "
          "Hatonen et al. 2007, Table 1): the small ones are the slow directions of the "
          "adjoint method.";
      e.columns = {{"frequency", "Hz", 6}};
      Eigen::Index qe = 0;
      for (const DirectionInput& d : in.directions) qe = std::max(qe, d.plant_eigenvalues.size());
      for (Eigen::Index i = 0; i < qe; ++i)
        e.columns.push_back({"lambda " + std::to_string(i + 1), gu, 4});
      for (const DirectionInput& d : in.directions) {
        std::vector<TableCell> row = {TableCell::Number(d.frequency_hz)};
        for (Eigen::Index i = 0; i < qe; ++i)
          row.push_back(TableCell::Number(at(d.plant_eigenvalues, i)));
        e.rows.push_back(std::move(row));
      }
      b.Add(std::move(e));
    }
  }

  // Actuator usage against the limits.
  const Eigen::Index ma = s.u.cols();
  if (ma > 0 && n >= 2) {
    Eigen::Index best = 0;
    for (Eigen::Index a = 1; a < ma; ++a)
      if (s.u_command.col(a).cwiseAbs().maxCoeff() > s.u_command.col(best).cwiseAbs().maxCoeff())
        best = a;
    const std::string an = best < static_cast<Eigen::Index>(in.actuator_names.size())
                               ? in.actuator_names[static_cast<std::size_t>(best)]
                               : "u" + std::to_string(best + 1);
    const std::string au = best < static_cast<Eigen::Index>(in.actuator_units.size())
                               ? UnitOr1(in.actuator_units[static_cast<std::size_t>(best)])
                               : "1";
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / fs);
    auto cmd = DecimateMinMax(t, s.u_command.col(best), q.max_points);
    auto applied = DecimateMinMax(t, s.u.col(best), q.max_points);
    Figure fig;
    fig.name = Slug(run.name + "-actuator");
    fig.title = run.name + ": " + an;
    fig.x = Axis("Time", "s");
    fig.y = Axis(an, au);
    fig.legend_position = "below";
    fig.series.push_back(
        Series(cmd.first, cmd.second, "commanded (u_command)", SeriesStyle::kLine, 1));
    fig.series.push_back(
        Series(applied.first, applied.second, "applied (u)", SeriesStyle::kLine, 0));
    // 0 = the replay applied no limit.
    const double limit =
        best < in.saturation.size() && in.saturation(best) > 0 ? in.saturation(best) : kNaN;
    const double peak = s.u_command.col(best).cwiseAbs().maxCoeff();
    // The limit lines are drawn when the commands come within a factor 10 of them; otherwise
    // they would flatten the curves to a line.
    if (std::isfinite(limit) && limit > 0 && peak >= 0.1 * limit) {
      fig.markers.push_back(Horizontal(limit, "limit +" + ShortNumber(limit, 4) + " " + au));
      fig.markers.push_back(Horizontal(-limit, "limit -" + ShortNumber(limit, 4) + " " + au));
    }
    const json& act = Sub(Sub(m, "actuators"), an.c_str());
    fig.caption = "Actuator " + an +
                  " (the largest commanded peak): as commanded and as applied "
                  "after the actuator limits; saturated fraction " +
                  ShortNumber(Get(act, "saturated_fraction"), 3) +
                  (std::isfinite(limit)
                       ? ", limit +-" + ShortNumber(limit, 4) + " " + au +
                             (peak < 0.1 * limit
                                  ? " (peak " + ShortNumber(peak, 3) + ", far below: not drawn)"
                                  : "")
                       : ", no limit known") +
                  ".";
    b.Add(std::move(fig));

    Table ta;
    ta.name = run.name + "-actuators";
    ta.caption =
        "Actuator usage: RMS over the record and over the steady window, peak, fraction "
        "of samples saturated, and the limit (when the replay file states it).";
    ta.columns = {{"actuator", "", 0},   {"unit", "", 0}, {"RMS", "", 4},
                  {"steady RMS", "", 4}, {"peak", "", 4}, {"saturated fraction", "1", 3},
                  {"limit", "", 4}};
    for (std::size_t a = 0; a < in.actuator_names.size(); ++a) {
      const std::string& name = in.actuator_names[a];
      const json& x = Sub(Sub(m, "actuators"), name.c_str());
      ta.rows.push_back({TableCell::Text(name), TableCell::Text(GetText(x, "unit")),
                         TableCell::Number(Get(x, "actuator_rms")),
                         TableCell::Number(Get(x, "actuator_steady_rms")),
                         TableCell::Number(Get(x, "actuator_peak")),
                         TableCell::Number(Get(x, "saturated_fraction")),
                         TableCell::Number(static_cast<Eigen::Index>(a) < in.saturation.size() &&
                                                   in.saturation(static_cast<Eigen::Index>(a)) > 0
                                               ? in.saturation(static_cast<Eigen::Index>(a))
                                               : kNaN)});
    }
    b.Add(std::move(ta));
  }
}

// ---------------------------------------------------------------------------------------------
// Model files.

void ModelSection(const std::string& name, const ModelInput& in, Builder& b) {
  b.Heading("Identified model " + name);
  std::string text = "File " + in.file.path + ": method " + Or(in.file.method, "?") + ", " +
                     std::to_string(in.output_names.size()) + " outputs, " +
                     std::to_string(in.input_names.size()) + " inputs, sampled at " +
                     ShortNumber(in.fs, 6) + " Hz";
  if (in.order > 0) text += ", order " + std::to_string(in.order);
  if (std::isfinite(in.damping_threshold))
    text += ", damping threshold " + ShortNumber(in.damping_threshold, 4);
  if (std::isfinite(in.suggested_threshold))
    text += " (largest-gap suggestion " + ShortNumber(in.suggested_threshold, 4) + ")";
  b.Para(text + ".");
  if (in.modes.empty()) {
    b.Para("This model has no mode list (method " + Or(in.file.method, "?") + ").");
    return;
  }
  const bool classified = std::isfinite(in.damping_threshold);
  Table t;
  t.name = name + "-modes";
  t.caption = classified ? "Modes of the identified ARX model, one per conjugate pair "
                           "(clearbox/modes): frequency, damping ratio, |z| and the class; "
                           "modes damped less than the threshold are disturbance modes."
                         : "Modes of the identified state-space model (eigenvalues of A), one "
                           "per conjugate pair.";
  t.columns = {{"mode", "", 0}, {"frequency", "Hz", 6}, {"damping ratio", "1", 4}, {"|z|", "1", 6}};
  if (classified) t.columns.push_back({"class", "", 0});
  for (std::size_t i = 0; i < in.modes.size(); ++i) {
    const ModeRow& r = in.modes[i];
    std::vector<TableCell> row = {
        TableCell::Text(std::to_string(i + 1)), TableCell::Number(r.frequency_hz),
        TableCell::Number(r.damping_ratio), TableCell::Number(r.magnitude)};
    if (classified) row.push_back(TableCell::Text(r.disturbance ? "disturbance" : "plant"));
    t.rows.push_back(std::move(row));
  }
  b.Add(std::move(t));

  // Damping against frequency on a log axis, as Agrawal & Chen 2004 Fig. 5; undamped modes
  // (damping <= floor, e.g. exactly 0 for a pure tone) are drawn on the floor.
  const double floor = classified && in.damping_threshold > 0 ? in.damping_threshold / 100 : 1e-5;
  Figure f;
  f.name = name + "-damping";
  f.title = name + ": modes";
  f.x = Axis("Frequency", "Hz");
  f.y = Axis("Damping ratio", "1", true);
  std::vector<double> px, py, dx, dy;
  for (const ModeRow& r : in.modes) {
    const double z = std::max(r.damping_ratio, floor);
    (r.disturbance ? dx : px).push_back(r.frequency_hz);
    (r.disturbance ? dy : py).push_back(z);
  }
  if (!px.empty()) f.series.push_back(Series(px, py, "plant modes", SeriesStyle::kPoints, 0));
  if (!dx.empty()) f.series.push_back(Series(dx, dy, "disturbance modes", SeriesStyle::kPoints, 1));
  f.y.min = floor / 2;
  f.y.max = 2.0;
  if (classified)
    f.markers.push_back(Horizontal(in.damping_threshold,
                                   "damping threshold " + ShortNumber(in.damping_threshold, 3)));
  f.caption =
      "Identified modes and their damping ratios (Agrawal & Chen 2004, Fig. 5): modes "
      "below the damping threshold (dotted line) are classified as disturbance modes; "
      "modes damped less than " +
      ShortNumber(floor, 3) + " are drawn at that floor.";
  b.Add(std::move(f));

  if (!in.tone_se_hz.empty()) {
    Table tt;
    tt.name = name + "-tones";
    tt.caption =
        "Disturbance tones refined on eta(k) (clearbox/tones): frequency and its standard error.";
    tt.columns = {{"tone", "", 0}, {"frequency", "Hz", 8}, {"standard error", "Hz", 3}};
    for (std::size_t i = 0; i < in.tone_hz.size(); ++i) {
      tt.rows.push_back({TableCell::Text(std::to_string(i + 1)), TableCell::Number(in.tone_hz[i]),
                         TableCell::Number(i < in.tone_se_hz.size() ? in.tone_se_hz[i] : kNaN)});
    }
    b.Add(std::move(tt));
  }
}

// ---------------------------------------------------------------------------------------------
// Feedforward files.

std::string GainUnit(const std::string& input_unit, const std::string& state_unit, int s_power) {
  std::string u = UnitOr1(input_unit);
  if (s_power > 0) u += " s" + (s_power > 1 ? "^" + std::to_string(s_power) : std::string());
  const std::string su = UnitOr1(state_unit);
  return u + "/" + (su.find_first_of("/ ") != std::string::npos ? "(" + su + ")" : su);
}

void FeedforwardSection(const std::string& name, const FeedforwardInput& in, Builder& b) {
  b.Heading("Feedforward design " + name);
  b.Para("File " + in.file.path + ": method " + Or(in.file.method, "?") + ", " +
         std::to_string(in.sensor_names.size()) + " sensors, " +
         std::to_string(in.actuator_names.size()) + " actuators, " + ShortNumber(in.fs, 6) +
         " Hz.");
  if (in.lqff) {
    const LqffInput& l = *in.lqff;
    b.Para("LQR + preview feedforward (Hampton et al. 1992) for model " + l.model + ": " +
           l.model_description +
           (l.discrete ? " Discrete design (DARE)." : " Continuous design (CARE).") +
           " DC gain reduction by the feedforward: " + ShortNumber(l.dc_gain_reduction, 7) +
           "; Riccati relative residual " + ShortNumber(l.relative_residual, 3) + ".");
    if (l.bode_hz.size() > 0) {
      Figure f;
      f.name = name + "-bode";
      f.title = name + ": transmissibility";
      f.x = Axis("Frequency", "Hz", true);
      f.y = Axis("Transmissibility |x_e/d|", "1", true);
      const std::vector<double> x = Std(l.bode_hz);
      f.series.push_back(
          Series(x, Std(l.bode_open_loop), "open loop (passive)", SeriesStyle::kDashedLine, 7));
      f.series.push_back(Series(x, Std(l.bode_lqr), "LQR", SeriesStyle::kLine, 0));
      if (l.bode_lqr_ff.size() > 0 && AnyPositive(Std(l.bode_lqr_ff)))
        f.series.push_back(
            Series(x, Std(l.bode_lqr_ff), "LQR + feedforward", SeriesStyle::kLine, 1));
      f.caption =
          "Transmissibility from the wall to the experiment (lqff/bode): the passive mount, "
          "LQR feedback alone and LQR with the preview feedforward (Hampton et al. 1992).";
      b.Add(std::move(f));
    }
    Table g;
    g.name = name + "-gains";
    g.caption =
        "Feedback gain K (u = -K x) and feedforward gains Kf_r (u_ff = sum_r Kf_r f^(r), "
        "f = E w), per state.";
    g.columns = {{"gain", "", 0}, {"state", "", 0}, {"value", "", 6}, {"unit", "", 0}};
    auto state = [&](Eigen::Index j, bool unit) -> std::string {
      const auto& v = unit ? l.state_units : l.state_names;
      return j < static_cast<Eigen::Index>(v.size()) ? v[static_cast<std::size_t>(j)]
                                                     : (unit ? "" : "x" + std::to_string(j + 1));
    };
    for (Eigen::Index j = 0; j < l.K.size(); ++j)
      g.rows.push_back({TableCell::Text("K"), TableCell::Text(state(j, false)),
                        TableCell::Number(l.K(j)),
                        TableCell::Text(GainUnit(l.input_unit, state(j, true), 0))});
    for (std::size_t r = 0; r < l.Kf.size(); ++r)
      for (Eigen::Index j = 0; j < l.Kf[r].size(); ++j)
        g.rows.push_back(
            {TableCell::Text("Kf_" + std::to_string(r)), TableCell::Text(state(j, false)),
             TableCell::Number(l.Kf[r](j)),
             TableCell::Text(GainUnit(l.input_unit, state(j, true), static_cast<int>(r) + 1))});
    b.Add(std::move(g));
    if (l.poles_real.size() > 0 && l.poles_real.size() == l.poles_imag.size()) {
      Table p;
      p.name = name + "-poles";
      p.caption = l.discrete ? "Closed-loop eigenvalues of Ad - Bd K (z-plane)."
                             : "Closed-loop poles of A - B K (s-plane): real and imaginary part, "
                               "natural frequency and damping ratio.";
      if (l.discrete) {
        p.columns = {{"real", "1", 6}, {"imaginary", "1", 6}, {"|z|", "1", 6}};
      } else {
        p.columns = {{"real", "1/s", 6},
                     {"imaginary", "rad/s", 6},
                     {"natural frequency", "Hz", 5},
                     {"damping ratio", "1", 4}};
      }
      for (Eigen::Index i = 0; i < l.poles_real.size(); ++i) {
        const double re = l.poles_real(i), im = l.poles_imag(i), mag = std::hypot(re, im);
        if (l.discrete)
          p.rows.push_back({TableCell::Number(re), TableCell::Number(im), TableCell::Number(mag)});
        else
          p.rows.push_back({TableCell::Number(re), TableCell::Number(im),
                            TableCell::Number(mag / (2 * M_PI)),
                            TableCell::Number(mag > 0 ? -re / mag : kNaN)});
      }
      b.Add(std::move(p));
    }
  }
  if (in.prediction && in.prediction->frequencies_hz.size() > 0) {
    const PredictionInput& p = *in.prediction;
    Table t;
    t.name = name + "-prediction";
    t.caption =
        "Predicted repetition-to-repetition convergence (prediction/): spectral radius "
        "and norm of T = I - G L per frequency, and the contraction of each direction "
        "(slowest first).";
    t.columns = {{"frequency", "Hz", 6}, {"spectral radius", "1", 5}, {"norm", "1", 5}};
    for (Eigen::Index i = 0; i < p.contraction.cols(); ++i)
      t.columns.push_back({"contraction " + std::to_string(i + 1), "1", 5});
    for (Eigen::Index k = 0; k < p.frequencies_hz.size(); ++k) {
      std::vector<TableCell> row = {
          TableCell::Number(p.frequencies_hz(k)),
          TableCell::Number(k < p.spectral_radius.size() ? p.spectral_radius(k) : kNaN),
          TableCell::Number(k < p.norm.size() ? p.norm(k) : kNaN)};
      for (Eigen::Index i = 0; i < p.contraction.cols(); ++i)
        row.push_back(TableCell::Number(k < p.contraction.rows() ? p.contraction(k, i) : kNaN));
      t.rows.push_back(std::move(row));
    }
    b.Add(std::move(t));
  }
  // Eigenvalues of G G^H at the harmonics: adjoint from /prediction, fdcb computed.
  Eigen::VectorXd freqs;
  Eigen::MatrixXd eig;
  std::string source;
  if (in.prediction && in.prediction->plant_eigenvalues.size() > 0) {
    freqs = in.prediction->frequencies_hz;
    eig = in.prediction->plant_eigenvalues;
    source =
        "prediction/plant_eigenvalues, in the order of the predicted directions, slowest first";
  } else if (in.fdcb_plant_eigenvalues.size() > 0) {
    freqs = in.fdcb_frequencies_hz;
    eig = in.fdcb_plant_eigenvalues;
    source = "computed from fdcb/plant_response_real, _imag, largest first";
  }
  if (eig.size() > 0 && eig.rows() == freqs.size()) {
    Table t;
    t.name = name + "-eigenvalues";
    const std::string gu = "(" + UnitOr1(in.sensor_units.empty() ? "" : in.sensor_units[0]) + "/" +
                           UnitOr1(in.actuator_units.empty() ? "" : in.actuator_units[0]) + ")^2";
    t.caption = "Eigenvalues of G G* at the controlled harmonics (" + source +
                "; Hatonen et al. 2007, Table 1 style).";
    t.columns = {{"frequency", "Hz", 6}};
    for (Eigen::Index i = 0; i < eig.cols(); ++i)
      t.columns.push_back({"lambda " + std::to_string(i + 1), gu, 4});
    for (Eigen::Index k = 0; k < eig.rows(); ++k) {
      std::vector<TableCell> row = {TableCell::Number(freqs(k))};
      for (Eigen::Index i = 0; i < eig.cols(); ++i) row.push_back(TableCell::Number(eig(k, i)));
      t.rows.push_back(std::move(row));
    }
    b.Add(std::move(t));
  }
}

void Table1Section(Builder& b) {
  b.Heading("Table I (Hampton et al. 1992)");
  const std::vector<Table1Entry> entries = ReproduceTable1();
  double worst = 0.0;
  Table t;
  t.name = "table1";
  t.caption =
      "Table I of Hampton et al. 1992: the factor by which the proportional preview term "
      "lowers the DC closed-loop gain of the single-mass isolator, computed by vibiso "
      "beside the paper's printed values (weights in the paper's units).";
  t.columns = {{"W3", "", 3},      {"W11", "", 3},    {"W22", "", 3},
               {"vibiso", "1", 7}, {"paper", "1", 7}, {"relative difference", "1", 2}};
  std::vector<double> ratio, ours, paper;
  for (const Table1Entry& e : entries) {
    const double rel = std::fabs(e.factor - e.paper) / std::fabs(e.paper);
    worst = std::max(worst, rel);
    t.rows.push_back({TableCell::Number(e.w3), TableCell::Number(e.w11), TableCell::Number(e.w22),
                      TableCell::Number(e.factor), TableCell::Number(e.paper),
                      TableCell::Number(rel)});
    if (e.w22 == 1.0) {  // the factor does not depend on W22: one point per (W3, W11)
      ratio.push_back(e.w11 / e.w3);
      ours.push_back(e.factor);
      paper.push_back(e.paper);
    }
  }
  b.Para("Largest relative difference from the printed values over the 125 entries: " +
         ShortNumber(worst, 3) + ".");
  Figure f;
  f.name = "table1";
  f.title = "Table I: DC gain reduction by the preview term";
  f.x = Axis("W11 / W3", "A^2/ft^2", true);
  f.y = Axis("DC gain reduction factor", "1", true);
  std::vector<double> cx, cy;
  for (int i = 0; i <= 60; ++i) {
    const double r = std::pow(10.0, -4.0 + 8.0 * i / 60.0);
    cx.push_back(r);
    cy.push_back(DcGainReductionClosedForm(kTable1Stiffness, kTable1Alpha, r, 1.0));
  }
  f.series.push_back(
      Series(cx, cy, "closed form (1 + (alpha/k)^2 W11/W3)^-1/2", SeriesStyle::kLine, 7));
  f.series.push_back(Series(ratio, paper, "paper (Table I)", SeriesStyle::kOpenPoints, 1));
  f.legend_position = "bottom left";
  f.series.push_back(Series(ratio, ours, "vibiso", SeriesStyle::kPoints, 0));
  f.caption =
      "Table I's factor against W11 / W3 (it depends on nothing else): vibiso's designs, "
      "the paper's printed values and the closed form of docs/algorithms.md.";
  b.Add(std::move(f));
  b.Add(std::move(t));
}

// ---------------------------------------------------------------------------------------------
// Provenance.

void ProvenanceSection(const std::vector<InputProvenance>& inputs, const ReportContentOptions& q,
                       Builder& b) {
  b.Heading("Provenance");
  Table t;
  t.name = "inputs";
  t.caption =
      "The report's inputs: schema, method, SHA-256 of the file's bytes (sha256sum), and "
      "the vibiso that wrote each one.";
  t.columns = {{"file", "", 0},    {"schema", "", 0},         {"method", "", 0},
               {"SHA-256", "", 0}, {"vibiso version", "", 0}, {"created (UTC)", "", 0}};
  for (const InputProvenance& p : inputs) {
    t.rows.push_back({TableCell::Text(p.path),
                      TableCell::Text(p.schema + " v" + std::to_string(p.schema_version)),
                      TableCell::Text(p.method), TableCell::Text(p.sha256),
                      TableCell::Text(Or(p.provenance.vibiso_version, "unknown")),
                      TableCell::Text(Or(p.provenance.created_utc, "unknown"))});
  }
  if (!t.rows.empty()) b.Add(std::move(t));
  for (const InputProvenance& p : inputs) {
    b.Heading(p.path, 3);
    b.Code(Or(p.provenance.command_line, "(no command line recorded)"));
    std::vector<std::string> items;
    for (const auto& i : p.provenance.inputs)
      items.push_back("input " + i.path + "  sha256 " + i.sha256);
    if (items.empty()) items.push_back("no inputs recorded");
    b.List(items);
  }
  b.Heading("This report", 3);
  b.Para("Written by vibiso " + std::string(kVersion) + " at " + q.created_utc + " with:");
  b.Code(Or(q.command_line, "(library call)"));
}

}  // namespace

ReportContent BuildReportContent(const ReportInputs& in, const ReportContentOptions& q) {
  const int replays = static_cast<int>(in.runs.size());
  int detailed = 0;
  for (const Run& r : in.runs) detailed += r.in.series.has_value();
  Builder b;
  b.doc.title = q.title.empty() ? "vibiso report" : q.title;
  b.doc.generated = "Generated " + q.created_utc + " by vibiso " + kVersion + " from " +
                    std::to_string(in.provenance.size()) + " input file(s).";
  {
    b.Heading("Overview");
    std::vector<std::string> items;
    for (const Run& r : in.runs)
      items.push_back("run " + r.name + ": " + r.in.file.path + " (replay, method " +
                      r.in.file.method + ", status " + r.in.status + ", attenuation " +
                      ShortNumber(Get(r.in.metrics, "attenuation_db"), 4) + " dB)");
    for (const auto& [name, m] : in.models)
      items.push_back("model " + name + ": " + m.file.path + " (method " + m.file.method + ")");
    for (const auto& [name, f] : in.designs)
      items.push_back("design " + name + ": " + f.file.path + " (method " + f.file.method + ")");
    if (q.table1) items.push_back("Table I of Hampton et al. 1992 (--table1)");
    b.List(items);
    if (replays > detailed) {
      b.Para("Per-run figures and tables are shown for the first " + std::to_string(detailed) +
             " of the " + std::to_string(replays) + " runs (--max-run-figures " +
             std::to_string(q.max_run_figures) +
             "); the attenuation table and the summary plot "
             "cover every run.");
    }
  }
  if (!in.runs.empty()) {
    b.Heading(in.runs.size() == 1 ? "Attenuation" : "Comparison of runs");
    Comparison(in.runs, b);
  }
  for (const Run& r : in.runs) {
    if (!r.in.series) continue;
    b.Heading("Run " + r.name);
    b.Para("File " + r.in.file.path + ": method " + r.in.file.method + ", plant " + r.in.plant +
           ", status " + r.in.status + ", " + std::to_string(r.in.samples) + " samples at " +
           ShortNumber(r.in.fs, 6) + " Hz (" +
           ShortNumber(static_cast<double>(r.in.samples) / r.in.fs, 4) + " s).");
    if (!r.in.controller.empty()) b.Code(r.in.controller);
    std::vector<std::string> notes;
    for (const std::string& n : r.in.notes) notes.push_back("note: " + n);
    b.List(notes);
    RunTables(r, b);
    RunFigures(r, q, b);
  }
  for (const auto& [name, m] : in.models) ModelSection(name, m, b);
  for (const auto& [name, f] : in.designs) FeedforwardSection(name, f, b);
  if (q.table1) Table1Section(b);
  ProvenanceSection(in.provenance, q, b);
  return {std::move(b.doc), std::move(b.figures), std::move(b.tables)};
}

}  // namespace vibiso
