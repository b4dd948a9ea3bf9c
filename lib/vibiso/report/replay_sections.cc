// The report sections of replay files (docs/report.md): the comparison of several runs, and
// each run's tables and figures.
#include <algorithm>
#include <array>

#include "vibiso/dsp/welch.h"
#include "vibiso/report/section_builder.h"

namespace vibiso::report_internal {

// ---------------------------------------------------------------------------------------------
// Several runs: the comparison table and the summary plot.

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

// How a run is named in figure titles: by its method, which says what was run; the file stem only
// when the file names no method.
std::string RunLabel(const Run& run) {
  return run.in.file.method.empty() ? run.name : run.in.file.method;
}

std::string ActuatorUnit(const std::vector<Run>& runs) {
  std::set<std::string> units;
  for (const Run& r : runs)
    for (const std::string& u : r.in.actuator_units) units.insert(u);
  if (units.empty()) return "";
  return units.size() == 1 ? UnitOr1(*units.begin()) : "mixed units";
}

// "46.9-1000" for a run whose broadband figures are over a band, "" for the whole record (or a
// file written before bands existed).
std::string BandText(const json& m) {
  if (!m.contains("band") || !m["band"].is_object()) return "";
  const double lo = m["band"].value("lo_hz", 0.0), hi = m["band"].value("hi_hz", 0.0);
  // "fs_hz" in replay files written before the key was made the HDF5 attribute's name.
  const double nyquist = 0.5 * m.value("sample_rate_hz", m.value("fs_hz", 0.0));
  if (!(lo > 0.0) && !(hi > 0.0 && hi < nyquist)) return "";
  return ShortNumber(lo, 3) + "-" + ShortNumber(hi, 4);
}

void Comparison(const std::vector<Run>& runs, const std::string& study_title, Builder& b) {
  const std::vector<std::string> tones = ToneFrequencies(runs);
  const std::string au = ActuatorUnit(runs);
  Table t;
  t.name = "attenuation";
  t.caption = runs.size() == 1
                  ? "Attenuation over the steady window (metrics of the replay file)."
                  : "Side-by-side attenuation of the " + std::to_string(runs.size()) +
                        " runs over each run's steady window (metrics of the replay files).";
  // Recorded logs report their broadband figures over a band (replay/metrics.h): say which.
  const bool banded = std::any_of(runs.begin(), runs.end(),
                                  [](const Run& r) { return !BandText(r.in.metrics).empty(); });
  if (banded) {
    t.caption +=
        " Broadband figures of a run with a band are over that band (recorded logs: "
        "above DC, drift and the identified model's error on the excitation).";
  }
  // Largest per-channel figures on both sides (metrics actuator_rms and actuator_peak are the
  // largest over the actuators of each one's RMS and peak), so the two compare: RMS <= peak.
  t.caption +=
      " Actuator RMS (over the whole record) and peak are each the largest over the "
      "actuators, per channel; the saturated fraction is the mean over the actuators.";
  // The file and status go to the CSV only (the overview names the files; the statuses are
  // the note under the table); the method is left out of TeX, where the run names it.
  t.columns = {{"run", "", 0},    {"file", "", 0},          {"method", "", 0},
               {"status", "", 0}, {"attenuation", "dB", 3}, {"residual over noise", "dB", 3}};
  t.columns[1].csv_only = true;
  t.columns[2].tex = false;
  t.columns[3].csv_only = true;
  if (banded) t.columns.push_back({"band", "Hz", 0});
  for (const std::string& f : tones) t.columns.push_back({"tone " + f + " Hz reduction", "dB", 3});
  t.columns.push_back({"convergence", "s", 3});
  t.columns.push_back({"largest actuator RMS", au, 3});
  t.columns.push_back({"largest actuator peak", au, 3});
  t.columns.push_back({"saturated fraction", "1", 3});
  std::vector<std::string> not_ok;
  for (const Run& r : runs)
    if (r.in.status != "ok") not_ok.push_back(r.name + " " + Or(r.in.status, "unknown"));
  if (not_ok.empty()) {
    t.notes.push_back(runs.size() == 1 ? "Status: ok (the loop ran to the end of the record)."
                                       : "Status: every run ok (each loop ran to the end of "
                                         "its record).");
  } else {
    std::string text = "Status other than ok: ";
    for (std::size_t i = 0; i < not_ok.size(); ++i) text += (i ? "; " : "") + not_ok[i];
    t.notes.push_back(text + " (see the run's section).");
  }
  for (const Run& r : runs) {
    const json& m = r.in.metrics;
    std::vector<TableCell> row = {TableCell::Text(r.name),
                                  TableCell::Text(b.Path(r.in.file.path)),
                                  TableCell::Text(r.in.file.method),
                                  TableCell::Text(r.in.status),
                                  TableCell::Number(Get(m, "attenuation_db")),
                                  TableCell::Number(Get(m, "residual_over_noise_db"))};
    if (banded) {
      const std::string band = BandText(m);
      row.push_back(TableCell::Text(band.empty() ? "whole record" : band));
    }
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
  // The study's short name (its title up to a colon) fits a column-wide heading.
  const std::string study = study_title.substr(0, study_title.find(':'));
  f.title = study.empty() || study.size() > 32 ? std::string("Attenuation per run")
                                               : study + ": attenuation per run";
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
    // Runs by method when that tells them apart, else by file stem.
    std::set<std::string> methods;
    for (const Run& r : runs) methods.insert(RunLabel(r));
    const bool by_method = methods.size() == runs.size();
    for (std::size_t i = 0; i < runs.size(); ++i)
      f.x.tics.push_back(
          {static_cast<double>(i + 1), by_method ? RunLabel(runs[i]) : runs[i].name});
    f.x.rotate_tics = runs.size() > 4;
  }
  f.markers.push_back(Horizontal(0.0, ""));
  // Bars start at 0 and the line reductions sit above them: a key inside would cover either.
  f.legend_position = "below";
  f.caption =
      "Overall attenuation over the steady window (bars) and the line reduction of the "
      "first tones (points) of every run, in the order of the attenuation table; "
      "metrics attenuation_db and tones[].tone_reduction_db of each replay file.";
  b.Add(std::move(f));
}

// ---------------------------------------------------------------------------------------------
// One run in detail.

// Log-frequency buckets per decade of a PSD curve (ThinLogX): 40 keep a 1 Hz-bin tone line's
// peak (each bucket keeps its maximum) while cutting the 1000-bin curves of a 2 kHz run to
// under 200 points, which is what a panel 1.5 in wide resolves.
constexpr int kPsdBucketsPerDecade = 40;

// The end of the zoomed time panel: past the convergence time (twice it, and a tenth of a
// second more so a fast convergence still shows some steady state), else the start of the
// steady window, else a tenth of the record; never past the record.
double ZoomEnd(double convergence_s, double steady_start_s, double duration_s) {
  double end = std::isfinite(convergence_s) && convergence_s > 0 ? 2.0 * convergence_s + 0.1
               : steady_start_s > 0                              ? 1.2 * steady_start_s
                                                                 : 0.1 * duration_s;
  return std::clamp(end, std::min(duration_s, 0.05), duration_s);
}

// "120 Hz", "120 Hz, 240 Hz" or "none" from the tone markers.
std::string ToneList(const std::vector<MarkerLine>& tones) {
  std::string out;
  for (const MarkerLine& t : tones) out += (out.empty() ? "" : ", ") + t.label;
  return out.empty() ? "none" : out;
}

// Two panels of one signal pair over time: the first `zoom_end_s` seconds with every sample
// (decimated only past max_points), and the whole record as its min/max envelope.
std::vector<FigurePanel> TimePanels(const Eigen::Ref<const Eigen::VectorXd>& a,
                                    const Eigen::Ref<const Eigen::VectorXd>& b, double fs,
                                    double zoom_end_s, int max_points, const FigureAxis& y,
                                    const std::array<std::string, 2>& labels,
                                    const std::array<int, 2>& colors,
                                    const std::array<double, 2>& widths) {
  const Eigen::Index n = a.size();
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / fs);
  const Eigen::Index nz =
      std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::ceil(zoom_end_s * fs)) + 1, 2, n);
  std::vector<FigurePanel> out;
  for (int which = 0; which < 2; ++which) {
    const Eigen::Index len = which == 0 ? nz : n;
    FigurePanel p;
    p.title = which == 0 ? "first " + ShortNumber(zoom_end_s, 3) + " s" : "whole record";
    p.x = Axis("Time", "s");
    p.y = y;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Ref<const Eigen::VectorXd>& v = k == 0 ? a : b;
      auto d = DecimateMinMax(t.head(len), v.head(len), max_points);
      FigureSeries ser =
          Series(std::move(d.first), std::move(d.second), labels[k], SeriesStyle::kLine, colors[k]);
      ser.width = widths[k];
      p.series.push_back(std::move(ser));
    }
    if (which == 0) {
      p.x.min = 0.0;
      p.x.max = t(len - 1);
    }
    out.push_back(std::move(p));
  }
  return out;
}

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

  const bool all = q.figure_set == FigureSet::kAll;
  const std::string who = RunLabel(run);

  // PSD before / after over the steady window: one panel per sensor (small multiples sharing
  // both axes, so levels compare across sensors), on a log frequency axis from the first bin
  // to Nyquist with the tone lines marked. Curves are thinned per log-frequency bucket.
  const json& sw = Sub(m, "steady_window");
  double t0 = Get(sw, "start_s"), t1 = Get(sw, "end_s");
  if (!std::isfinite(t0)) t0 = 0.0;
  if (!std::isfinite(t1)) t1 = static_cast<double>(n) / fs;
  const Eigen::Index k0 = SampleAt(t0, fs, n), k1 = std::max(k0, SampleAt(t1, fs, n));
  const Eigen::Index shown = std::min<Eigen::Index>(qn, q.max_psd_sensors);
  if (k1 - k0 >= 16 && shown > 0) {
    Figure fig;
    fig.name = Slug(run.name + "-psd");
    fig.title = who + ": PSD per sensor";
    fig.columns = shown > 1 ? 2 : 1;
    fig.shared_axes = true;
    std::set<std::string> units;
    for (Eigen::Index i = 0; i < shown; ++i) {
      auto [f, before] = Psd(s.uncontrolled.block(k0, i, k1 - k0, 1), fs);
      auto after = Psd(s.y.block(k0, i, k1 - k0, 1), fs).second;
      if (!AnyPositive(before) && !AnyPositive(after)) continue;
      FigurePanel panel;
      panel.title = sensor_name(i);
      panel.x = Axis("Frequency", "Hz", true);
      panel.x.max = fs / 2;
      panel.x.min = f.size() > 1 ? f[1] : fs / 2 / 100;  // the first bin above 0 Hz
      panel.y = Axis("PSD", UnitOr1(sensor_unit(i)) + "^2/Hz", true);
      units.insert(panel.y.unit);
      auto thin_before = ThinLogX(f, before, kPsdBucketsPerDecade);
      auto thin_after = ThinLogX(f, after, kPsdBucketsPerDecade);
      if (AnyPositive(thin_before.second))
        panel.series.push_back(Series(std::move(thin_before.first), std::move(thin_before.second),
                                      "uncontrolled", SeriesStyle::kLine, 1));
      if (AnyPositive(thin_after.second))
        panel.series.push_back(Series(std::move(thin_after.first), std::move(thin_after.second),
                                      "controlled", SeriesStyle::kLine, 0));
      panel.markers = tone_lines;
      fig.panels.push_back(std::move(panel));
    }
    for (const FigurePanel& p : fig.panels)
      if (p.title.size() > kHalfColumnTitleChars) fig.columns = 1;
    // Sensors of different units cannot share a level axis: one column, each its own.
    if (units.size() > 1) {
      fig.shared_axes = false;
      fig.columns = 1;
    }
    fig.caption = "Power spectral density of " +
                  (fig.panels.size() == 1 ? "sensor " + fig.panels[0].title
                                          : std::to_string(fig.panels.size()) + " sensors") +
                  " before (uncontrolled) and after control over the steady window " +
                  ShortNumber(t0, 4) + " to " + ShortNumber(t1, 4) +
                  " s (Welch, Hann, 50 % overlap), one panel per sensor on common axes; dashed "
                  "lines mark the disturbance tones of the metrics (" +
                  ToneList(tone_lines) + ").";
    if (!fig.panels.empty()) b.Add(std::move(fig));
  }
  if (qn > shown) {
    b.Para("PSD panels are drawn for the first " + std::to_string(shown) + " of " +
           std::to_string(qn) + " sensors (--max-psd-sensors); the tables cover all of them.");
  }

  // Time history of the sensor with the largest uncontrolled RMS: zoomed on the convergence
  // (where the waveform can be read), above the whole record as its min/max envelope.
  const double tc = Get(m, "convergence_time_s");
  const double duration = static_cast<double>(n - 1) / fs;
  const double zoom_end = ZoomEnd(tc, t0, duration);
  if (qn > 0 && n >= 2) {
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < qn; ++i)
      if (s.uncontrolled.col(i).squaredNorm() > s.uncontrolled.col(best).squaredNorm()) best = i;
    const std::string unit = UnitOr1(sensor_unit(best));
    Figure fig;
    fig.name = Slug(run.name + "-time");
    fig.title = who + ": " + sensor_name(best);
    fig.panels = TimePanels(s.uncontrolled.col(best), s.y.col(best), fs, zoom_end, q.max_points,
                            Axis(sensor_name(best), unit), {"uncontrolled", "controlled"}, {1, 0},
                            {0.0, 0.0});
    for (FigurePanel& p : fig.panels) {
      if (std::isfinite(tc)) p.markers.push_back(Vertical(tc, "converged"));
      p.markers.push_back(Vertical(t0, "steady"));
    }
    fig.caption = "Time history of sensor " + sensor_name(best) +
                  " (the largest uncontrolled RMS), uncontrolled and controlled: the first " +
                  ShortNumber(zoom_end, 3) + " s, where control converges" +
                  (std::isfinite(tc) ? " (at " + ShortNumber(tc, 3) + " s)" : "") +
                  ", above the whole " + ShortNumber(duration, 3) +
                  " s record drawn as its min/max envelope (at most " +
                  std::to_string(q.max_points) +
                  " points per curve); the steady window starts at " + ShortNumber(t0, 4) + " s.";
    b.Add(std::move(fig));
  }

  // The overall RMS envelope: convergence of the error norm over time.
  if (all && in.envelope_time_s.size() > 0) {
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
    Figure fig;
    fig.name = Slug(run.name + "-actuator");
    fig.title = who + ": actuator " + an;
    // The applied signal wide and light underneath, the command thin on top: where no limit
    // acts they coincide and both stay visible.
    fig.panels =
        TimePanels(s.u.col(best), s.u_command.col(best), fs, zoom_end, q.max_points, Axis(an, au),
                   {"applied (u)", "commanded (u_command)"}, {5, 0}, {3.0, 0.0});
    // 0 = the replay applied no limit.
    const double limit =
        best < in.saturation.size() && in.saturation(best) > 0 ? in.saturation(best) : kNaN;
    const double peak = s.u_command.col(best).cwiseAbs().maxCoeff();
    // The limit lines are drawn when the commands come within a factor 10 of them; otherwise
    // they would flatten the curves to a line.
    if (std::isfinite(limit) && limit > 0 && peak >= 0.1 * limit) {
      for (FigurePanel& p : fig.panels) {
        p.markers.push_back(Horizontal(limit, "limit +" + ShortNumber(limit, 4) + " " + au));
        p.markers.push_back(Horizontal(-limit, "limit -" + ShortNumber(limit, 4) + " " + au));
      }
    }
    const json& act = Sub(Sub(m, "actuators"), an.c_str());
    fig.caption = "Actuator " + an +
                  " (the largest commanded peak): as commanded (thin) and as applied after "
                  "the actuator limits (wide, light), the first " +
                  ShortNumber(zoom_end, 3) + " s above the whole record; saturated fraction " +
                  ShortNumber(Get(act, "saturated_fraction"), 3) +
                  (std::isfinite(limit)
                       ? ", limit +-" + ShortNumber(limit, 4) + " " + au +
                             (peak < 0.1 * limit
                                  ? " (peak " + ShortNumber(peak, 3) + ", far below: not drawn)"
                                  : "")
                       : ", no limit known") +
                  ".";
    if (all) b.Add(std::move(fig));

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

}  // namespace vibiso::report_internal
