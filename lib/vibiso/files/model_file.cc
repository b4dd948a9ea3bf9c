#include "vibiso/files/model_file.h"

#include <cmath>
#include <complex>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/isolated_read.h"
#include "vibiso/files/model_groups.h"

namespace vibiso {
namespace {

void WriteValidation(const h5::Location& where, const std::string& name, const Validation& v) {
  h5::Group g = where.CreateGroup(name);
  g.WriteVector("one_step_fit_pct", v.one_step_fit_pct);
  g.WriteVector("free_run_fit_pct", v.free_run_fit_pct);
  g.WriteVector("whiteness_max_abs", v.whiteness.max_abs);
  g.WriteVector("whiteness_outside", v.whiteness.outside.cast<double>());
  g.SetString("one_step", v.one_step_note);
  g.SetString("free_run", v.free_run_note);
  g.SetInt("first_sample", v.first_sample);
  g.SetInt("free_run_diverged_at", v.free_run_diverged_at);
  g.SetInt("one_step_diverged_at", v.one_step_diverged_at);
  g.SetInt("whiteness_lags", v.whiteness.lags);
  g.SetDouble("whiteness_band", v.whiteness.band);
  g.SetString("description",
              "fit % = 100 (1 - |y - yhat| / |y - mean y|) per output over samples first_sample.."
              "N-1; whiteness: lags of the one-step residual autocorrelation outside "
              "+-whiteness_band; free_run_diverged_at / one_step_diverged_at: the sample where "
              "that prediction diverged (-1: it did not; its fits are then NaN)");
}

Eigen::MatrixXd RowsOf(const std::vector<ToneEstimate>& tones, Eigen::VectorXd ToneEstimate::*field,
                       Eigen::Index q) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(tones.size()), q);
  for (size_t t = 0; t < tones.size(); ++t) m.row(static_cast<Eigen::Index>(t)) = tones[t].*field;
  return m;
}

void WriteClearBox(const h5::File& f, const IdentifyResult& r) {
  const ClearBoxResult& cb = *r.clearbox;
  h5::Group g = f.CreateGroup("clearbox");
  g.SetString("description",
              "clear-box identification (Agrawal & Chen 2004, sec. 3.2): disturbance-corrupted "
              "ARX, its modes, the disturbance-free ARX and the disturbance effect eta");
  g.SetInt("order", cb.corrupted.model.order());
  g.SetInt("order_eq10", cb.order_from_eq10);
  g.SetString("solver", ToString(cb.corrupted.solver_used));
  g.SetDouble("condition", cb.corrupted.condition);
  g.SetDouble("damping_threshold", cb.modes.threshold_used);
  g.SetDouble("suggested_threshold", cb.modes.suggested_threshold);
  g.SetInt("removed_eigenvalues", cb.disturbance_free.removed_modes);
  WriteArxGroup(
      g, "corrupted", cb.corrupted.model,
      "disturbance-corrupted ARX, eq. (9): y(k) = sum alpha_i y(k-i) + sum beta_i u(k-i); "
      "alpha = [alpha_1 ... alpha_p] (q x pq), beta = [beta_1 ... beta_p] (q x pm)");
  g.OpenGroup("corrupted").WriteVector("residual_rms", cb.corrupted.residual_rms);
  WriteArxGroup(g, "disturbance_free", cb.disturbance_free.model,
                "disturbance-free ARX, eq. (15): alpha_bar, beta_bar with the disturbance modes "
                "removed; same layout as corrupted");
  h5::Group dfree = g.OpenGroup("disturbance_free");
  dfree.SetDouble("fit_residual", cb.disturbance_free.fit_residual);
  h5::WriteStateSpace(dfree, "reduced", cb.disturbance_free.reduced,
                      "disturbance-free model in real modal form (disturbance modes removed)");

  h5::Group modes = g.CreateGroup("modes");
  const auto& ms = cb.modes.modes;
  const Eigen::Index n = static_cast<Eigen::Index>(ms.size());
  Eigen::VectorXd fr(n), zeta(n), mag(n), dist(n), zr(n), zi(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Mode& m = ms[static_cast<size_t>(i)];
    fr(i) = m.frequency_hz;
    zeta(i) = m.damping_ratio;
    mag(i) = m.magnitude;
    dist(i) = m.disturbance ? 1.0 : 0.0;
    zr(i) = m.z.real();
    zi(i) = m.z.imag();
  }
  modes.WriteVector("frequency_hz", fr);
  modes.WriteVector("damping_ratio", zeta);
  modes.WriteVector("magnitude", mag);
  modes.WriteVector("disturbance", dist);
  modes.WriteVector("z_real", zr);
  modes.WriteVector("z_imag", zi);
  modes.SetString("description",
                  "every eigenvalue z of the canonical A_p (both members of a complex pair), "
                  "sorted by frequency: frequency_hz = |ln z| fs / 2 pi (Hz), damping_ratio = "
                  "-Re(ln z) / |ln z|, magnitude = |Omega_i| |Gamma_i| (output per input unit), "
                  "disturbance = 1 when damping_ratio < damping_threshold");

  h5::MatrixLayout series;
  series.chunked = true;
  series.chunk_rows = 8192;
  h5::Dataset eta = g.WriteMatrix("eta", cb.eta.data, series);
  h5::SetSeriesAttributes(
      eta, cb.eta.names, cb.eta.units, cb.eta.fs,
      "disturbance effect eta(k), eq. (16); row j is log sample first_sample + j");
  eta.SetInt("first_sample", cb.eta_first_sample);

  if (cb.tones) {
    const ToneFitResult& t = *cb.tones;
    const Eigen::Index nt = static_cast<Eigen::Index>(t.tones.size());
    const Eigen::Index q = static_cast<Eigen::Index>(r.output_names.size());
    h5::Group tg = g.CreateGroup("tones");
    Eigen::VectorXd f(nt), fse(nt), start(nt), conv(nt);
    Eigen::MatrixXd samp(nt, q), sph(nt, q);
    for (Eigen::Index i = 0; i < nt; ++i) {
      const ToneEstimate& e = t.tones[static_cast<size_t>(i)];
      f(i) = e.frequency_hz;
      fse(i) = e.frequency_se_hz;
      start(i) = e.start_hz;
      conv(i) = e.converged ? 1.0 : 0.0;
      samp.row(i) = cb.sensor_tones[static_cast<size_t>(i)].amplitude.transpose();
      sph.row(i) = cb.sensor_tones[static_cast<size_t>(i)].phase_rad.transpose();
    }
    tg.WriteVector("frequency_hz", f);
    tg.WriteVector("frequency_se_hz", fse);
    tg.WriteVector("start_hz", start);
    tg.WriteVector("converged", conv);
    tg.WriteMatrix("eta_amplitude", RowsOf(t.tones, &ToneEstimate::amplitude, q));
    tg.WriteMatrix("eta_amplitude_se", RowsOf(t.tones, &ToneEstimate::amplitude_se, q));
    tg.WriteMatrix("eta_phase_rad", RowsOf(t.tones, &ToneEstimate::phase_rad, q));
    tg.WriteMatrix("eta_phase_se_rad", RowsOf(t.tones, &ToneEstimate::phase_se_rad, q));
    tg.WriteMatrix("sensor_amplitude", samp);
    tg.WriteMatrix("sensor_phase_rad", sph);
    tg.WriteVector("eta_bias", t.bias);
    tg.WriteVector("eta_bias_se", t.bias_se);
    tg.WriteVector("eta_residual_rms", t.residual_rms);
    tg.SetStrings("channel_names", r.output_names);
    tg.SetStrings("units", r.output_units);
    tg.SetInt("iterations", t.iterations);
    tg.SetString("termination", t.termination);
    tg.SetString("description",
                 "tones fitted to eta (Ceres): eta_c(k) = b_c + sum_t A_tc cos(2 pi f_t k / fs + "
                 "phi_tc), rows = tones, columns = outputs; eta_* phases at eta row 0, sensor_* "
                 "(the tone referred to the sensors, Abar(e^iw)^-1 eta) at log sample 0");
  }
  WriteValidation(g, "validation", cb.validation);
}

