// The report sections of model and feedforward files (docs/report.md), Table I of Hampton et al.
// 1992, and Hatonen et al. 2007's printed numbers (eq. 20, Table 1) beside vibiso's.
#include <Eigen/Eigenvalues>
#include <filesystem>

#include "vibiso/control/batch/adjoint_rc.h"
#include "vibiso/control/lq/lq_table1.h"
#include "vibiso/dsp/welch.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/naval_mount.h"
#include "vibiso/report/section_builder.h"

namespace vibiso::report_internal {

// ---------------------------------------------------------------------------------------------
// Model files.

// Channel pairs and outputs drawn per model: a 6 x 6 plant has 36 pairs, and the report shows
// the first few (the model file holds them all).
constexpr std::size_t kMaxFrfPairs = 4;
constexpr std::size_t kMaxFreeRunOutputs = 4;
constexpr std::size_t kMaxWhitenessOutputs = 6;
// Log-frequency buckets per decade of a drawn FRF (ThinLogX), as for the runs' PSDs.
constexpr int kFrfBucketsPerDecade = 40;
// The free-run panels of the summary show the start of the validation part, where the
// waveforms can be compared, with at most this many points per curve.
constexpr double kFreeRunZoomS = 2.0;
constexpr Eigen::Index kFreeRunPoints = 1000;

std::string PercentText(double v) { return std::isfinite(v) ? ShortNumber(v, 4) + " %" : "n/a"; }

std::string NameAt(const std::vector<std::string>& names, std::size_t i, const std::string& stem) {
  return i < names.size() ? names[i] : stem + std::to_string(i + 1);
}

// A point a log-log frequency plot can draw: f > 0 and a finite positive value.
bool AnyDrawableOnLogLog(const std::vector<double>& f, const std::vector<double>& v) {
  for (std::size_t k = 0; k < f.size() && k < v.size(); ++k)
    if (f[k] > 0 && std::isfinite(v[k]) && v[k] > 0) return true;
  return false;
}

bool AnyFiniteAbove0Hz(const std::vector<double>& f, const std::vector<double>& v) {
  for (std::size_t k = 0; k < f.size() && k < v.size(); ++k)
    if (f[k] > 0 && std::isfinite(v[k])) return true;
  return false;
}

// Magnitude of one channel pair: measured H1 behind the model's response.
void FrfFigures(const std::string& name, const ModelInput& in, const FrfEvidence& e, bool all,
                Builder& b) {
  std::vector<Figure> parts;
  std::vector<std::string> pairs;
  const std::size_t q = in.output_names.size(), m = in.input_names.size();
  const std::vector<double> f = Std(e.frequency_hz);
  std::size_t shown = 0, drawn = 0;
  for (std::size_t i = 0; i < q && shown < kMaxFrfPairs; ++i) {
    for (std::size_t j = 0; j < m && shown < kMaxFrfPairs; ++j, ++shown) {
      const Eigen::Index c = static_cast<Eigen::Index>(i * m + j);
      const std::string pair =
          NameAt(in.output_names, i, "y") + "<-" + NameAt(in.input_names, j, "u");
      const std::string unit = UnitOr1(i < in.output_units.size() ? in.output_units[i] : "") + "/" +
                               UnitOr1(j < in.input_units.size() ? in.input_units[j] : "");
      Figure fg;
      fg.name = name + "-frf-" + Slug(pair);
      fg.title = name + ": " + pair;
      fg.x = Axis("Frequency", "Hz", true);
      fg.y = Axis("|H|", unit, true);
      const std::vector<double> measured = Std(e.measured.col(c).cwiseAbs());
      if (!AnyDrawableOnLogLog(f, measured)) continue;
      // Thinned per log-frequency bucket as the report's PSDs (all = every bin, as stored).
      auto thin = [&](const std::vector<double>& v) {
        return all ? std::make_pair(f, v) : ThinLogX(f, v, kFrfBucketsPerDecade);
      };
      auto [fm, hm] = thin(measured);
      fg.series.push_back(Series(fm, hm, "measured H1", SeriesStyle::kLine, 5));
      for (std::size_t k = 0; k < e.model.size(); ++k) {
        const std::vector<double> model = Std(e.model[k].col(c).cwiseAbs());
        auto [fk, hk] = thin(model);
        if (AnyDrawableOnLogLog(f, model))
          fg.series.push_back(Series(fk, hk, e.model_names[k],
                                     k == 0 ? SeriesStyle::kLine : SeriesStyle::kDashedLine,
                                     static_cast<int>(k == 0 ? 1 : 2)));
      }
      fg.caption = "Frequency response " + pair +
                   ": the measured H1 estimate of the estimation part (evidence/frf, Welch, " +
                   std::to_string(e.segments) + " segments of " + std::to_string(e.segment_length) +
                   " samples) behind the identified model's response at the same frequencies; "
                   "where they part, read the coherence below.";
      pairs.push_back(pair);
      parts.push_back(std::move(fg));
      ++drawn;
    }
  }
  if (all) {
    for (Figure& fg : parts) b.Add(std::move(fg));
  } else if (!parts.empty()) {
    b.Add(GridOf(
        std::move(parts), pairs, name + "-frf", Or(in.file.method, name) + ": frequency responses",
        "Frequency responses of " + std::to_string(drawn) +
            " channel pairs (output<-input, one panel each): the measured H1 estimate "
            "of the estimation part (evidence/frf, Welch, " +
            std::to_string(e.segments) + " segments of " + std::to_string(e.segment_length) +
            " samples) behind the identified model's response at the same "
            "frequencies; where they part, read the coherence below."));
  }
  if (drawn == 0) {
    b.Para(
        "The measured H1 estimate (evidence/frf) is undefined at every frequency above 0 Hz "
        "for the channel pairs shown: the inputs are unexcited there or fully correlated "
        "(e.g. shifted copies of one PRBS), so the record cannot tell the inputs' effects "
        "apart and no frequency-response figure is drawn.");
    return;
  }
  Figure cf;
  cf.name = name + "-coherence";
  cf.title = name + ": coherence";
  cf.x = Axis("Frequency", "Hz", true);
  cf.y = Axis("Multiple coherence", "1");
  cf.y.min = 0.0;
  cf.y.max = 1.05;
  for (std::size_t i = 0; i < q && i < kMaxWhitenessOutputs; ++i) {
    const std::vector<double> g = Std(e.coherence.col(static_cast<Eigen::Index>(i)));
    if (AnyFiniteAbove0Hz(f, g))
      cf.series.push_back(
          Series(f, g, NameAt(in.output_names, i, "y"), SeriesStyle::kLine, static_cast<int>(i)));
  }
  if (cf.series.empty()) return;
  cf.legend_position = "bottom left";
  cf.caption =
      "Multiple coherence of each output with all inputs (evidence/frf/coherence): near 1 the "
      "measured H1 above is reliable; low coherence marks noise, nonlinearity or the periodic "
      "disturbances, where a gap between measurement and model is expected.";
  b.Add(std::move(cf));
}

void FreeRunFigures(const std::string& name, const ModelInput& in, const FreeRunEvidence& e,
                    bool all, Builder& b) {
  std::vector<Figure> parts;
  std::vector<std::string> outputs;
  std::string fits;
  for (Eigen::Index c = 0;
       c < e.measured.cols() && static_cast<std::size_t>(c) < kMaxFreeRunOutputs; ++c) {
    const std::size_t ci = static_cast<std::size_t>(c);
    const std::string output = NameAt(in.output_names, ci, "y");
    Figure fg;
    fg.name = name + "-free-run-" + Slug(output);
    fg.title = name + ": free run, " + output;
    fg.x = Axis("Time", "s");
    const std::string unit = UnitOr1(ci < in.output_units.size() ? in.output_units[ci] : "");
    fg.legend_position = "below";
    if (all) {
      // The whole part, as its min/max envelope.
      fg.y = Axis(output, unit);
      auto meas = DecimateMinMax(e.t_s, e.measured.col(c), kFreeRunPoints);
      fg.series.push_back(Series(meas.first, meas.second, "measured", SeriesStyle::kLine, 7));
      if (e.predicted.col(c).array().isFinite().any()) {
        auto pred = DecimateMinMax(e.t_s, e.predicted.col(c), kFreeRunPoints);
        fg.series.push_back(
            Series(pred.first, pred.second, "model, free run", SeriesStyle::kLine, 1));
      }
    } else {
      // One quantity on shared axes; the measured curve wide and light under the model's.
      fg.y = Axis("Output", unit);
      Eigen::Index len = 0;
      while (len < e.t_s.size() && e.t_s(len) - e.t_s(0) <= kFreeRunZoomS) ++len;
      len = std::max<Eigen::Index>(len, std::min<Eigen::Index>(2, e.t_s.size()));
      auto meas = DecimateMinMax(e.t_s.head(len), e.measured.col(c).head(len), kFreeRunPoints);
      FigureSeries ms = Series(meas.first, meas.second, "measured", SeriesStyle::kLine, 5);
      ms.width = 3.0;
      fg.series.push_back(std::move(ms));
      if (len >= 2) {
        fg.x.min = e.t_s(0);
        fg.x.max = e.t_s(len - 1);
      }
      const Eigen::VectorXd pc = e.predicted.col(c).head(len);
      if (pc.array().isFinite().any()) {
        auto pred = DecimateMinMax(e.t_s.head(len), pc, kFreeRunPoints);
        fg.series.push_back(
            Series(pred.first, pred.second, "model, free run", SeriesStyle::kLine, 1));
      }
    }
    const double fit = c < e.fit_pct.size() ? e.fit_pct(c) : kNaN;
    std::string caption = "Measured " + output +
                          " on the validation part and the model's free-run prediction "
                          "from the inputs alone (evidence/free_run): fit " +
                          PercentText(fit) + " (100 % = exact, 0 % = no better than the mean)";
    if (e.diverged_at >= 0)
      caption += "; the free run diverged at record sample " + std::to_string(e.diverged_at) +
                 " (t = " + ShortNumber(static_cast<double>(e.diverged_at) / in.fs, 6) + " s)";
    if (e.stride > 1) caption += "; one sample in " + std::to_string(e.stride) + " stored";
    fg.caption = caption + ".";
    fits += (fits.empty() ? "" : ", ") + output + " " + PercentText(fit);
    outputs.push_back(output);
    parts.push_back(std::move(fg));
  }
  if (all) {
    for (Figure& fg : parts) b.Add(std::move(fg));
    return;
  }
  if (parts.empty()) return;
  std::string caption =
      "Measured outputs (wide, light) and the model's free-run prediction "
      "from the inputs alone (evidence/free_run), one panel per output, over "
      "the first " +
      ShortNumber(kFreeRunZoomS, 3) +
      " s of the validation part; fit over the whole part (100 % = exact, "
      "0 % = no better than the mean): " +
      fits;
  if (e.diverged_at >= 0)
    caption += "; the free run diverged at record sample " + std::to_string(e.diverged_at) +
               " (t = " + ShortNumber(static_cast<double>(e.diverged_at) / in.fs, 6) + " s)";
  if (e.stride > 1) caption += "; one sample in " + std::to_string(e.stride) + " stored";
  b.Add(GridOf(std::move(parts), outputs, name + "-free-run",
               Or(in.file.method, name) + ": free run on the validation part", caption + "."));
}

void OrderSelectionItems(const std::string& name, const OrderSelection& sel, Builder& b) {
  Table t;
  t.name = name + "-orders";
  t.caption =
      "Fit against order (order_selection, --order auto), each fit the mean over outputs "
      "on the validation part: " +
      sel.criterion + ".";
  t.columns = {{"order", "", 0},         {"parameters", "", 0}, {"free-run fit", "%", 4},
               {"one-step fit", "%", 4}, {"AIC", "1", 6},       {"spectral radius", "1", 5},
               {"eligible", "", 0},      {"chosen", "", 0}};
  std::vector<double> order, free, one;
  for (const OrderCandidate& c : sel.candidates) {
    auto first = [](const Eigen::VectorXd& v) { return v.size() > 0 ? v.mean() : kNaN; };
    t.rows.push_back(
        {TableCell::Text(std::to_string(c.order)), TableCell::Text(std::to_string(c.parameters)),
         TableCell::Number(first(c.free_run_fit_pct)), TableCell::Number(first(c.one_step_fit_pct)),
         TableCell::Number(c.aic), TableCell::Number(c.spectral_radius),
         TableCell::Text(c.eligible ? "yes" : "no"), TableCell::Text(c.chosen ? "yes" : "")});
    order.push_back(c.order);
    free.push_back(first(c.free_run_fit_pct));
    one.push_back(first(c.one_step_fit_pct));
  }
  b.Add(std::move(t));
  const bool any_free =
      std::any_of(free.begin(), free.end(), [](double v) { return std::isfinite(v); });
  Figure f;
  f.name = name + "-order-fit";
  f.title = name + ": fit vs order";
  f.x = Axis(sel.what.empty() ? "Order" : sel.what, "1");
  f.y = Axis("Fit", "%");
  if (any_free)
    f.series.push_back(Series(order, free, "free-run fit", SeriesStyle::kLinePoints, 0));
  f.series.push_back(Series(order, one, "one-step fit", SeriesStyle::kDashedLine, 1));
  f.markers.push_back(Vertical(sel.chosen, "chosen " + std::to_string(sel.chosen)));
  // Room right of the largest order for the marker's label when the largest is chosen.
  const double last = order.empty() ? 1.0 : *std::max_element(order.begin(), order.end());
  f.x.min = 0.0;
  f.x.max = last + std::max(1.0, 0.2 * last);
  f.legend_position = "bottom right";
  f.caption =
      "Validation fit of every candidate order (order_selection); the dashed vertical "
      "line marks the order chosen by the " +
      std::string(sel.one_step_score ? "one-step" : "free-run") +
      " fit (diverged candidates have no free-run point).";
  if (std::any_of(one.begin(), one.end(), [](double v) { return std::isfinite(v); }) || any_free)
    b.Add(std::move(f));
}

void WhitenessFigure(const std::string& name, const ModelInput& in, const WhitenessEvidence& w,
                     Builder& b) {
  if (w.lag.size() == 0) return;
  Figure f;
  f.name = name + "-whiteness";
  f.title = name + ": residual whiteness";
  f.x = Axis("Lag", "samples");
  f.y = Axis("Residual autocorrelation", "1");
  const std::vector<double> lag = Std(w.lag);
  for (Eigen::Index c = 0;
       c < w.autocorrelation.cols() && static_cast<std::size_t>(c) < kMaxWhitenessOutputs; ++c)
    f.series.push_back(Series(lag, Std(w.autocorrelation.col(c)),
                              NameAt(in.output_names, static_cast<std::size_t>(c), "y"),
                              SeriesStyle::kLinePoints, static_cast<int>(c)));
  f.markers.push_back(Horizontal(w.band, "99 % band"));
  f.markers.push_back(Horizontal(-w.band, ""));
  f.legend_position = "below";
  f.caption =
      "Normalised autocorrelation r(tau) of the one-step residual on the validation part "
      "(evidence/whiteness): a white residual stays inside the 99 % band +-" +
      ShortNumber(w.band, 3) +
      " (dotted) at all but about one lag in a hundred; points outside show dynamics the "
      "model left in the residual.";
  b.Add(std::move(f));
}

// What a user needs to judge the model: FRF with coherence, free run, order table, whiteness.
void ModelEvidenceFigures(const std::string& name, const ModelInput& in, bool all, Builder& b) {
  if (in.evidence) {
    if (in.evidence->frf) FrfFigures(name, in, *in.evidence->frf, all, b);
    FreeRunFigures(name, in, in.evidence->free_run, all, b);
  }
  if (in.order_selection) OrderSelectionItems(name, *in.order_selection, b);
  if (in.evidence) WhitenessFigure(name, in, in.evidence->whiteness, b);
}

void ModelSection(const std::string& name, const ModelInput& in, bool all, Builder& b) {
  // The heading names the file, not its stem: the usual stem "model" made "Identified model
  // model".
  b.Heading("Identified model: " + std::filesystem::path(in.file.path).filename().string());
  std::string text = "File " + b.Path(in.file.path) + ": method " + Or(in.file.method, "?") + ", " +
                     std::to_string(in.output_names.size()) + " outputs, " +
                     std::to_string(in.input_names.size()) + " inputs, sampled at " +
                     ShortNumber(in.fs, 6) + " Hz";
  if (in.order > 0) text += ", order " + std::to_string(in.order);
  if (std::isfinite(in.damping_threshold))
    text += ", damping threshold " + ShortNumber(in.damping_threshold, 4);
  if (std::isfinite(in.suggested_threshold))
    text += " (largest-gap suggestion " + ShortNumber(in.suggested_threshold, 4) + ")";
  b.Para(text + ".");
  ModelEvidenceFigures(name, in, all, b);
  if (in.modes.empty()) {
    b.Para("This model has no mode list (method " + Or(in.file.method, "?") + ").");
    return;
  }
  const bool classified = std::isfinite(in.damping_threshold);
  Table t;
  t.name = name + "-modes";
  t.caption = classified ? "Modes of the identified ARX model, one per conjugate pair "
                           "(clearbox/modes): frequency, damping ratio, pole radius |z| of the "
                           "discrete-time pole, the mode magnitude |Omega_i| |Gamma_i| (the "
                           "size of its contribution, output units per input unit; "
                           "clearbox/modes/magnitude) and the class; modes damped less than "
                           "the threshold are disturbance modes."
                         : "Modes of the identified state-space model (eigenvalues of A), one "
                           "per conjugate pair, with the pole radius |z|.";
  t.columns = {{"mode", "", 0}, {"frequency", "Hz", 6}, {"damping ratio", "1", 4}, {"|z|", "1", 6}};
  if (classified) {
    t.columns.push_back({"mode magnitude |Omega||Gamma|", "", 4});
    t.columns.push_back({"class", "", 0});
  }
  for (std::size_t i = 0; i < in.modes.size(); ++i) {
    const ModeRow& r = in.modes[i];
    std::vector<TableCell> row = {
        TableCell::Text(std::to_string(i + 1)), TableCell::Number(r.frequency_hz),
        TableCell::Number(r.damping_ratio), TableCell::Number(r.magnitude)};
    if (classified) {
      row.push_back(TableCell::Number(r.residue));
      row.push_back(TableCell::Text(r.disturbance ? "disturbance" : "plant"));
    }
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
  b.Heading("Feedforward design: " + std::filesystem::path(in.file.path).filename().string());
  b.Para("File " + b.Path(in.file.path) + ": method " + Or(in.file.method, "?") + ", " +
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

void HatonenSection(const std::vector<ReportInputs::Design>& designs,
                    const std::vector<ReportInputs::Run>& runs, Builder& b) {
  // The least decay over the fitted repetitions that a direction must show to count as measured:
  // replayed against its own model on the naval-mount study (20 s, 119 fitted periods of 400
  // samples), the fit's error in the per-period contraction is up to 2.2e-5 (directions 1-2 at
  // 60 Hz, 1 at 180 Hz): 0.26 % over the record. Twice that is taken as resolved.
  constexpr double kResolvedDecay = 0.005;
  b.Heading("Hatonen et al. 2007: the paper's numbers beside vibiso's");
  // Section 4 of the paper: b = 0.2963 puts z_1 at 0 and z_5 at 0.5878 + 0.8090i. With eq. (20)
  // and g_n = -1/N that needs N = b lambda_1 = 180 and arg z_5 = 2 pi 60 / fs = 0.3 pi, fs =
  // 400 Hz (tests/control/batch/adjoint_rc_test.cc has the derivation).
  constexpr double kPaperB = 0.2963, kPaperSimB = 8e-5;
  constexpr int kImpliedN = 180;
  constexpr double kImpliedFs = 400.0;
  const double paper_order[] = {607.455, 56.669, 3.351, 0.600, 0.004, 0.098};
  Eigen::VectorXd table1(6);
  for (int i = 0; i < 6; ++i) table1(i) = paper_order[i];
  const AdjointEq20Poles z =
      AdjointClosedLoopPolesEq20(table1, kPaperB, kImpliedN, 2 * M_PI * 60.0 / kImpliedFs);
  const double lambda1 = table1.maxCoeff();
  Table t;
  t.name = "hatonen-eq20";
  t.caption =
      "Eq. (20), z_i = e^{j theta} (1 + b g_n lambda_i) with g_n = -1/N, at the paper's "
      "b = 0.2963 and Table 1 in the paper's order: the paper states neither N nor fs; "
      "N = b lambda_1 = 180 and fs = 400 Hz (theta = 2 pi 60 / fs = 0.3 pi) are the only "
      "values that give its z_1 and z_5. The last rows check that b against Proposition 1.";
  t.columns = {{"quantity", "", 0}, {"paper", "", 4}, {"vibiso", "", 5}};
  auto row = [&](const std::string& q, double paper, double ours) {
    t.rows.push_back({TableCell::Text(q), TableCell::Number(paper), TableCell::Number(ours)});
  };
  row("N implied by z_1 = 0 (samples)", kNaN, kPaperB * lambda1);
  row("Re z_1", 0.0, z.first_order(0).real());
  row("Im z_1", 0.0, z.first_order(0).imag());
  row("Re z_5 (lambda_5 = 0.004)", 0.5878, z.first_order(4).real());
  row("Im z_5", 0.8090, z.first_order(4).imag());
  row("|z_5|", 1.0, std::abs(z.first_order(4)));
  row("b lambda_1 (eq. 8 at 60 Hz needs < 2)", kNaN, kPaperB * lambda1);
  row("sufficient bound 1 / lambda_1 on b (at most)", kNaN, 1.0 / lambda1);
  row("exact |z_1| of a static plant, |1 - b lambda_1|^(1/N)", kNaN, z.exact_static_modulus(0));
  row("b lambda_1 at the paper's simulation gain b = 8e-5", kNaN, kPaperSimB * lambda1);
  b.Para("At b = 0.2963 the paper's own Proposition 1 fails: b lambda_1 = " +
         ShortNumber(kPaperB * lambda1, 4) + " against the limit 2 of eq. (8) at 60 Hz (b < " +
         ShortNumber(2.0 / lambda1, 3) +
         "; the sufficient bound is b < 1 / lambda_1 = " + ShortNumber(1.0 / lambda1, 3) +
         "). Eq. (20) is a first-order expansion in b lambda; "
         "for a static plant the exact pole at that b has modulus " +
         ShortNumber(z.exact_static_modulus(0), 4) +
         " (unstable), not 0. The simulation's b = 8e-5 (b lambda_1 = " +
         ShortNumber(kPaperSimB * lambda1, 3) + ") is inside the bound.");
  b.Add(std::move(t));

  // Table 1 beside the built-in naval-mount plant (fitted to it; sampled by ZOH at its 2400 Hz as
  // the studies simulate it) and, if there is one, the first adjoint design's eigenvalues at
  // 60 Hz (from its identified model's FIR). Each sorted descending and matched by rank to the
  // sorted Table 1, shown in the paper's order.
  const ReportInputs::Design* adj = nullptr;
  Eigen::Index k60 = -1;
  for (const auto& d : designs) {
    const auto& p = d.in.prediction;
    if (!p || p->plant_eigenvalues.size() == 0 || p->plant_eigenvalues.cols() != 6) continue;
    for (Eigen::Index k = 0; k < p->frequencies_hz.size(); ++k)
      if (std::fabs(p->frequencies_hz(k) - 60.0) < 1e-6) k60 = k;
    if (k60 >= 0) {
      adj = &d;
      break;
    }
  }
  auto sorted_desc = [](Eigen::VectorXd v) {
    std::sort(v.data(), v.data() + v.size(), std::greater<double>());
    return v;
  };
  const PlantModel nm = MakeNavalMount();
  const Eigen::MatrixXcd g = FrequencyResponse(DiscretizeZoh(nm.plant, 1.0 / nm.default_fs), 60.0);
  const Eigen::VectorXd plant_eig =
      sorted_desc(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(g * g.adjoint()).eigenvalues());
  Eigen::VectorXd design_eig;
  if (adj != nullptr)
    design_eig = sorted_desc(adj->in.prediction->plant_eigenvalues.row(k60).transpose());
  std::vector<int> rank(6);  // rank of each paper entry in the descending order
  for (int i = 0; i < 6; ++i) {
    rank[i] = 0;
    for (int j = 0; j < 6; ++j) rank[i] += paper_order[j] > paper_order[i] ? 1 : 0;
  }
  Table e;
  e.name = "hatonen-table1";
  e.caption =
      "Table 1 of the paper in its printed order (l_5 = 0.004 < l_6 = 0.098) beside the "
      "eigenvalues of G G* at 60 Hz of the built-in naval-mount plant (fitted to Table 1, ZOH at " +
      ShortNumber(nm.default_fs, 5) + " Hz)" +
      (adj != nullptr ? " and of design " + adj->name + " (its identified model's FIR)" : "") +
      ", each matched by size; relative differences from the paper.";
  e.columns = {{"paper index", "", 0},
               {"paper", "1", 4},
               {"naval-mount plant", "1", 4},
               {"difference", "1", 2}};
  if (adj != nullptr) {
    e.columns.push_back({adj->name, "1", 4});
    e.columns.push_back({"difference", "1", 2});
  }
  double worst_plant = 0.0, worst_design = 0.0;
  for (int i = 0; i < 6; ++i) {
    const double vp = plant_eig(rank[i]), rp = (vp - paper_order[i]) / paper_order[i];
    worst_plant = std::max(worst_plant, std::fabs(rp));
    std::vector<TableCell> r = {TableCell::Text("l_" + std::to_string(i + 1)),
                                TableCell::Number(paper_order[i]), TableCell::Number(vp),
                                TableCell::Number(rp)};
    if (adj != nullptr) {
      const double vd = design_eig(rank[i]), rd = (vd - paper_order[i]) / paper_order[i];
      worst_design = std::max(worst_design, std::fabs(rd));
      r.push_back(TableCell::Number(vd));
      r.push_back(TableCell::Number(rd));
    }
    e.rows.push_back(std::move(r));
  }
  b.Para(
      "The naval-mount plant's parameters were fitted to Table 1 (docs/plants.md): its "
      "eigenvalues differ from the paper's by at most " +
      ShortNumber(100 * worst_plant, 2) + " %" +
      (adj != nullptr ? "; the identified model's, as the design uses them, by at most " +
                            ShortNumber(100 * worst_design, 2) +
                            " % (identification error and the FIR's truncation to its taps)"
                      : "") +
      ".");
  b.Add(std::move(e));

  // Per adjoint run: predicted against measured periods to -20 dB per direction, and whether the
  // record resolves the direction's decay at all.
  for (const auto& r : runs) {
    if (r.in.file.method != "adjoint" || r.in.directions.empty()) continue;
    Table t;
    t.name = r.name + "-hatonen-directions";
    t.caption =
        "Run " + r.name + " (plant in the loop: " + Or(r.in.plant, "not recorded") +
        "): periods to -20 dB per direction, predicted (eq. 20 on the design's model) and measured "
        "(the fitted decay along the predicted direction). A direction is resolved when its "
        "predicted decay over the repetitions fitted is at least " +
        ShortNumber(100 * kResolvedDecay, 2) +
        " %: below that the fit's resolution (about 2e-5 per period on 119 periods of the "
        "naval-mount study, measured against the model itself) exceeds the decay.";
    t.columns = {{"frequency", "Hz", 6},
                 {"direction", "", 0},
                 {"lambda (model)", "1", 4},
                 {"predicted periods to 20 dB", "1", 4},
                 {"measured", "1", 4},
                 {"difference", "1", 2},
                 {"predicted decay over the record", "1", 2},
                 {"verdict", "", 0}};
    for (const DirectionInput& d : r.in.directions) {
      const double periods = std::max<double>(0.0, static_cast<double>(d.magnitude.rows()) - 1.0);
      for (Eigen::Index i = 0; i < d.predicted_contraction.size(); ++i) {
        auto at = [](const Eigen::VectorXd& v, Eigen::Index k) {
          return k < v.size() ? v(k) : kNaN;
        };
        const double pr = at(d.predicted_repetitions_to_20db, i);
        const double me = at(d.measured_repetitions_to_20db, i);
        const double decay = 1.0 - std::pow(d.predicted_contraction(i), periods);
        const bool resolved = decay >= kResolvedDecay && std::isfinite(me);
        t.rows.push_back({TableCell::Number(d.frequency_hz), TableCell::Text(std::to_string(i + 1)),
                          TableCell::Number(at(d.plant_eigenvalues, i)), TableCell::Number(pr),
                          TableCell::Number(me), TableCell::Number((me - pr) / pr),
                          TableCell::Number(decay),
                          TableCell::Text(resolved ? "resolved" : "below resolution")});
      }
    }
    b.Add(std::move(t));
  }
  b.Para(
      "On the true plant the slower resolved directions decay faster than predicted (direction "
      "4 at 60 Hz about a third faster): the prediction uses the identified model's G G*, the "
      "replay applies b G_model* to the true plant, and the model's directions are not the "
      "plant's, so each measured coordinate carries part of the faster directions' decay. "
      "Replayed against the model itself (--plant model) the same design decays as predicted "
      "in every resolved direction; docs/algorithms.md gives the figures.");
}

}  // namespace vibiso::report_internal