// The members /okid and /n4sid share (docs/hdf5-schema.md), so one reader serves both: the
// order and how it was chosen, the model, the predictor gain and the singular values.
void WriteStateSpaceMembers(const h5::Group& g, int order, const std::string& rule,
                            const StateSpace& model, const std::string& method,
                            const Eigen::MatrixXd& gain, const Eigen::VectorXd& singular_values) {
  g.SetInt("order", order);
  g.SetString("order_rule", rule);
  h5::WriteStateSpace(g, "model", model, "identified discrete state space (" + method + ")");
  g.WriteMatrix("observer_gain", gain);
  g.WriteVector("singular_values", singular_values);
}

void WriteOkid(const h5::File& f, const IdentifyResult& r) {
  const OkidResult& o = r.okid->okid;
  h5::Group g = f.CreateGroup("okid");
  g.SetString("description",
              "OKID/ERA: x(k+1) = A x + B u + K (y - C x - D u) is the identified observer");
  WriteStateSpaceMembers(g, o.order, o.order_rule, o.model, "ERA", o.observer_gain,
                         o.singular_values);
  g.SetInt("observer_order", o.observer_order);
  g.SetDouble("condition", o.condition);
  const Eigen::Index q = o.model.outputs(), m = o.model.inputs();
  g.WriteMatrix("markov", SideBySide(o.markov, q, m));
  g.WriteMatrix("gain_markov", SideBySide(o.gain_markov, q, q));
  g.WriteMatrix("observer_markov", SideBySide(o.observer_markov, q, m + q));
  g.WriteVector("residual_rms", o.residual_rms);
  WriteValidation(g, "validation", r.okid->validation);
}

// The same state-space members as /okid (model, observer_gain, singular_values), so a reader
// of the okid model reads this one too.
void WriteSubspace(const h5::File& f, const IdentifyResult& r) {
  const SubspaceResult& o = r.subspace->subspace;
  h5::Group g = f.CreateGroup("n4sid");
  g.SetString("description",
              "subspace identification (PO-MOESP A, C; output-error B, D): x(k+1) = A x + B u + "
              "K (y - C x - D u) is the Kalman predictor");
  WriteStateSpaceMembers(g, o.order, o.order_rule, o.model, "n4sid", o.observer_gain,
                         o.singular_values);
  g.SetInt("block_rows", o.block_rows);
  g.SetString("gain_method", o.gain_method);
  g.SetDouble("input_condition", o.input_condition);
  g.SetDouble("regressor_condition", o.regressor_condition);
  g.WriteMatrix("noise_covariance", o.noise_covariance);
  WriteValidation(g, "validation", r.subspace->validation);
}

void WriteFrf(const h5::File& f, const IdentifyResult& r) {
  const FrfEstimate& e = r.frf->frf;
  const FirModel& fir = r.frf->fir;
  const Eigen::Index nf = e.frequency_hz.size(), q = e.outputs(), m = e.inputs();
  h5::Group g = f.CreateGroup("frf");
  g.SetString("description",
              "H1 frequency response y(f) = H(f) u(f) by Welch averaging, with multiple "
              "coherence; columns i m + j = output i from input j");
  Eigen::MatrixXd re(nf, q * m), im(nf, q * m);
  for (Eigen::Index k = 0; k < nf; ++k) {
    for (Eigen::Index i = 0; i < q; ++i) {
      for (Eigen::Index j = 0; j < m; ++j) {
        re(k, i * m + j) = e.response[static_cast<size_t>(k)](i, j).real();
        im(k, i * m + j) = e.response[static_cast<size_t>(k)](i, j).imag();
      }
    }
  }
  const auto pairs = PairNames(r.output_names, r.input_names);
  std::vector<std::string> pair_units;
  for (const auto& ou : r.output_units) {
    for (const auto& iu : r.input_units) pair_units.push_back(ou + "/" + iu);
  }
  g.WriteVector("frequency_hz", e.frequency_hz);
  h5::SetSeriesAttributes(g.WriteMatrix("response_real", re), pairs, pair_units, 0, "Re H(f)");
  h5::SetSeriesAttributes(g.WriteMatrix("response_imag", im), pairs, pair_units, 0, "Im H(f)");
  h5::SetSeriesAttributes(g.WriteMatrix("coherence", e.coherence), r.output_names,
                          std::vector<std::string>(r.output_names.size(), "1"), 0,
                          "multiple coherence of each output with all inputs, [0, 1]");
  g.WriteVector("input_rcond", e.input_rcond);
  g.SetInt("segment_length", e.segment_length);
  g.SetInt("segments", e.segments);
  g.SetString("window", ToString(r.options.welch.window));
  g.SetDouble("overlap", r.options.welch.overlap);
  g.SetInt("remove_mean", r.options.welch.remove_mean ? 1 : 0);

  WriteFirGroup(f, "fir", fir, pairs, pair_units,
                "FIR model y(k) = sum_j G_j u(k - j): taps row j = G_j flattened output-major");
  h5::Group fg = f.OpenGroup("fir");
  WriteValidation(fg, "validation", r.frf->validation);
}

// /preprocessing: the trend removed before identification, per channel, so a later stage can
// remove the same from the raw log.
void WritePreprocessing(const h5::File& f, const IdentifyResult& r) {
  const IdentifyPreprocessing& pre = r.preprocessing;
  h5::Group g = f.CreateGroup("preprocessing");
  g.SetString("description",
              "removed from the whole record before identification: x - offset - slope_per_s t "
              "(t = sample / sample_rate_hz, s), fitted on the estimation part; then, when "
              "highpass_hz > 0, a zero-phase 2nd-order Butterworth high-pass run forward and "
              "backward; then, when removed_tone_frequency_hz is present, those disturbance "
              "tones, fitted on the estimation part (not removed again by later stages)");
  g.SetString("detrend", ToString(pre.detrend));
  g.SetDouble("highpass_hz", pre.highpass_hz);
  g.SetInt("estimate_first_sample", pre.estimate_first);
  g.SetInt("estimate_samples", pre.estimate_count);
  g.SetInt("validate_first_sample", pre.validate_first);
  g.SetInt("validate_samples", pre.validate_count);
  auto write = [&g](const std::string& name, const Eigen::VectorXd& v,
                    const std::vector<std::string>& units, const std::string& suffix) {
    std::vector<std::string> u = units;
    for (auto& x : u) x += suffix;
    g.WriteVector(name, v).SetStrings("units", u);
  };
  write("u_offset", pre.u_trend.offset, r.input_units, "");
  write("u_slope_per_s", pre.u_trend.slope_per_s, r.input_units, "/s");
  write("y_offset", pre.y_trend.offset, r.output_units, "");
  write("y_slope_per_s", pre.y_trend.slope_per_s, r.output_units, "/s");
  // --disturbance-frequencies: the tones removed after that (not removed again by later stages:
  // they are the disturbance a controller is to cancel).
  if (!pre.y_tones.frequencies_hz.empty()) {
    const Eigen::Map<const Eigen::VectorXd> f(
        pre.y_tones.frequencies_hz.data(),
        static_cast<Eigen::Index>(pre.y_tones.frequencies_hz.size()));
    g.WriteVector("removed_tone_frequency_hz", f).SetString("units", "Hz");
    auto tones = [&g](const std::string& prefix, const KnownTones& t,
                      const std::vector<std::string>& units) {
      g.WriteMatrix(prefix + "_removed_tone_amplitude", t.phasors.cwiseAbs())
          .SetStrings("units", units);
      g.WriteMatrix(prefix + "_removed_tone_phase_rad", t.phasors.cwiseArg());
    };
    tones("u", pre.u_tones, r.input_units);
    tones("y", pre.y_tones, r.output_units);
  }
}

// /order_selection: the fit-vs-order table of --order auto, one entry per candidate order.
void WriteOrderSelection(const h5::File& f, const OrderSelection& sel) {
  h5::Group g = f.CreateGroup("order_selection");
  g.SetString("description", "--order auto: " + sel.criterion);
  g.SetString("what", sel.what);
  g.SetString("score", sel.one_step_score ? "one-step" : "free-run");
  g.SetInt("chosen", sel.chosen);
  const Eigen::Index n = static_cast<Eigen::Index>(sel.candidates.size());
  Eigen::VectorXd order(n), params(n), free(n), one(n), aic(n), radius(n), eligible(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const OrderCandidate& c = sel.candidates[static_cast<size_t>(i)];
    auto mean = [](const Eigen::VectorXd& v) { return v.size() > 0 ? v.mean() : std::nan(""); };
    order(i) = c.order;
    params(i) = c.parameters;
    free(i) = mean(c.free_run_fit_pct);
    one(i) = mean(c.one_step_fit_pct);
    aic(i) = c.aic;
    radius(i) = c.spectral_radius;
    eligible(i) = c.eligible ? 1.0 : 0.0;
  }
  g.WriteVector("order", order);
  g.WriteVector("parameters", params);
  g.WriteVector("free_run_fit_pct", free).SetString("units", "%");
  g.WriteVector("one_step_fit_pct", one).SetString("units", "%");
  g.WriteVector("aic", aic);
  g.WriteVector("spectral_radius", radius);
  g.WriteVector("eligible", eligible);
}

OrderSelection ReadOrderSelection(const h5::Group& g) {
  OrderSelection sel;
  const std::string d = g.GetString("description");
  sel.criterion = d.rfind("--order auto: ", 0) == 0 ? d.substr(14) : d;
  sel.what = g.GetString("what");
  sel.one_step_score = g.GetString("score") == "one-step";
  sel.chosen = static_cast<int>(g.GetInt("chosen"));
  const Eigen::VectorXd order = g.ReadVector("order"), params = g.ReadVector("parameters"),
                        free = g.ReadVector("free_run_fit_pct"),
                        one = g.ReadVector("one_step_fit_pct"), aic = g.ReadVector("aic"),
                        radius = g.ReadVector("spectral_radius"),
                        eligible = g.ReadVector("eligible");
  const Eigen::Index n = order.size();
  if (params.size() != n || free.size() != n || one.size() != n || aic.size() != n ||
      radius.size() != n || eligible.size() != n) {
    throw InputError(g.Where() + ": every per-order list must have " + std::to_string(n) +
                     " entries, one per candidate order");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    OrderCandidate c;
    c.order = static_cast<int>(order(i));
    c.parameters = static_cast<int>(params(i));
    // The file keeps the mean over outputs, the figure the choice was made on.
    c.free_run_fit_pct = Eigen::VectorXd::Constant(1, free(i));
    c.one_step_fit_pct = Eigen::VectorXd::Constant(1, one(i));
    c.score_pct = sel.one_step_score ? one(i) : free(i);
    c.aic = aic(i);
    c.spectral_radius = radius(i);
    c.diverged = std::isnan(free(i)) && !sel.one_step_score;
    c.eligible = eligible(i) != 0.0;
    c.chosen = c.order == sel.chosen;
    sel.candidates.push_back(std::move(c));
  }
  return sel;
}

// /evidence: what the report shows to judge the model (ident/model_evidence.h).
void WriteEvidence(const h5::File& f, const IdentifyResult& r) {
  const ModelEvidence& ev = *r.evidence;
  const h5::MatrixLayout packed{true, false, 8192, 4};  // deflate: traces compress well
  h5::Group g = f.CreateGroup("evidence");
  g.SetString("description",
              "to judge the model without the log: measured H1 FRF of the estimation part with "
              "its coherence beside the model's response (frf), measured output and free-run "
              "prediction on the validation part (free_run), one-step residual autocorrelation "
              "with its 99 % band (whiteness)");
  if (ev.frf) {
    const FrfEvidence& e = *ev.frf;
    h5::Group fg = g.CreateGroup("frf");
    fg.SetString("description",
                 "H1 estimate (Hann, 50 % overlap, automatic segment) of the estimation part, "
                 "every bin_stride-th Welch bin; magnitude in <output unit>/<input unit>, phase "
                 "in rad; model_<k>: the identified model's response at the same frequencies");
    fg.SetInt("bin_stride", e.bin_stride);
    fg.SetInt("segment_length", e.segment_length);
    fg.SetInt("segments", e.segments);
    fg.SetStrings("models", e.model_names);
    fg.WriteVector("frequency_hz", e.frequency_hz).SetString("units", "Hz");
    const auto pairs = PairNames(r.output_names, r.input_names);
    std::vector<std::string> pair_units, rad(pairs.size(), "rad");
    for (const auto& ou : r.output_units)
      for (const auto& iu : r.input_units) pair_units.push_back(ou + "/" + iu);
    auto write_response = [&](const h5::Group& at, const Eigen::MatrixXcd& h,
                              const std::string& what) {
      h5::SetSeriesAttributes(at.WriteMatrix("magnitude", h.cwiseAbs(), packed), pairs, pair_units,
                              0, "|H(f)|, " + what);
      h5::SetSeriesAttributes(at.WriteMatrix("phase_rad", h.array().arg().matrix(), packed), pairs,
                              rad, 0, "arg H(f), " + what);
    };
    write_response(fg.CreateGroup("measured"), e.measured, "measured H1");
    h5::SetSeriesAttributes(fg.WriteMatrix("coherence", e.coherence, packed), r.output_names,
                            std::vector<std::string>(r.output_names.size(), "1"), 0,
                            "multiple coherence of each output with all inputs, [0, 1]");
    for (size_t k = 0; k < e.model.size(); ++k) {
      h5::Group mg = fg.CreateGroup("model_" + std::to_string(k));
      mg.SetString("name", e.model_names[k]);
      write_response(mg, e.model[k], e.model_names[k]);
    }
  }
  const FreeRunEvidence& fr = ev.free_run;
  h5::Group rg = g.CreateGroup("free_run");
  rg.SetString("description",
               "validation part: measured y and the model's free-run prediction, record samples "
               "first_sample + j stride; fit_pct is the free-run fit over every sample");
  rg.SetInt("first_sample", fr.first_sample);
  rg.SetInt("stride", fr.stride);
  rg.SetInt("diverged_at", fr.diverged_at);
  rg.WriteVector("t_s", fr.t_s).SetString("units", "s");
  const double fs_kept = r.fs / static_cast<double>(fr.stride);
  h5::SetSeriesAttributes(rg.WriteMatrix("measured", fr.measured, packed), r.output_names,
                          r.output_units, fs_kept, "measured y (detrended)");
  h5::SetSeriesAttributes(rg.WriteMatrix("predicted", fr.predicted, packed), r.output_names,
                          r.output_units, fs_kept, "free-run prediction; NaN after a divergence");
  rg.WriteVector("fit_pct", fr.fit_pct).SetString("units", "%");
  const WhitenessEvidence& w = ev.whiteness;
  h5::Group wg = g.CreateGroup("whiteness");
  wg.SetString("description",
               "normalised autocorrelation r(tau) of the one-step residual on the validation "
               "part; white noise stays within +-band (99 %)");
  wg.SetDouble("band", w.band);
  wg.WriteVector("lag", w.lag).SetString("units", "samples");
  h5::SetSeriesAttributes(wg.WriteMatrix("autocorrelation", w.autocorrelation), r.output_names,
                          std::vector<std::string>(r.output_names.size(), "1"), 0,
                          "r(tau) per output");
}

// /frequency_points: the response at the controlled frequencies (ident/frequency_points.h).
void WriteFrequencyPoints(const h5::File& f, const IdentifyResult& r) {
  const FrequencyPointEstimate& e = *r.frequency_points;
  h5::Group g = f.CreateGroup("frequency_points");
  g.SetString("description",
              "the plant's response G at the controlled frequencies from the log's spectra "
              "(per-frequency least squares over Hann blocks, the disturbance tone as a "
              "regressor) with the standard error of every entry; comparison: each time-domain "
              "model's distance from it");
  g.SetInt("block_length", e.block_length);
  g.SetInt("blocks", e.blocks);
  g.SetDouble("overlap_correlation", e.overlap_correlation);
  const Eigen::Index F = static_cast<Eigen::Index>(e.frequency_hz.size());
  const Eigen::Index q = static_cast<Eigen::Index>(r.output_names.size());
  const Eigen::Index m = static_cast<Eigen::Index>(r.input_names.size());
  g.WriteVector("frequency_hz", Eigen::Map<const Eigen::VectorXd>(e.frequency_hz.data(), F))
      .SetString("units", "Hz");
  const auto pairs = PairNames(r.output_names, r.input_names);
  WriteComplexMatrices(g, "response", e.response, pairs,
                       "G(e^{i 2 pi f / fs}) per frequency (row), output unit per input unit");
  Eigen::MatrixXd se(F, q * m);
  std::vector<Eigen::MatrixXcd> disturbance;
  for (Eigen::Index i = 0; i < F; ++i) {
    const Eigen::MatrixXd& s = e.standard_error[static_cast<size_t>(i)];
    for (Eigen::Index a = 0; a < q; ++a) se.row(i).segment(a * m, m) = s.row(a);
    disturbance.push_back(e.disturbance[static_cast<size_t>(i)].transpose());
  }
  std::vector<std::string> pair_units;
  for (const auto& ou : r.output_units)
    for (const auto& iu : r.input_units) pair_units.push_back(ou + "/" + iu);
  h5::SetSeriesAttributes(g.WriteMatrix("standard_error", se), pairs, pair_units, 0,
                          "root-mean-square error of each entry of response");
  WriteComplexMatrices(g, "disturbance", disturbance, r.output_names,
                       "the tone at f in y not explained by u: amplitude phasor, output unit");
  if (!r.frequency_point_comparison.empty()) {
    const Eigen::Index K = static_cast<Eigen::Index>(r.frequency_point_comparison.size());
    Eigen::MatrixXd rel(F, K), norm(F, K);
    std::vector<std::string> names;
    for (Eigen::Index k = 0; k < K; ++k) {
      const FrequencyPointComparison& c = r.frequency_point_comparison[static_cast<size_t>(k)];
      names.push_back(c.model);
      rel.col(k) = Eigen::Map<const Eigen::VectorXd>(c.relative_error.data(), F);
      norm.col(k) = Eigen::Map<const Eigen::VectorXd>(c.normalised_error.data(), F);
    }
    h5::Group cg = g.CreateGroup("comparison");
    cg.SetStrings("models", names);
    cg.WriteMatrix("relative_error", rel)
        .SetString("description",
                   "||G_model - G||_F / ||G||_F per frequency (row), model (column)");
    cg.WriteMatrix("normalised_error", norm)
        .SetString("description", "max over entries of |G_model - G| / standard_error");
  }
}

FrequencyPointEstimate ReadFrequencyPoints(const h5::Group& g, double fs, Eigen::Index q,
                                           Eigen::Index m) {
  FrequencyPointEstimate e;
  e.fs = fs;
  e.block_length = g.GetInt("block_length");
  e.blocks = g.GetInt("blocks");
  e.overlap_correlation = g.GetDouble("overlap_correlation");
  const Eigen::VectorXd f = g.ReadVector("frequency_hz");
  e.frequency_hz.assign(f.data(), f.data() + f.size());
  e.response = ReadComplexMatrices(g, "response", q, m);
  const Eigen::MatrixXd se = g.ReadMatrix("standard_error");
  const std::vector<Eigen::MatrixXcd> d = ReadComplexMatrices(g, "disturbance", 1, q);
  if (static_cast<Eigen::Index>(e.response.size()) != f.size() || se.rows() != f.size() ||
      se.cols() != q * m || static_cast<Eigen::Index>(d.size()) != f.size()) {
    throw InputError(g.Where() + ": expected " + std::to_string(f.size()) +
                     " frequencies in response, standard_error and disturbance");
  }
  // A chunk lost in a damaged file reads as NaN: refuse it here, naming the group, rather than
  // let a stage fail on it as a numerical error.
  bool finite = f.allFinite() && se.allFinite() && (se.array() >= 0).all();
  for (const auto& r : e.response) finite = finite && r.allFinite();
  for (const auto& x : d) finite = finite && x.allFinite();
  for (Eigen::Index i = 0; finite && i < f.size(); ++i) finite = f(i) > 0 && f(i) < fs / 2;
  if (!finite) {
    throw InputError(g.Where() +
                     ": expected finite frequencies in (0, fs/2), finite responses "
                     "and disturbances, and standard errors >= 0");
  }
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    Eigen::MatrixXd s(q, m);
    for (Eigen::Index a = 0; a < q; ++a) s.row(a) = se.row(i).segment(a * m, m);
    e.standard_error.push_back(std::move(s));
    e.disturbance.push_back(d[static_cast<size_t>(i)].transpose());
  }
  return e;
}

ModelEvidence ReadEvidence(const h5::Group& g, Eigen::Index q, Eigen::Index m) {
  ModelEvidence ev;
  auto check = [](const h5::Object& at, bool ok, const std::string& what) {
    if (!ok) throw InputError(at.Where() + ": " + what);
  };
  if (g.HasGroup("frf")) {
    const h5::Group fg = g.OpenGroup("frf");
    FrfEvidence e;
    e.frequency_hz = fg.ReadVector("frequency_hz");
    e.bin_stride = fg.GetInt("bin_stride");
    e.segment_length = fg.GetInt("segment_length");
    e.segments = fg.GetInt("segments");
    const Eigen::Index nf = e.frequency_hz.size();
    auto read_response = [&](const h5::Group& at) {
      const Eigen::MatrixXd mag = at.ReadMatrix("magnitude"), ph = at.ReadMatrix("phase_rad");
      check(at, mag.rows() == nf && ph.rows() == nf && mag.cols() == q * m && ph.cols() == q * m,
            "magnitude and phase_rad must be " + std::to_string(nf) + " x " +
                std::to_string(q * m) + " (frequencies x channel pairs)");
      Eigen::MatrixXcd h(nf, q * m);
      for (Eigen::Index i = 0; i < h.size(); ++i) h(i) = std::polar(mag(i), ph(i));
      return h;
    };
    e.measured = read_response(fg.OpenGroup("measured"));
    e.coherence = fg.ReadMatrix("coherence");
    check(fg, e.coherence.rows() == nf && e.coherence.cols() == q,
          "coherence must be " + std::to_string(nf) + " x " + std::to_string(q));
    for (int k = 0; fg.HasGroup("model_" + std::to_string(k)); ++k) {
      const h5::Group mg = fg.OpenGroup("model_" + std::to_string(k));
      e.model_names.push_back(mg.GetString("name"));
      e.model.push_back(read_response(mg));
    }
    ev.frf = std::move(e);
  }
  const h5::Group rg = g.OpenGroup("free_run");
  FreeRunEvidence& fr = ev.free_run;
  fr.first_sample = rg.GetInt("first_sample");
  fr.stride = rg.GetInt("stride");
  fr.diverged_at = rg.GetInt("diverged_at");
  fr.t_s = rg.ReadVector("t_s");
  fr.measured = rg.ReadMatrix("measured");
  fr.predicted = rg.ReadMatrix("predicted");
  fr.fit_pct = rg.ReadVector("fit_pct");
  const Eigen::Index n = fr.t_s.size();
  check(rg,
        fr.measured.rows() == n && fr.predicted.rows() == n && fr.measured.cols() == q &&
            fr.predicted.cols() == q && fr.fit_pct.size() == q && fr.stride >= 1,
        "measured and predicted must be " + std::to_string(n) + " x " + std::to_string(q) +
            " (t_s samples x outputs), fit_pct (" + std::to_string(q) + "), stride >= 1");
  const h5::Group wg = g.OpenGroup("whiteness");
  WhitenessEvidence& w = ev.whiteness;
  w.band = wg.GetDouble("band");
  w.lag = wg.ReadVector("lag");
  w.autocorrelation = wg.ReadMatrix("autocorrelation");
  check(wg,
        w.autocorrelation.rows() == w.lag.size() &&
            (w.lag.size() == 0 || w.autocorrelation.cols() == q),
        "autocorrelation must be " + std::to_string(w.lag.size()) + " x " + std::to_string(q) +
            " (lags x outputs)");
  return ev;
}

Trend ReadTrend(const h5::Group& g, const std::string& which, DetrendKind kind, Eigen::Index c) {
  Trend t;
  t.kind = kind;
  t.offset = g.ReadVector(which + "_offset");
  t.slope_per_s = g.ReadVector(which + "_slope_per_s");
  if (t.offset.size() != c || t.slope_per_s.size() != c || !t.offset.allFinite() ||
      !t.slope_per_s.allFinite()) {
    throw InputError(g.Where() + ": " + which + "_offset and " + which + "_slope_per_s must hold " +
                     std::to_string(c) + " finite values");
  }
  return t;
}

}  // namespace

void WriteModelFile(const IdentifyResult& r, const std::string& path, const Provenance& provenance,
                    const std::vector<std::string>& protect) {
  AtomicOutput out(path, protect);
  {
    h5::File f(out.temp_path(), h5::File::Mode::kCreate, path);
    h5::WriteHeader(f, kModelSchemaName, kModelSchemaVersion, provenance);
    f.SetString("method", ToString(r.method));
    f.SetDouble("sample_rate_hz", r.fs);
    f.SetInt("n_samples", r.samples);
    f.SetStrings("input_names", r.input_names);
    f.SetStrings("input_units", r.input_units);
    f.SetStrings("output_names", r.output_names);
    f.SetStrings("output_units", r.output_units);
    f.SetStrings("notes", r.notes);
    f.SetDouble("plant_spectral_radius", r.plant_spectral_radius);
    WritePreprocessing(f, r);
    if (r.order_selection) WriteOrderSelection(f, *r.order_selection);
    if (r.clearbox) WriteClearBox(f, r);
    if (r.okid) WriteOkid(f, r);
    if (r.frf) WriteFrf(f, r);
    if (r.subspace) WriteSubspace(f, r);
    if (r.evidence) WriteEvidence(f, r);
    if (r.frequency_points) WriteFrequencyPoints(f, r);
    if (r.cross_validation) {
      WriteValidation(f, "cross_validation", r.cross_validation->validation);
      f.OpenGroup("cross_validation").SetString("log", r.cross_validation->path);
    }
    f.Close();
  }
  out.Commit();
}

namespace {

// /clearbox/modes: one entry per eigenvalue of A_p in every per-mode list.
std::vector<Mode> ReadModes(const h5::Group& g) {
  const Eigen::VectorXd fr = g.ReadVector("frequency_hz"), zeta = g.ReadVector("damping_ratio"),
                        mag = g.ReadVector("magnitude"), dist = g.ReadVector("disturbance"),
                        zr = g.ReadVector("z_real"), zi = g.ReadVector("z_imag");
  const Eigen::Index n = fr.size();
  if (zeta.size() != n || mag.size() != n || dist.size() != n || zr.size() != n || zi.size() != n) {
    throw InputError(g.Where() +
                     ": frequency_hz, damping_ratio, magnitude, disturbance, z_real "
                     "and z_imag must have the same length (one entry per mode)");
  }
  std::vector<Mode> modes(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    Mode& m = modes[static_cast<size_t>(i)];
    m.z = {zr(i), zi(i)};
    m.frequency_hz = fr(i);
    m.damping_ratio = zeta(i);
    m.magnitude = mag(i);
    m.disturbance = dist(i) != 0.0;
  }
  return modes;
}

}  // namespace

ModelFile ReadModelFile(const std::string& path) {
  if (!InCheckedRead()) {
    return ReadIsolated(path, kHdf5Library, [&] { return ReadModelFile(path); });
  }
  h5::File f(path, h5::File::Mode::kRead);
  h5::CheckSchema(f, kModelSchemaName, kModelSchemaVersion);
  ModelFile mf;
  mf.path = path;
  mf.method = f.GetString("method");
  mf.fs = h5::ReadSampleRate(f);
  mf.input_names = f.GetStrings("input_names");
  mf.input_units = f.GetStrings("input_units");
  mf.output_names = f.GetStrings("output_names");
  mf.output_units = f.GetStrings("output_units");
  const Eigen::Index q = static_cast<Eigen::Index>(mf.output_names.size());
  const Eigen::Index m = static_cast<Eigen::Index>(mf.input_names.size());
  if (f.HasGroup("clearbox")) {
    h5::Group g = f.OpenGroup("clearbox");
    mf.corrupted = ReadArxGroup(g, "corrupted", q, m);
    mf.disturbance_free = ReadArxGroup(g, "disturbance_free", q, m);
    mf.reduced = h5::ReadStateSpace(g.OpenGroup("disturbance_free"), "reduced");
    h5::Dataset eta = g.OpenDataset("eta");
    Signals s;
    s.data = eta.ReadMatrix();
    s.fs = mf.fs;
    s.names = mf.output_names;
    s.units = mf.output_units;
    s.Validate(eta.Where());
    mf.eta_first_sample = eta.GetInt("first_sample");
    mf.eta = std::move(s);
    mf.damping_threshold = g.GetDouble("damping_threshold");
    mf.suggested_threshold = g.GetDouble("suggested_threshold");
    mf.modes = ReadModes(g.OpenGroup("modes"));
    if (g.HasGroup("tones")) {
      h5::Group tg = g.OpenGroup("tones");
      const Eigen::VectorXd fr = tg.ReadVector("frequency_hz");
      mf.tone_frequency_se_hz = tg.ReadVector("frequency_se_hz");
      if (mf.tone_frequency_se_hz.size() != fr.size()) {
        throw InputError(tg.Where() + ": frequency_se_hz must have " + std::to_string(fr.size()) +
                         " entries, one per tone");
      }
      const Eigen::MatrixXd amp = tg.ReadMatrix("sensor_amplitude");
      const Eigen::MatrixXd ph = tg.ReadMatrix("sensor_phase_rad");
      if (amp.rows() != fr.size() || ph.rows() != fr.size() || amp.cols() != q || ph.cols() != q) {
        throw InputError(tg.Where() + ": sensor_amplitude/sensor_phase_rad must be " +
                         std::to_string(fr.size()) + " x " + std::to_string(q));
      }
      for (Eigen::Index t = 0; t < fr.size(); ++t) {
        SensorTone st;
        st.frequency_hz = fr(t);
        st.amplitude = amp.row(t).transpose();
        st.phase_rad = ph.row(t).transpose();
        mf.tones.push_back(std::move(st));
      }
    }
  }
  for (const char* group : {"okid", "n4sid"}) {  // the same state-space members
    if (!f.HasGroup(group)) continue;
    h5::Group g = f.OpenGroup(group);
    mf.state_space = h5::ReadStateSpace(g, "model");
    mf.observer_gain = g.ReadMatrix("observer_gain");
  }
  if (f.HasGroup("fir")) mf.fir = ReadFirGroup(f, "fir", q, m);
  if (f.HasGroup("order_selection"))
    mf.order_selection = ReadOrderSelection(f.OpenGroup("order_selection"));
  if (f.HasGroup("evidence")) mf.evidence = ReadEvidence(f.OpenGroup("evidence"), q, m);
  if (f.HasGroup("frequency_points")) {
    mf.frequency_points = ReadFrequencyPoints(f.OpenGroup("frequency_points"), mf.fs, q, m);
  }
  mf.plant_spectral_radius =
      f.HasAttribute("plant_spectral_radius") ? f.GetDouble("plant_spectral_radius") : std::nan("");
  if (f.HasGroup("preprocessing")) {
    h5::Group g = f.OpenGroup("preprocessing");
    const std::string name = g.GetString("detrend");
    DetrendKind kind = DetrendKind::kNone;
    if (!EnumFromName(name, &kind)) {
      throw InputError(g.WhereAttr("detrend") + ": expected none, mean or linear, got '" + name +
                       "'");
    }
    mf.highpass_hz = g.HasAttribute("highpass_hz") ? g.GetDouble("highpass_hz") : 0.0;
    if (!(mf.highpass_hz >= 0.0 && mf.highpass_hz < 0.5 * mf.fs)) {
      throw InputError(g.WhereAttr("highpass_hz") + ": expected 0 (none) or a cut-off in (0, " +
                       ShortNumber(0.5 * mf.fs) + ") Hz");
    }
    mf.u_trend = ReadTrend(g, "u", kind, m);
    mf.y_trend = ReadTrend(g, "y", kind, q);
  }
  mf.provenance = h5::ReadProvenance(f);
  return mf;
}

}  // namespace vibiso
