#include "vibiso/ident/identify.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <iterator>
#include <limits>
#include <sstream>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/option_values.h"
#include "vibiso/core/progress.h"
#include "vibiso/dsp/highpass.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

// Complex pairs are listed once (the member with Im z > 0); real modes always.
bool Listed(const Mode& m) { return m.pair < 0 || m.z.imag() > 0.0; }

// Tone start frequencies: one per disturbance pair strictly inside (0, fs/2). Real
// disturbance modes near z = 1 are the bias the tone fit models separately.
std::vector<double> ToneStarts(const ModalDecomposition& md, double fs) {
  std::vector<double> starts;
  for (const Mode& m : md.modes) {
    if (!m.disturbance || m.pair < 0 || m.z.imag() <= 0.0) continue;
    const double f = std::arg(m.z) * fs / (2.0 * M_PI);  // the damped frequency, where it rings
    if (f > 0.0 && f < 0.5 * fs) starts.push_back(f);
  }
  std::sort(starts.begin(), starts.end());
  return starts;
}

std::vector<SensorTone> ToSensors(const ToneFitResult& fit, const ArxModel& free, double fs,
                                  Eigen::Index first_sample) {
  std::vector<SensorTone> out;
  const Eigen::Index q = free.outputs();
  for (const ToneEstimate& t : fit.tones) {
    const double w = 2.0 * M_PI * t.frequency_hz / fs;
    Eigen::MatrixXcd abar = Eigen::MatrixXcd::Identity(q, q);
    for (int i = 0; i < free.order(); ++i) {
      abar -= free.alpha[i].cast<std::complex<double>>() * std::polar(1.0, -w * (i + 1));
    }
    // eta sample j is log sample first_sample + j: shift the phase back to log sample 0.
    Eigen::VectorXcd c(q);
    for (Eigen::Index k = 0; k < q; ++k) {
      c(k) = std::polar(t.amplitude(k), t.phase_rad(k) - w * static_cast<double>(first_sample));
    }
    const Eigen::VectorXcd d = abar.partialPivLu().solve(c);
    SensorTone s;
    s.frequency_hz = t.frequency_hz;
    s.amplitude = d.cwiseAbs();
    s.phase_rad.resize(q);
    for (Eigen::Index k = 0; k < q; ++k) s.phase_rad(k) = std::arg(d(k));
    out.push_back(std::move(s));
  }
  return out;
}

void CheckLogForMethod(const Log& log, IdentifyMethod method) {
  if (method != IdentifyMethod::kClearBox && log.u.channels() == 0) {
    throw InputError("identify --method " + ToString(method) +
                     ": the log has no input channels (u is N x 0); this method needs the "
                     "actuator commands (use --method clearbox for an output-only record)");
  }
}

// A part of the record: samples [first, first + count).
struct Part {
  Eigen::Index first = 0, count = 0;
};

// The part "T0:T1" (s) of an n-sample record at fs names, or `fallback` for "".
Part ResolvePart(const std::string& text, const std::string& option, double fs, Eigen::Index n,
                 Part fallback) {
  if (text.empty()) return fallback;
  const auto [t0, t1] = ParseRange(text, option, "T0:T1 in seconds", /*allow_empty=*/true);
  const double duration = static_cast<double>(n) / fs;
  const double start = t0.value_or(0.0), end = t1.value_or(duration);
  // Half a sample of slack, so a part written with the record's printed duration still fits.
  if (!(start >= 0.0 && end > start && end <= duration + 0.5 / fs)) {
    throw UsageError(option + " " + text + ": expected 0 <= T0 < T1 <= " + ShortNumber(duration) +
                     " s (the record's duration)");
  }
  Part p;
  p.first = std::min<Eigen::Index>(n - 1, std::llround(start * fs));
  p.count = std::min<Eigen::Index>(n, std::llround(end * fs)) - p.first;
  if (p.count < 2) {
    throw UsageError(option + " " + text + ": holds " + std::to_string(p.count) +
                     " samples; a part needs at least 2");
  }
  return p;
}

Signals Slice(const Signals& s, Part p) {
  Signals out;
  out.data = s.data.middleRows(p.first, p.count);
  out.fs = s.fs;
  out.names = s.names;
  out.units = s.units;
  return out;
}

// The u and y of a part of the (detrended) record; no reference or truth.
Log Slice(const Log& log, Part p) {
  Log out;
  out.u = Slice(log.u, p);
  out.y = Slice(log.y, p);
  return out;
}

// options.disturbance_frequencies_hz: the tones fitted on the estimation part of the (detrended)
// u and y and removed from the whole record; recorded in *pre (with the refined frequencies).
void RemoveDisturbanceTones(const std::vector<double>& frequencies_hz, double fs, Part est,
                            Log* work, IdentifyPreprocessing* pre) {
  if (frequencies_hz.empty()) return;
  for (std::size_t i = 0; i < frequencies_hz.size(); ++i) {
    const double f = frequencies_hz[i];
    if (!(f > 0.0 && f < fs / 2.0)) {
      throw UsageError("--disturbance-frequencies: expected each in (0, fs / 2) = (0, " +
                       ShortNumber(fs / 2.0) + ") Hz, got " + ShortNumber(f));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (frequencies_hz[j] == f) {
        throw UsageError("--disturbance-frequencies: " + ShortNumber(f) + " Hz is given twice");
      }
    }
  }
  const Eigen::Index needed = 2 * static_cast<Eigen::Index>(frequencies_hz.size()) + 1;
  if (est.count < needed) {
    throw UsageError("--disturbance-frequencies: " + std::to_string(frequencies_hz.size()) +
                     " tones need an estimation part of at least " + std::to_string(needed) +
                     " samples, it holds " + std::to_string(est.count));
  }
  // The frequencies refined on y's estimation part first (the Ceres tone fit, tone_fit.h): one a
  // little off leaves a residue of its tone that grows along the record, which the method takes
  // for plant again. A sample rate read from a DAQ's 9-digit time column is 8e-6 off, enough for
  // OKID's response at 60 Hz on the naval mount to go from 5 % to 30 % off. Kept as given where
  // the fit does not converge.
  std::vector<double> refined = frequencies_hz;
  const ToneFitResult fit =
      FitTones(work->y.data.middleRows(est.first, est.count), fs, frequencies_hz, ToneFitOptions{});
  for (std::size_t i = 0; i < refined.size(); ++i) {
    if (fit.tones[i].converged) refined[i] = fit.tones[i].frequency_hz;
  }
  pre->u_tones = FitKnownTones(work->u.data, refined, fs, est.first, est.count);
  pre->y_tones = FitKnownTones(work->y.data, refined, fs, est.first, est.count);
  RemoveKnownTones(pre->u_tones, fs, 0, work->u.data);
  RemoveKnownTones(pre->y_tones, fs, 0, work->y.data);
}

// A validation made on a part starting at record sample `first`, in record samples.
void ToRecordSamples(Eigen::Index first, Eigen::Index count, Eigen::Index n, Validation* v) {
  v->first_sample += first;
  if (v->free_run_diverged_at >= 0) v->free_run_diverged_at += first;
  if (v->one_step_diverged_at >= 0) v->one_step_diverged_at += first;
  if (first == 0 && count == n) return;
  const std::string where =
      " (k counts from record sample " + std::to_string(first) + ", the validation part's first)";
  v->one_step_note += where;
  v->free_run_note += where;
}

// The preprocessing notes: offsets, drift, clipping, constant channels.
void CheckRecord(const Log& log, const IdentifyOptions& o, IdentifyResult* r) {
  IdentifyPreprocessing& pre = r->preprocessing;
  pre.u_stats = ComputeChannelStats(log.u.data);
  pre.y_stats = ComputeChannelStats(log.y.data);
  const std::string offset_hint = o.detrend == DetrendKind::kNone
                                      ? "; --detrend mean removes it"
                                      : "; removed (--detrend " + ToString(o.detrend) + ")";
  const std::string drift_hint = o.detrend == DetrendKind::kLinear
                                     ? "; removed (--detrend linear)"
                                     : "; --detrend linear removes it";
  for (const Signals* s : {&log.u, &log.y}) {
    const auto& stats = s == &log.u ? pre.u_stats : pre.y_stats;
    for (const std::string& n :
         DataQualityNotes(s->names, s->units, stats, offset_hint, drift_hint)) {
      r->notes.push_back(n);
    }
  }
}

// A numerical failure of a method on a record with a constant channel is that channel's fault:
// say so (InputError naming it) instead of the solver's symptom. Other failures pass unchanged.
[[noreturn]] void ExplainFailure(const Error& e, const Log& est) {
  if (e.kind() == ErrorKind::kNumerical) {
    for (const Signals* s : {&est.u, &est.y}) {
      for (Eigen::Index c = 0; c < s->channels(); ++c) {
        const auto col = s->data.col(c);
        if (col.size() > 0 && col.maxCoeff() == col.minCoeff()) {
          throw InputError("identify: channel " + s->names[static_cast<size_t>(c)] +
                           " is constant over the estimation part: nothing can be identified "
                           "through it; leave it out at ingest (--inputs / --outputs) or choose "
                           "--estimate (" +
                           e.what() + ")");
        }
      }
    }
  }
  throw e;
}

// The mode with the largest |z| among those that are not disturbances, for the unstable note.
const Mode* LargestPlantMode(const ModalDecomposition& md) {
  const Mode* largest = nullptr;
  for (const Mode& m : md.modes) {
    if (!m.disturbance && (largest == nullptr || std::abs(m.z) > std::abs(largest->z))) {
      largest = &m;
    }
  }
  return largest;
}

// A plant spectral radius up to 1 + this is an undamped (marginally stable) mode, not growth:
// rounding and noise put an identified tone that close to the circle (1e-9 .. 1e-7 measured on
// the built-in studies), while a growing model error sits orders of magnitude further out.
constexpr double kMarginalRadius = 1e-6;

// An unstable plant model fails (NumericalError) unless allow_unstable, which notes it.
void GuardStability(const ModalDecomposition* md, IdentifyResult* r) {
  // OKID has no disturbance modes: an undamped tone in the log becomes a plant mode there.
  const std::string method_hint =
      r->method == IdentifyMethod::kOkid || r->method == IdentifyMethod::kN4sid
          ? "; on a log with periodic disturbances give their frequencies with "
            "--disturbance-frequencies or use --method clearbox, which separates them"
          : "";
  if (md == nullptr) return;
  const Mode* m = LargestPlantMode(*md);
  r->plant_spectral_radius = m != nullptr ? std::abs(m->z) : 0.0;
  if (r->plant_spectral_radius >= 1.0 && r->plant_spectral_radius <= 1.0 + kMarginalRadius) {
    // An undamped mode (a periodic disturbance a state-space method took as plant): its free
    // run neither decays nor grows. Not an error; the note says what it means.
    r->notes.push_back("the identified plant model has an undamped mode (|z| = 1 within " +
                       ShortNumber(kMarginalRadius) + ", at " + ShortNumber(m->frequency_hz) +
                       " Hz): a periodic disturbance taken as part of the plant; a controller "
                       "designed on it treats the disturbance as plant dynamics "
                       "(--disturbance-frequencies removes it first; --method clearbox "
                       "separates the two)");
    return;
  }
  r->unstable = !(r->plant_spectral_radius < 1.0);
  if (!r->unstable) return;
  const std::string what =
      "the identified plant model is unstable (spectral radius " +
      ShortNumber(r->plant_spectral_radius) + ", a mode at " + ShortNumber(m->frequency_hz) +
      " Hz with damping " + ShortNumber(m->damping_ratio) +
      "): its free run diverges and a controller designed on it would too; try a lower --order, "
      "--order auto, --detrend linear or a quieter --estimate part" +
      method_hint;
  if (!r->options.allow_unstable) {
    throw NumericalError("identify: " + what + " (--allow-unstable writes it anyway)");
  }
  r->notes.push_back(what + " (written because of --allow-unstable)");
}

// okid / n4sid without --disturbance-frequencies: modes as lightly damped as the clear box's
// disturbance modes (damping below --damping-threshold) may be a periodic disturbance the
// method took for plant, and the model's response at them is then unreliable.
void NoteLightlyDampedModes(const ModalDecomposition& md, IdentifyResult* r) {
  if (!r->options.disturbance_frequencies_hz.empty()) return;
  std::string list;
  int count = 0;
  for (const Mode& m : md.modes) {
    // One member of each complex pair (the one with Im z > 0); real modes have no frequency.
    if (m.frequency_hz <= 0.0 || m.z.imag() <= 0.0) continue;
    if (!(m.damping_ratio < r->options.damping_threshold)) continue;
    list += (count++ ? ", " : "") + ShortNumber(m.frequency_hz, 4);
  }
  if (count == 0) return;
  r->notes.push_back(
      std::to_string(count) + " lightly damped mode" + (count > 1 ? "s" : "") + " (damping below " +
      ShortNumber(100 * r->options.damping_threshold) + " %) at " + list +
      " Hz: if a periodic disturbance is there, " + ToString(r->method) +
      " took it for plant and the model's response there is unreliable; give the "
      "disturbance's frequencies with --disturbance-frequencies, or use --method clearbox");
}

void NoteDivergence(const Validation& v, double fs, const std::string& where, IdentifyResult* r) {
  if (v.one_step_diverged_at >= 0 && v.one_step_diverged_at != v.free_run_diverged_at) {
    r->notes.push_back(where + "one-step prediction diverged at record sample " +
                       std::to_string(v.one_step_diverged_at) +
                       ": the observer is unstable, so it has no one-step fit");
  }
  for (Eigen::Index c = 0; c < v.free_run_fit_pct.size(); ++c) {
    if (v.free_run_fit_pct(c) < 0.0) {
      r->notes.push_back(where + "free-run fit of " + r->output_names[static_cast<size_t>(c)] +
                         " is " + ShortNumber(v.free_run_fit_pct(c), 4) +
                         " %: the model predicts it worse than its mean does; do not design on "
                         "it (try another --method, --order or --detrend)");
    }
  }
  if (v.free_run_diverged_at < 0) return;
  r->notes.push_back(where + "free run diverged at record sample " +
                     std::to_string(v.free_run_diverged_at) +
                     " (t = " + ShortNumber(static_cast<double>(v.free_run_diverged_at) / fs) +
                     " s): the model is unstable, so it has no free-run fit");
}

ClearBoxResult RunClearBox(const Log& log, const IdentifyOptions& o, IdentifyResult* r,
                           Progress* progress, Eigen::Index first_sample) {
  ClearBoxResult cb;
  const double dt = 1.0 / log.fs();
  const Eigen::Index q = log.y.channels();
  ArxOptions ao;
  ao.order = o.order;
  ao.plant_order_bound = o.plant_order_bound;
  ao.disturbance_frequency_bound = o.tone_bound;
  ao.solver = o.solver;
  ao.input_order = o.input_order;
  ao.input_delay = o.input_delay;
  if (o.plant_order_bound >= 1) cb.order_from_eq10 = DefaultArxOrder(ao, q);
  cb.corrupted = FitArx(log.y.data, log.u.data, dt, ao);
  progress->Update(1);
  const int p = cb.corrupted.model.order();
  if (cb.order_from_eq10 > 0 && p < cb.order_from_eq10) {
    r->notes.push_back("ARX order " + std::to_string(p) + " is below the eq. (10) bound " +
                       std::to_string(cb.order_from_eq10) +
                       " for n = " + std::to_string(o.plant_order_bound) +
                       ", f = " + std::to_string(o.tone_bound));
  }
  ModesOptions mo;
  mo.damping_threshold = o.damping_threshold;
  mo.automatic_threshold = o.automatic_threshold;
  cb.modes = DecomposeModes(ArxCanonical(cb.corrupted.model), mo);
  if (o.automatic_threshold && std::isnan(cb.modes.suggested_threshold)) {
    r->notes.push_back(
        "no damping gap of a decade or more between the modes: the automatic "
        "threshold fell back to " +
        ShortNumber(cb.modes.threshold_used));
  }
  progress->Update(2);
  cb.disturbance_free = RemoveDisturbanceModes(cb.corrupted.model, cb.modes.threshold_used);
  int flagged = 0;
  for (const Mode& m : cb.modes.modes) flagged += m.disturbance ? 1 : 0;
  if (flagged != cb.disturbance_free.removed_modes) {
    r->notes.push_back("the mode table flags " + std::to_string(flagged) +
                       " eigenvalues but the disturbance-free model removed " +
                       std::to_string(cb.disturbance_free.removed_modes) +
                       " (a mode on the threshold)");
  }
  if (flagged == 0) {
    r->notes.push_back("no disturbance mode below damping " + ShortNumber(cb.modes.threshold_used) +
                       ": the disturbance-free model equals the corrupted one");
  }
  cb.eta.data = DisturbanceEffect(cb.disturbance_free.model, log.y.data, log.u.data);
  cb.eta.fs = log.fs();
  cb.eta.names = log.y.names;
  cb.eta.units = log.y.units;
  cb.eta_first_sample = first_sample + p;
  cb.plant_spectral_radius = PlantSpectralRadius(cb.modes);
  progress->Update(3);
  const std::vector<double> starts = ToneStarts(cb.modes, log.fs());
  if (o.refine_tones && !starts.empty()) {
    cb.tones = FitTones(cb.eta.data, log.fs(), starts, o.tone_fit);
    cb.sensor_tones = ToSensors(*cb.tones, cb.disturbance_free.model, log.fs(), first_sample + p);
    for (const ToneEstimate& t : cb.tones->tones) {
      if (!t.converged) {
        r->notes.push_back("tone fit started at " + ShortNumber(t.start_hz) +
                           " Hz did not converge (ended at " + ShortNumber(t.frequency_hz) +
                           " Hz); its modal estimate is the better figure");
      }
    }
  }
  progress->Update(4);
  return cb;
}

// The modes of a state-space model, every one of them plant: OKID and n4sid have no disturbance
// modes (an undamped tone in the log is a plant mode of theirs).
ModalDecomposition PlantModes(const StateSpace& model) {
  ModesOptions mo;
  mo.damping_threshold = std::numeric_limits<double>::min();
  ModalDecomposition md = DecomposeModes(model, mo);
  for (Mode& mode : md.modes) mode.disturbance = false;
  return md;
}

OkidStageResult RunOkid(const Log& log, const IdentifyOptions& o, IdentifyResult* r) {
  OkidOptions ok;
  ok.observer_order = o.order;
  // Without --plant-order the ERA order (when given) bounds the plant order, else what a
  // p-step deadbeat observer can represent, p q states.
  ok.plant_order_bound =
      o.plant_order_bound > 0
          ? o.plant_order_bound
          : (o.model_order > 0 ? o.model_order : o.order * static_cast<int>(log.y.channels()));
  ok.order = o.model_order;
  ok.solver = o.solver;
  OkidStageResult s;
  s.okid = IdentifyOkid(log.y.data, log.u.data, 1.0 / log.fs(), ok);
  s.modes = PlantModes(s.okid.model);
  const StateSpace& m = s.okid.model;
  if (m.states() > 0) {
    const double radius = s.okid.observer_spectral_radius;
    if (!(radius < 1.0)) {
      r->notes.push_back("the identified observer A - K C is unstable (spectral radius " +
                         ShortNumber(radius) +
                         "), so its one-step prediction diverges; a smaller "
                         "observer order (--order) usually fixes it");
    }
  }
  return s;
}

SubspaceStageResult RunSubspace(const Log& log, const IdentifyOptions& o, IdentifyResult* r) {
  SubspaceOptions so;
  so.block_rows = o.block_rows;
  so.order = o.model_order;
  so.plant_order_bound = o.plant_order_bound;
  SubspaceStageResult s;
  s.subspace = IdentifySubspace(log.u.data, log.y.data, 1.0 / log.fs(), so);
  s.modes = PlantModes(s.subspace.model);
  if (!(s.subspace.observer_spectral_radius < 1.0)) {
    r->notes.push_back("the Kalman predictor A - K C is unstable (spectral radius " +
                       ShortNumber(s.subspace.observer_spectral_radius) +
                       "), so its one-step prediction diverges; raise --block-rows");
  }
  return s;
}

Validation ValidateFir(const FirModel& fir, const Eigen::Ref<const Eigen::MatrixXd>& y,
                       const Eigen::Ref<const Eigen::MatrixXd>& u, int lags) {
  Validation v;
  const Eigen::MatrixXd yhat = SimulateFir(fir, u);
  v.free_run = yhat;
  v.free_run_fit_pct = FitPercent(y, yhat);
  v.one_step_fit_pct = v.free_run_fit_pct;
  v.first_sample = 0;
  v.free_run_note = "free-run: FIR from rest (u(k) = 0 for k < 0), all samples";
  v.one_step_note = "one-step: an FIR model has no output feedback, so it equals the free run";
  const Eigen::MatrixXd e = y - yhat;
  if (lags < e.rows()) v.whiteness = ResidualWhiteness(e, lags);
  return v;
}

FrfStageResult RunFrf(const Log& log, const IdentifyOptions& o, IdentifyOptions* used) {
  FrfStageResult s;
  s.frf = EstimateFrf(log.y.data, log.u.data, log.fs(), o.welch);
  used->welch.segment_length = s.frf.segment_length;
  const int taps = o.fir_taps > 0 ? o.fir_taps : static_cast<int>(s.frf.segment_length / 2);
  used->fir_taps = taps;
  s.fir = FirFromFrf(s.frf, taps);
  return s;
}

// The identified model's validation on `data` (the validation part, or another log).
Validation ValidateResult(const IdentifyResult& r, const Log& data) {
  const int lags = r.options.whiteness_lags;
  if (r.clearbox) return ValidateArx(r.clearbox->corrupted.model, data.y.data, data.u.data, lags);
  if (r.okid) {
    return ValidateStateSpace(r.okid->okid.model, r.okid->okid.observer_gain, data.y.data,
                              data.u.data, lags);
  }
  if (r.subspace) {
    return ValidateStateSpace(r.subspace->subspace.model, r.subspace->subspace.observer_gain,
                              data.y.data, data.u.data, lags);
  }
  return ValidateFir(r.frf->fir, data.y.data, data.u.data, lags);
}

Validation* StoredValidation(IdentifyResult* r) {
  if (r->clearbox) return &r->clearbox->validation;
  if (r->okid) return &r->okid->validation;
  if (r->subspace) return &r->subspace->validation;
  return &r->frf->validation;
}

// Per output, the mean of the multiple coherence over the bins where it is defined (NaN if none).
Eigen::VectorXd MeanCoherence(const FrfEstimate& frf) {
  Eigen::VectorXd mean(frf.coherence.cols());
  for (Eigen::Index c = 0; c < frf.coherence.cols(); ++c) {
    double sum = 0.0;
    int n = 0;
    for (Eigen::Index k = 0; k < frf.coherence.rows(); ++k) {
      if (std::isfinite(frf.coherence(k, c))) {
        sum += frf.coherence(k, c);
        ++n;
      }
    }
    mean(c) = n > 0 ? sum / n : std::nan("");
  }
  return mean;
}

nlohmann::json VectorJson(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    j.push_back(std::isfinite(v(i)) ? nlohmann::json(v(i)) : nlohmann::json(nullptr));
  }
  return j;
}

nlohmann::json ValidationJson(const Validation& v, const std::vector<std::string>& outputs) {
  nlohmann::json per = nlohmann::json::array();
  for (size_t c = 0; c < outputs.size(); ++c) {
    nlohmann::json e = {{"output", outputs[c]}};
    const Eigen::Index i = static_cast<Eigen::Index>(c);
    auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
    e["one_step_fit_pct"] = i < v.one_step_fit_pct.size() ? num(v.one_step_fit_pct(i)) : nullptr;
    e["free_run_fit_pct"] = i < v.free_run_fit_pct.size() ? num(v.free_run_fit_pct(i)) : nullptr;
    if (i < static_cast<Eigen::Index>(v.whiteness.white.size())) {
      e["residual_white"] = static_cast<bool>(v.whiteness.white[c]);
      e["residual_max_autocorrelation"] = v.whiteness.max_abs(i);
    }
    per.push_back(e);
  }
  return {{"outputs", per},
          {"one_step", v.one_step_note},
          {"free_run", v.free_run_note},
          {"first_sample", v.first_sample},
          {"one_step_diverged_at_sample", v.one_step_diverged_at >= 0
                                              ? nlohmann::json(v.one_step_diverged_at)
                                              : nlohmann::json(nullptr)},
          {"free_run_diverged_at_sample", v.free_run_diverged_at >= 0
                                              ? nlohmann::json(v.free_run_diverged_at)
                                              : nlohmann::json(nullptr)},
          {"whiteness_lags", v.whiteness.lags},
          {"whiteness_band", v.whiteness.band}};
}

std::string FitTable(const Validation& v, const std::vector<std::string>& outputs) {
  std::ostringstream s;
  size_t w = 6;
  for (const auto& n : outputs) w = std::max(w, n.size());
  char line[256];
  std::snprintf(line, sizeof line, "  %-*s  %10s  %10s  %s\n", static_cast<int>(w), "output",
                "one-step %", "free-run %", "residual");
  s << line;
  for (size_t c = 0; c < outputs.size(); ++c) {
    const Eigen::Index i = static_cast<Eigen::Index>(c);
    const bool has_w = c < v.whiteness.white.size();
    auto pct = [](double x) {
      char b[32];
      if (std::isfinite(x)) {
        std::snprintf(b, sizeof b, "%10.2f", x);
      } else {
        std::snprintf(b, sizeof b, "%10s", "n/a");
      }
      return std::string(b);
    };
    const std::string free_run =
        v.free_run_diverged_at >= 0 ? std::string("  diverged") : pct(v.free_run_fit_pct(i));
    std::snprintf(line, sizeof line, "  %-*s  %s  %s  %s\n", static_cast<int>(w),
                  outputs[c].c_str(),
                  v.one_step_diverged_at >= 0 ? "  diverged" : pct(v.one_step_fit_pct(i)).c_str(),
                  free_run.c_str(), has_w ? (v.whiteness.white[c] ? "white" : "not white") : "-");
    s << line;
  }
  s << "  " << v.one_step_note << "\n  " << v.free_run_note << "\n";
  return s.str();
}

// A candidate's figures from its validation on the validation part.
void Score(const Validation& v, OrderCandidate* c) {
  c->free_run_fit_pct = v.free_run_fit_pct;
  c->one_step_fit_pct = v.one_step_fit_pct;
  c->diverged = v.free_run_diverged_at >= 0;
}

// Scores the candidate orders 1 .. count with `score` (which fills in everything but `order`; an
// Error it throws is the candidate's failure), with progress, and makes the choice.
void RunCandidates(int count, bool progress, OrderSelection* sel,
                   const std::function<void(OrderCandidate*)>& score) {
  Progress step("identify --order auto", count, progress);
  for (int order = 1; order <= count; ++order) {
    OrderCandidate c;
    c.order = order;
    try {
      score(&c);
    } catch (const Error& e) {
      c.failure = e.what();
    }
    sel->candidates.push_back(std::move(c));
    step.Update(order);
  }
  step.Finish();
  ChooseOrder(sel);
}

// --input-delay auto: the nk in 1 .. kMaxInputDelay with the lowest one-step residual of
// arx(na, nb, nk) on the estimation part (na = the order given, or 4 when it is chosen later).
constexpr int kMaxInputDelay = 10;

int EstimateInputDelay(const Log& est, const IdentifyOptions& o, std::vector<double>* residuals) {
  int best = 1;
  double best_ss = std::numeric_limits<double>::infinity();
  for (int nk = 1; nk <= kMaxInputDelay; ++nk) {
    ArxOptions ao;
    ao.order = o.order > 0 ? o.order : 4;
    ao.plant_order_bound = o.plant_order_bound;
    ao.disturbance_frequency_bound = o.tone_bound;
    ao.input_order = o.input_order;
    ao.input_delay = nk;
    ao.solver = o.solver;
    double ss = std::numeric_limits<double>::quiet_NaN();
    try {
      ss = FitArx(est.y.data, est.u.data, 1.0 / est.fs(), ao).residual_rms.squaredNorm();
    } catch (const Error&) {
      // An nk the record cannot support (too few samples) is not a candidate.
    }
    residuals->push_back(ss);
    if (ss < best_ss) {
      best_ss = ss;
      best = nk;
    }
  }
  return best;
}

// --order auto for the clear box: ARX orders 1 .. p_max on the estimation part.
OrderSelection SelectArxOrder(const Log& est, const Log& val, const IdentifyOptions& o,
                              bool progress) {
  const Eigen::Index q = est.y.channels(), m = est.u.channels();
  int p_hi = o.max_order;
  if (p_hi == 0) {
    ArxOptions ao;
    ao.plant_order_bound = o.plant_order_bound;
    ao.disturbance_frequency_bound = o.tone_bound;
    p_hi = o.plant_order_bound >= 1 ? 2 * DefaultArxOrder(ao, q) : 20;
  }
  // Twice as many equations as unknowns per output on the estimation part, and room for the
  // residual whiteness lags on the validation part.
  const Eigen::Index by_est = est.samples() / (1 + 2 * (q + m));
  const Eigen::Index by_val = val.samples() - o.whiteness_lags - 2;
  p_hi = static_cast<int>(std::min<Eigen::Index>({p_hi, by_est, by_val}));
  if (p_hi < 1) {
    throw UsageError("--order auto: the estimation part (" + std::to_string(est.samples()) +
                     " samples) and validation part (" + std::to_string(val.samples()) +
                     ") are too short for even ARX order 1 with " + std::to_string(q) +
                     " outputs and " + std::to_string(m) + " inputs (need about " +
                     std::to_string(1 + 2 * (q + m)) + " and " +
                     std::to_string(o.whiteness_lags + 3) + " samples)");
  }
  OrderSelection sel;
  sel.what = "ARX order p";
  sel.one_step_score = m == 0;
  sel.criterion = std::string("ARX order p = 1 .. ") + std::to_string(p_hi) +
                  " fitted on the estimation part, chosen by the mean " +
                  (sel.one_step_score ? "one-step" : "free-run") +
                  " fit on the validation part; AIC decides among fits within " +
                  ShortNumber(kOrderTiePct) + " point of the best";
  ModesOptions mo;
  mo.damping_threshold = o.damping_threshold;
  RunCandidates(p_hi, progress, &sel, [&](OrderCandidate* c) {
    const int p = c->order;
    const Eigen::Index nb = m == 0 ? 0 : (o.input_order > 0 ? o.input_order : p);
    c->parameters = static_cast<int>(q * (p * q + nb * m));
    ArxOptions ao;
    ao.order = p;
    ao.input_order = o.input_order;
    ao.input_delay = o.input_delay;
    ao.solver = o.solver;
    const ArxFit fit = FitArx(est.y.data, est.u.data, 1.0 / est.fs(), ao);
    c->aic = Aic(fit.residual_rms, fit.equations * q, c->parameters);
    c->spectral_radius = PlantSpectralRadius(DecomposeModes(ArxCanonical(fit.model), mo));
    Score(ValidateArx(fit.model, val.y.data, val.u.data, o.whiteness_lags), c);
  });
  return sel;
}

// A state-space model and its predictor gain, as a candidate of the order selection.
struct FittedStateSpace {
  StateSpace model;
  Eigen::MatrixXd gain;
};

// --order auto for the state-space methods: orders n = 1 .. n_hi, each fitted by `fit`.
OrderSelection SelectStateSpaceOrder(const Log& est, const Log& val, const IdentifyOptions& o,
                                     bool progress, const std::string& label, int n_hi,
                                     const std::function<FittedStateSpace(int)>& fit) {
  const Eigen::Index q = est.y.channels(), m = est.u.channels();
  n_hi = static_cast<int>(std::min<Eigen::Index>(n_hi, val.samples() - o.whiteness_lags - 1));
  if (n_hi < 1) {
    throw UsageError("--order auto: the validation part (" + std::to_string(val.samples()) +
                     " samples) is too short: it needs more than " +
                     std::to_string(o.whiteness_lags + 1));
  }
  OrderSelection sel;
  sel.what = "state-space order n";
  sel.criterion = label + " order n = 1 .. " + std::to_string(n_hi) +
                  " on the estimation part, chosen by the mean free-run fit on the validation "
                  "part; AIC decides among fits within " +
                  ShortNumber(kOrderTiePct) + " point of the best";
  RunCandidates(n_hi, progress, &sel, [&](OrderCandidate* c) {
    // A, B, C, D and K of an innovation-form model up to a change of basis.
    c->parameters = static_cast<int>(c->order * (m + 2 * q) + q * m);
    const FittedStateSpace r = fit(c->order);
    c->spectral_radius = r.model.A.eigenvalues().cwiseAbs().maxCoeff();
    const Validation on_est =
        ValidateStateSpace(r.model, r.gain, est.y.data, est.u.data, o.whiteness_lags);
    c->aic = Aic(ResidualRmsFromFit(on_est.one_step_fit_pct, est.y.data), est.samples() * q,
                 c->parameters);
    Score(ValidateStateSpace(r.model, r.gain, val.y.data, val.u.data, o.whiteness_lags), c);
  });
  return sel;
}

// --order auto for OKID: ERA orders n = 1 .. n_max, the observer order from n_max.
OrderSelection SelectOkidOrder(const Log& est, const Log& val, const IdentifyOptions& o,
                               bool progress) {
  const int n_hi =
      o.max_order > 0 ? o.max_order : (o.plant_order_bound > 0 ? o.plant_order_bound : 10);
  return SelectStateSpaceOrder(est, val, o, progress, "OKID/ERA", n_hi, [&](int n) {
    OkidOptions ok;
    ok.plant_order_bound = n_hi;
    ok.order = n;
    ok.solver = o.solver;
    const OkidResult r = IdentifyOkid(est.y.data, est.u.data, 1.0 / est.fs(), ok);
    return FittedStateSpace{r.model, r.observer_gain};
  });
}

// --order auto for n4sid: orders n = 1 .. n_max at the given block rows, at most (s - 1) q.
OrderSelection SelectSubspaceOrder(const Log& est, const Log& val, const IdentifyOptions& o,
                                   bool progress) {
  const int by_rows = (o.block_rows - 1) * static_cast<int>(est.y.channels());
  const int n_hi =
      std::min(by_rows, o.max_order > 0 ? o.max_order
                                        : (o.plant_order_bound > 0 ? o.plant_order_bound : 10));
  return SelectStateSpaceOrder(est, val, o, progress, "n4sid", n_hi, [&](int n) {
    SubspaceOptions so;
    so.block_rows = o.block_rows;
    so.order = n;
    const SubspaceResult r = IdentifySubspace(est.u.data, est.y.data, 1.0 / est.fs(), so);
    return FittedStateSpace{r.model, r.observer_gain};
  });
}

std::string OrderTable(const OrderSelection& sel) {
  std::ostringstream s;
  char line[256];
  s << "order selection (--order auto): " << sel.criterion << "\n";
  std::snprintf(line, sizeof line, "  %5s  %6s  %10s  %10s  %12s  %8s\n", "order", "params",
                "free-run %", "one-step %", "AIC", "radius");
  s << line;
  for (const OrderCandidate& c : sel.candidates) {
    if (!c.failure.empty()) {
      std::snprintf(line, sizeof line, "  %5d  %6d  failed: ", c.order, c.parameters);
      s << line << c.failure << "\n";
      continue;
    }
    auto pct = [](const Eigen::VectorXd& v) {
      char b[32];
      const double x = v.size() > 0 ? v.mean() : std::nan("");
      std::snprintf(b, sizeof b, "%10.2f", x);
      return std::string(std::isfinite(x) ? b : "       n/a");
    };
    std::snprintf(line, sizeof line, "  %5d  %6d  %10s  %10s  %12.5g  %8.4f  %s\n", c.order,
                  c.parameters, c.diverged ? "  diverged" : pct(c.free_run_fit_pct).c_str(),
                  pct(c.one_step_fit_pct).c_str(), c.aic, c.spectral_radius,
                  c.chosen ? "<- chosen" : (c.spectral_radius >= 1.0 ? "unstable" : ""));
    s << line;
  }
  return s.str();
}

nlohmann::json OrderJson(const OrderSelection& sel) {
  nlohmann::json candidates = nlohmann::json::array();
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  auto mean = [&num](const Eigen::VectorXd& v) {
    return v.size() > 0 ? num(v.mean()) : nlohmann::json();
  };
  for (const OrderCandidate& c : sel.candidates) {
    candidates.push_back({{"order", c.order},
                          {"parameters", c.parameters},
                          {"free_run_fit_pct", mean(c.free_run_fit_pct)},
                          {"one_step_fit_pct", mean(c.one_step_fit_pct)},
                          {"aic", num(c.aic)},
                          {"spectral_radius", c.spectral_radius},
                          {"diverged", c.diverged},
                          {"eligible", c.eligible},
                          {"chosen", c.chosen},
                          {"failure", c.failure}});
  }
  return {{"what", sel.what},
          {"criterion", sel.criterion},
          {"score", sel.one_step_score ? "one-step" : "free-run"},
          {"chosen", sel.chosen},
          {"candidates", candidates}};
}

// Indexed by IdentifyMethod.
constexpr const char* kIdentifyMethodNames[] = {"clearbox", "okid", "frf", "n4sid"};
static_assert(std::size(kIdentifyMethodNames) == EnumCount<IdentifyMethod>::value);

// Indexed by ArxSolver.
constexpr const char* kArxSolverNames[] = {"cholesky", "qr", "auto"};
static_assert(std::size(kArxSolverNames) == EnumCount<ArxSolver>::value);

}  // namespace

std::string ToString(IdentifyMethod method) { return NameAt(kIdentifyMethodNames, method, "?"); }

IdentifyMethod IdentifyMethodFromString(const std::string& name, const std::string& option) {
  if (const auto method = ValueNamed<IdentifyMethod>(kIdentifyMethodNames, name)) return *method;
  throw UsageError(option + ": unknown method '" + name + "'; expected clearbox, okid or frf");
}

std::string ToString(ArxSolver solver) { return NameAt(kArxSolverNames, solver, "?"); }

ArxSolver ArxSolverFromString(const std::string& name, const std::string& option) {
  if (const auto solver = ValueNamed<ArxSolver>(kArxSolverNames, name)) return *solver;
  throw UsageError(option + ": unknown solver '" + name + "'; expected auto, cholesky or qr");
}

bool IdentifyOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    *why = m;
    return false;
  };
  if (order < 0)
    return fail("--order must be >= 1 (or 0 = automatic), got " + std::to_string(order));
  if (plant_order_bound < 0) {
    return fail("--plant-order must be >= 1, got " + std::to_string(plant_order_bound));
  }
  if (tone_bound < 0) return fail("--tones must be >= 0, got " + std::to_string(tone_bound));
  if (automatic_order && method == IdentifyMethod::kFrf) {
    return fail("--order auto: frf has no model order to choose (its FIR length is --fir-taps)");
  }
  if (method == IdentifyMethod::kN4sid && order != 0 && !automatic_order) {
    return fail(
        "--order is the clear box ARX / OKID observer order; n4sid takes its state order "
        "from --model-order (or --order auto)");
  }
  if (method == IdentifyMethod::kN4sid && block_rows < 2) {
    return fail("--block-rows must be >= 2, got " + std::to_string(block_rows));
  }
  if (method != IdentifyMethod::kFrf && method != IdentifyMethod::kN4sid && order == 0 &&
      plant_order_bound < 1 && !automatic_order) {
    return fail("--order or --plant-order is needed: the " + ToString(method) +
                " order is chosen from an upper bound on the plant order (eq. 10), or give "
                "--order auto to choose it by validation");
  }
  if (max_order < 0) return fail("max_order must be >= 0, got " + std::to_string(max_order));
  if (!(highpass_hz >= 0.0)) {
    return fail("--highpass must be a cut-off > 0 Hz (or 0 = off), got " +
                ShortNumber(highpass_hz));
  }
  if (method == IdentifyMethod::kClearBox && !disturbance_frequencies_hz.empty()) {
    return fail(
        "--disturbance-frequencies: the clear box identifies the disturbance's tones itself; the "
        "option is for okid, n4sid and frf");
  }
  if (input_order < 0) {
    return fail("--input-order must be >= 1 (or 0 = the ARX order), got " +
                std::to_string(input_order));
  }
  if (input_delay < 1 && !automatic_delay) {
    return fail("--input-delay must be >= 1 sample (or auto), got " + std::to_string(input_delay));
  }
  if (method != IdentifyMethod::kClearBox &&
      (input_order != 0 || input_delay != 1 || automatic_delay)) {
    return fail("--input-order and --input-delay shape the clear box's ARX; method " +
                ToString(method) + " has no such part");
  }
  if (!(damping_threshold > 0.0 && damping_threshold <= 1.0)) {
    return fail("--damping-threshold must be in (0, 1] (a damping ratio) or 'auto', got " +
                ShortNumber(damping_threshold));
  }
  if (model_order < 0) {
    return fail("--model-order must be >= 1 (or 0 = from the singular values), got " +
                std::to_string(model_order));
  }
  if (fir_taps < 0) return fail("--fir-taps must be >= 1, got " + std::to_string(fir_taps));
  if (welch.segment_length < 0 || welch.segment_length == 1) {
    return fail("--segment-length must be >= 2 samples, got " +
                std::to_string(welch.segment_length));
  }
  if (!(welch.overlap >= 0.0 && welch.overlap < 1.0)) {
    return fail("--overlap must be in [0, 1), got " + ShortNumber(welch.overlap));
  }
  if (whiteness_lags < 1) {
    return fail("whiteness_lags must be >= 1, got " + std::to_string(whiteness_lags));
  }
  if (tone_fit.max_iterations < 1) {
    return fail("tone_max_iterations must be >= 1, got " + std::to_string(tone_fit.max_iterations));
  }
  return true;
}

IdentifyResult Identify(const Log& log, const IdentifyOptions& options, bool progress_on) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError("identify: " + why);
  CheckLogForMethod(log, options.method);
  const Eigen::Index n = log.samples();
  // --order auto needs a validation part apart from the estimation part: by default the first
  // 2/3 estimate and the last 1/3 validate; a given estimation part leaves the rest.
  const Eigen::Index two_thirds = 2 * n / 3;
  if (options.automatic_order && two_thirds < 2 && options.estimate.empty()) {
    throw UsageError("--order auto: the record (" + std::to_string(n) +
                     " samples) is too short to split into estimation and validation parts");
  }
  const Part est = ResolvePart(options.estimate, "--estimate", log.fs(), n,
                               options.automatic_order ? Part{0, two_thirds} : Part{0, n});
  Part rest = est;
  if (options.automatic_order) {
    const Eigen::Index end = est.first + est.count;
    rest = end < n ? Part{end, n - end} : Part{0, est.first};
    if (rest.count < 2 && options.validate_on.empty()) {
      throw UsageError("--order auto: --estimate " + options.estimate +
                       " leaves no validation part; give --validate-on T0:T1");
    }
  }
  const Part val = ResolvePart(options.validate_on, "--validate-on", log.fs(), n, rest);
  if (options.detrend == DetrendKind::kLinear && est.count < 2) {
    throw UsageError("--detrend linear: the estimation part holds " + std::to_string(est.count) +
                     " sample(s); a line needs at least 2");
  }
  IdentifyResult r;
  r.method = options.method;
  r.options = options;
  r.fs = log.fs();
  r.samples = log.samples();
  r.input_names = log.u.names;
  r.input_units = log.u.units;
  r.output_names = log.y.names;
  r.output_units = log.y.units;
  CheckRecord(log, options, &r);

  // Detrend the whole record with the trend of the estimation part.
  IdentifyPreprocessing& pre = r.preprocessing;
  pre.detrend = options.detrend;
  pre.estimate_first = est.first;
  pre.estimate_count = est.count;
  pre.validate_first = val.first;
  pre.validate_count = val.count;
  Log work;
  work.u = log.u;
  work.y = log.y;
  pre.u_trend = FitTrend(log.u.data, options.detrend, log.fs(), est.first, est.count);
  pre.y_trend = FitTrend(log.y.data, options.detrend, log.fs(), est.first, est.count);
  RemoveTrend(pre.u_trend, log.fs(), 0, work.u.data);
  RemoveTrend(pre.y_trend, log.fs(), 0, work.y.data);
  pre.highpass_hz = options.highpass_hz;
  if (options.highpass_hz > 0.0) {
    HighPassZeroPhase(options.highpass_hz, log.fs(), work.u.data);
    HighPassZeroPhase(options.highpass_hz, log.fs(), work.y.data);
  }
  RemoveDisturbanceTones(options.disturbance_frequencies_hz, log.fs(), est, &work, &pre);
  const Log estimation = Slice(work, est);
  const Log validation = Slice(work, val);

  IdentifyOptions chosen = options;
  try {
    if (options.automatic_delay && options.method == IdentifyMethod::kClearBox &&
        estimation.u.channels() > 0) {
      std::vector<double> residuals;
      chosen.input_delay = EstimateInputDelay(estimation, options, &residuals);
      chosen.automatic_delay = false;
      r.options.input_delay = chosen.input_delay;
      r.options.automatic_delay = false;
      std::string list;
      for (size_t i = 0; i < residuals.size(); ++i) {
        list += (i ? ", " : "") + ShortNumber(residuals[i], 4);
      }
      r.notes.push_back("input delay nk = " + std::to_string(chosen.input_delay) +
                        " samples (--input-delay auto: lowest one-step residual sum of squares "
                        "over nk = 1.." +
                        std::to_string(kMaxInputDelay) + ": " + list + ")");
    }
    if (options.automatic_order) {
      if (options.method == IdentifyMethod::kOkid) {
        r.order_selection = SelectOkidOrder(estimation, validation, options, progress_on);
        chosen.model_order = r.order_selection->chosen;
        chosen.plant_order_bound = static_cast<int>(r.order_selection->candidates.size());
        chosen.order = 0;
      } else if (options.method == IdentifyMethod::kN4sid) {
        r.order_selection = SelectSubspaceOrder(estimation, validation, options, progress_on);
        chosen.model_order = r.order_selection->chosen;
        chosen.order = 0;
      } else {
        r.order_selection = SelectArxOrder(estimation, validation, options, progress_on);
        chosen.order = r.order_selection->chosen;
      }
    }
    // The options as used: the order chosen is recorded as a number (provenance and --json), the
    // table of candidates in order_selection.
    r.options.automatic_order = false;
    Progress progress("identify " + ToString(options.method), 4, progress_on);
    switch (options.method) {
      case IdentifyMethod::kClearBox:
        r.clearbox = RunClearBox(estimation, chosen, &r, &progress, est.first);
        r.options.order = r.clearbox->corrupted.model.order();
        GuardStability(&r.clearbox->modes, &r);
        break;
      case IdentifyMethod::kOkid:
        r.okid = RunOkid(estimation, chosen, &r);
        r.options.order = r.okid->okid.observer_order;
        if (options.automatic_order) {
          r.options.model_order = r.okid->okid.order;
          r.options.plant_order_bound = chosen.plant_order_bound;
        }
        GuardStability(&r.okid->modes, &r);
        NoteLightlyDampedModes(r.okid->modes, &r);
        break;
      case IdentifyMethod::kFrf:
        r.frf = RunFrf(estimation, chosen, &r.options);
        break;
      case IdentifyMethod::kN4sid:
        r.subspace = RunSubspace(estimation, chosen, &r);
        if (options.automatic_order) {
          r.options.model_order = r.subspace->subspace.order;
          r.options.order = 0;
        }
        GuardStability(&r.subspace->modes, &r);
        NoteLightlyDampedModes(r.subspace->modes, &r);
        break;
    }
    Validation* v = StoredValidation(&r);
    *v = ValidateResult(r, validation);
    ToRecordSamples(val.first, val.count, n, v);
    NoteDivergence(*v, log.fs(), "", &r);
    r.evidence = ComputeModelEvidence(estimation, validation, &r);
    progress.Finish();
  } catch (const Error& e) {
    ExplainFailure(e, estimation);
  }
  return r;
}

void CrossValidate(const Log& other, const std::string& path, IdentifyResult* r) {
  if (other.u.names != r->input_names || other.y.names != r->output_names) {
    throw InputError(path +
                     ": --validate log has different channels from the identification "
                     "log (u and y channel names must match)");
  }
  if (other.fs() != r->fs) {
    throw InputError(path + ": --validate log is sampled at " + ShortNumber(other.fs()) +
                     " Hz, the identification log at " + ShortNumber(r->fs) + " Hz");
  }
  CrossValidation cv;
  cv.path = path;
  // The same trend as the identification log's (its time origin at that record's start): a
  // second record of the same rig sits on the same sensor offsets.
  Log detrended;
  detrended.u = other.u;
  detrended.y = other.y;
  RemoveTrend(r->preprocessing.u_trend, other.fs(), 0, detrended.u.data);
  RemoveTrend(r->preprocessing.y_trend, other.fs(), 0, detrended.y.data);
  if (r->preprocessing.highpass_hz > 0.0) {
    HighPassZeroPhase(r->preprocessing.highpass_hz, other.fs(), detrended.u.data);
    HighPassZeroPhase(r->preprocessing.highpass_hz, other.fs(), detrended.y.data);
  }
  // The disturbance's tones at the same frequencies, fitted on this record: its machinery runs
  // at the same speed, but not in phase with the first record's.
  IdentifyPreprocessing other_tones;
  RemoveDisturbanceTones(r->preprocessing.y_tones.frequencies_hz, other.fs(),
                         Part{0, other.samples()}, &detrended, &other_tones);
  cv.validation = ValidateResult(*r, detrended);
  NoteDivergence(cv.validation, other.fs(), path + ": ", r);
  r->cross_validation = std::move(cv);
}

namespace {

// ", disturbance tones 60, 120 Hz removed" for the brief report ("" when none).
std::string DisturbanceTonesText(const KnownTones& tones) {
  if (tones.frequencies_hz.empty()) return "";
  std::string list;
  for (std::size_t i = 0; i < tones.frequencies_hz.size(); ++i) {
    list += (i ? ", " : "") + ShortNumber(tones.frequencies_hz[i]);
  }
  return ", disturbance tones " + list + " Hz removed";
}

}  // namespace

std::string IdentifyResult::BriefReport() const {
  std::ostringstream s;
  char line[512];
  s << "identify " << ToString(method) << ": " << samples << " samples at " << ShortNumber(fs)
    << " Hz, " << input_names.size() << " inputs, " << output_names.size() << " outputs\n";
  const IdentifyPreprocessing& pre = preprocessing;
  s << "detrend " << ToString(pre.detrend)
    << (pre.highpass_hz > 0.0 ? ", high-pass " + ShortNumber(pre.highpass_hz) + " Hz" : "")
    << DisturbanceTonesText(pre.y_tones) << "; estimation on samples " << pre.estimate_first
    << " .. " << pre.estimate_first + pre.estimate_count - 1 << ", validation on samples "
    << pre.validate_first << " .. " << pre.validate_first + pre.validate_count - 1
    << (pre.validate_first == pre.estimate_first && pre.validate_count == pre.estimate_count
            ? " (the same: in-sample fits)"
            : "")
    << "\n";
  if (order_selection) s << OrderTable(*order_selection);
  if (clearbox) {
    const ClearBoxResult& cb = *clearbox;
    s << "ARX order " << cb.corrupted.model.order();
    if (cb.order_from_eq10 > 0) s << " (eq. 10 bound " << cb.order_from_eq10 << ")";
    s << ", " << (cb.corrupted.solver_used == ArxSolver::kQr ? "QR" : "Cholesky")
      << ", regressor condition " << ShortNumber(cb.corrupted.condition) << "\n";
    s << "damping threshold " << ShortNumber(cb.modes.threshold_used)
      << (options.automatic_threshold ? " (automatic)" : "") << "; largest-gap suggestion "
      << (std::isnan(cb.modes.suggested_threshold) ? std::string("none")
                                                   : ShortNumber(cb.modes.suggested_threshold))
      << "\n";
    std::snprintf(line, sizeof line, "  %4s  %12s  %12s  %12s  %s\n", "mode", "freq (Hz)",
                  "damping", "magnitude", "disturbance");
    s << line;
    int index = 0;
    for (const Mode& m : cb.modes.modes) {
      if (!Listed(m)) continue;
      ++index;
      std::snprintf(line, sizeof line, "  %4d  %12.4f  %12.4e  %12.4e  %s\n", index, m.frequency_hz,
                    m.damping_ratio, m.magnitude, m.disturbance ? "yes" : "");
      s << line;
    }
    s << "disturbance-free model: removed " << cb.disturbance_free.removed_modes
      << " eigenvalues; eta RMS";
    const Eigen::VectorXd eta_rms = cb.eta.Rms();
    for (Eigen::Index c = 0; c < eta_rms.size(); ++c) s << " " << ShortNumber(eta_rms(c));
    s << "\n";
    if (cb.tones) {
      s << "tones (Ceres fit on eta; amplitude at the sensors):\n";
      for (size_t t = 0; t < cb.tones->tones.size(); ++t) {
        const ToneEstimate& e = cb.tones->tones[t];
        std::snprintf(line, sizeof line, "  %.6f +- %.2g Hz%s  amplitude", e.frequency_hz,
                      e.frequency_se_hz, e.converged ? "" : " (not converged)");
        s << line;
        for (Eigen::Index c = 0; c < cb.sensor_tones[t].amplitude.size(); ++c) {
          s << " " << ShortNumber(cb.sensor_tones[t].amplitude(c));
        }
        s << "\n";
      }
    }
    s << FitTable(cb.validation, output_names);
  }
  if (okid) {
    const OkidResult& o = okid->okid;
    s << "OKID observer order " << o.observer_order << "; ERA order " << o.order << " ("
      << o.order_rule << ")\n  Hankel singular values:";
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(o.singular_values.size(), 12); ++i) {
      s << " " << ShortNumber(o.singular_values(i));
    }
    if (o.singular_values.size() > 12) s << " ...";
    s << "\n";
    const ModalDecomposition& md = okid->modes;
    std::snprintf(line, sizeof line, "  %4s  %12s  %12s\n", "mode", "freq (Hz)", "damping");
    s << line;
    int index = 0;
    for (const Mode& m : md.modes) {
      if (!Listed(m)) continue;
      std::snprintf(line, sizeof line, "  %4d  %12.4f  %12.4e\n", ++index, m.frequency_hz,
                    m.damping_ratio);
      s << line;
    }
    s << FitTable(okid->validation, output_names);
  }
  if (subspace) {
    const SubspaceResult& o = subspace->subspace;
    s << "n4sid: " << o.block_rows << " block rows; order " << o.order << " (" << o.order_rule
      << ")\n  singular values:";
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(o.singular_values.size(), 12); ++i) {
      s << " " << ShortNumber(o.singular_values(i));
    }
    if (o.singular_values.size() > 12) s << " ...";
    s << "\n  input condition " << ShortNumber(o.input_condition) << ", B/D regressor condition "
      << ShortNumber(o.regressor_condition) << ", predictor spectral radius "
      << ShortNumber(o.observer_spectral_radius) << " (gain: " << o.gain_method << ")\n";
    std::snprintf(line, sizeof line, "  %4s  %12s  %12s\n", "mode", "freq (Hz)", "damping");
    s << line;
    int index = 0;
    for (const Mode& m : subspace->modes.modes) {
      if (!Listed(m)) continue;
      std::snprintf(line, sizeof line, "  %4d  %12.4f  %12.4e\n", ++index, m.frequency_hz,
                    m.damping_ratio);
      s << line;
    }
    s << FitTable(subspace->validation, output_names);
  }
  if (frf) {
    const FrfStageResult& f = *frf;
    s << "FRF: " << f.frf.segments << " segments of " << f.frf.segment_length << " samples ("
      << ShortNumber(fs / static_cast<double>(f.frf.segment_length)) << " Hz resolution), "
      << ToString(options.welch.window) << " window, overlap " << ShortNumber(options.welch.overlap)
      << "\n  mean multiple coherence per output:";
    const Eigen::VectorXd coherence = MeanCoherence(f.frf);
    for (Eigen::Index c = 0; c < coherence.size(); ++c) s << " " << ShortNumber(coherence(c));
    s << "\nFIR: " << f.fir.length() << " taps; largest truncation error "
      << ShortNumber(f.fir.truncation_error.maxCoeff()) << " (energy fraction left out)\n";
    s << FitTable(f.validation, output_names);
  }
  if (cross_validation) {
    s << "on " << cross_validation->path << ":\n"
      << FitTable(cross_validation->validation, output_names);
  }
  if (frequency_points) {
    const FrequencyPointEstimate& e = *frequency_points;
    s << "frequency-domain estimate at the controlled frequencies (" << e.blocks << " blocks of "
      << e.block_length << " samples):\n";
    for (size_t i = 0; i < e.frequency_hz.size(); ++i) {
      const double norm = e.response[i].norm();
      s << "  " << ShortNumber(e.frequency_hz[i]) << " Hz: |G|_F " << ShortNumber(norm, 4)
        << ", standard error " << ShortNumber(100 * e.standard_error[i].norm() / norm, 2) << " %";
      for (const auto& c : frequency_point_comparison) {
        s << "; " << c.model << " off by " << ShortNumber(100 * c.relative_error[i], 3) << " %";
      }
      s << "\n";
    }
  }
  for (const auto& n : notes) s << "note: " << n << "\n";
  return s.str();
}

nlohmann::json IdentifyResult::ToJson() const {
  nlohmann::json j;
  j["method"] = ToString(method);
  j["sample_rate_hz"] = fs;
  j["n_samples"] = samples;
  j["inputs"] = input_names;
  j["outputs"] = output_names;
  if (clearbox) {
    const ClearBoxResult& cb = *clearbox;
    nlohmann::json modes = nlohmann::json::array();
    for (const Mode& m : cb.modes.modes) {
      if (!Listed(m)) continue;
      modes.push_back(
          {{"frequency_hz", std::isfinite(m.frequency_hz) ? nlohmann::json(m.frequency_hz)
                                                          : nlohmann::json(nullptr)},
           {"damping_ratio", m.damping_ratio},
           {"magnitude", m.magnitude},
           {"disturbance", m.disturbance},
           {"z_real", m.z.real()},
           {"z_imag", m.z.imag()}});
    }
    nlohmann::json c = {{"order", cb.corrupted.model.order()},
                        {"input_order", options.input_order},
                        {"input_delay", options.input_delay},
                        {"order_eq10", cb.order_from_eq10},
                        {"solver", ToString(cb.corrupted.solver_used)},
                        {"condition", cb.corrupted.condition},
                        {"damping_threshold", cb.modes.threshold_used},
                        {"suggested_threshold", std::isnan(cb.modes.suggested_threshold)
                                                    ? nlohmann::json(nullptr)
                                                    : nlohmann::json(cb.modes.suggested_threshold)},
                        {"modes", modes},
                        {"removed_eigenvalues", cb.disturbance_free.removed_modes},
                        {"eta_rms", VectorJson(cb.eta.Rms())},
                        {"residual_rms", VectorJson(cb.corrupted.residual_rms)}};
    nlohmann::json tones = nlohmann::json::array();
    if (cb.tones) {
      for (size_t t = 0; t < cb.tones->tones.size(); ++t) {
        const ToneEstimate& e = cb.tones->tones[t];
        tones.push_back({{"start_hz", e.start_hz},
                         {"frequency_hz", e.frequency_hz},
                         {"frequency_se_hz", e.frequency_se_hz},
                         {"converged", e.converged},
                         {"eta_amplitude", VectorJson(e.amplitude)},
                         {"eta_phase_rad", VectorJson(e.phase_rad)},
                         {"sensor_amplitude", VectorJson(cb.sensor_tones[t].amplitude)},
                         {"sensor_phase_rad", VectorJson(cb.sensor_tones[t].phase_rad)}});
      }
    }
    c["tones"] = tones;
    j["clearbox"] = c;
    j["validation"] = ValidationJson(cb.validation, output_names);
  }
  if (okid) {
    const OkidResult& o = okid->okid;
    const ModalDecomposition& md = okid->modes;
    nlohmann::json modes = nlohmann::json::array();
    for (const Mode& m : md.modes) {
      if (!Listed(m)) continue;
      modes.push_back(nlohmann::json::object(
          {{"frequency_hz", std::isfinite(m.frequency_hz) ? nlohmann::json(m.frequency_hz)
                                                          : nlohmann::json(nullptr)},
           {"damping_ratio", m.damping_ratio}}));
    }
    j["okid"] = {{"observer_order", o.observer_order},
                 {"order", o.order},
                 {"observer_spectral_radius", o.observer_spectral_radius},
                 {"order_rule", o.order_rule},
                 {"singular_values", VectorJson(o.singular_values)},
                 {"condition", o.condition},
                 {"modes", modes}};
    j["validation"] = ValidationJson(okid->validation, output_names);
  }
  if (subspace) {
    const SubspaceResult& o = subspace->subspace;
    nlohmann::json modes = nlohmann::json::array();
    for (const Mode& m : subspace->modes.modes) {
      if (!Listed(m)) continue;
      modes.push_back(nlohmann::json::object(
          {{"frequency_hz", std::isfinite(m.frequency_hz) ? nlohmann::json(m.frequency_hz)
                                                          : nlohmann::json(nullptr)},
           {"damping_ratio", m.damping_ratio}}));
    }
    j["n4sid"] = {{"block_rows", o.block_rows},
                  {"order", o.order},
                  {"order_rule", o.order_rule},
                  {"singular_values", VectorJson(o.singular_values)},
                  {"input_condition", o.input_condition},
                  {"regressor_condition", o.regressor_condition},
                  {"observer_spectral_radius", o.observer_spectral_radius},
                  {"gain_method", o.gain_method},
                  {"modes", modes}};
    j["validation"] = ValidationJson(subspace->validation, output_names);
  }
  if (frf) {
    const FrfStageResult& f = *frf;
    j["frf"] = {{"segment_length", f.frf.segment_length},
                {"segments", f.frf.segments},
                {"resolution_hz", fs / static_cast<double>(f.frf.segment_length)},
                {"window", ToString(options.welch.window)},
                {"overlap", options.welch.overlap},
                {"mean_coherence", VectorJson(MeanCoherence(f.frf))},
                {"fir_taps", f.fir.length()},
                {"fir_max_truncation_error", f.fir.truncation_error.maxCoeff()}};
    j["validation"] = ValidationJson(f.validation, output_names);
  }
  if (cross_validation) {
    j["cross_validation"] = ValidationJson(cross_validation->validation, output_names);
    j["cross_validation"]["path"] = cross_validation->path;
  }
  if (order_selection) j["order_selection"] = OrderJson(*order_selection);
  j["plant_spectral_radius"] = plant_spectral_radius;
  j["unstable"] = unstable;
  const IdentifyPreprocessing& pre = preprocessing;
  nlohmann::json channels = nlohmann::json::array();
  auto add = [&channels](const std::vector<std::string>& names,
                         const std::vector<ChannelStats>& stats, const Trend& trend) {
    for (size_t c = 0; c < names.size() && c < stats.size(); ++c) {
      const Eigen::Index i = static_cast<Eigen::Index>(c);
      channels.push_back(
          {{"name", names[c]},
           {"mean", stats[c].mean},
           {"min", stats[c].min},
           {"max", stats[c].max},
           {"std", stats[c].std},
           {"drift", stats[c].drift},
           {"clipped", stats[c].clipped},
           {"offset_removed", i < trend.offset.size() ? trend.offset(i) : 0.0},
           {"slope_removed_per_s", i < trend.slope_per_s.size() ? trend.slope_per_s(i) : 0.0}});
    }
  };
  add(input_names, pre.u_stats, pre.u_trend);
  add(output_names, pre.y_stats, pre.y_trend);
  // The removed tones' amplitudes at the sensors (output unit), tone by tone.
  nlohmann::json removed = nlohmann::json::array();
  for (std::size_t i = 0; i < pre.y_tones.frequencies_hz.size(); ++i) {
    std::vector<double> amplitude;
    for (Eigen::Index c = 0; c < pre.y_tones.phasors.cols(); ++c) {
      amplitude.push_back(std::abs(pre.y_tones.phasors(static_cast<Eigen::Index>(i), c)));
    }
    removed.push_back(
        {{"frequency_hz", pre.y_tones.frequencies_hz[i]}, {"y_amplitude", amplitude}});
  }
  j["preprocessing"] = {
      {"detrend", ToString(pre.detrend)},       {"highpass_hz", pre.highpass_hz},
      {"disturbance_tones_removed", removed},   {"estimate_first_sample", pre.estimate_first},
      {"estimate_samples", pre.estimate_count}, {"validate_first_sample", pre.validate_first},
      {"validate_samples", pre.validate_count}, {"channels", channels}};
  if (frequency_points) {
    const FrequencyPointEstimate& e = *frequency_points;
    nlohmann::json fp = {
        {"frequency_hz", e.frequency_hz}, {"block_length", e.block_length}, {"blocks", e.blocks}};
    nlohmann::json se = nlohmann::json::array(), mag = nlohmann::json::array();
    for (size_t i = 0; i < e.frequency_hz.size(); ++i) {
      mag.push_back(e.response[i].norm());
      se.push_back(e.standard_error[i].norm() / e.response[i].norm());
    }
    fp["response_norm"] = mag;
    fp["relative_standard_error"] = se;
    nlohmann::json cmp = nlohmann::json::array();
    for (const auto& c : frequency_point_comparison) {
      cmp.push_back({{"model", c.model},
                     {"relative_error", c.relative_error},
                     {"normalised_error", c.normalised_error}});
    }
    fp["comparison"] = cmp;
    j["frequency_points"] = fp;
  }
  j["notes"] = notes;
  return j;
}

void AddFrequencyPoints(const Log& log, const std::vector<double>& frequencies_hz, bool given,
                        IdentifyResult* r) {
  std::vector<double> f = frequencies_hz;
  if (f.empty() && r->clearbox) {
    for (const auto& t : r->clearbox->sensor_tones) f.push_back(t.frequency_hz);
  }
  if (f.empty()) return;
  if (log.u.channels() == 0) {
    if (given) throw InputError("--frequencies: the log has no inputs to estimate G from");
    return;
  }
  const IdentifyPreprocessing& pre = r->preprocessing;
  const Eigen::Index first = pre.estimate_count > 0 ? pre.estimate_first : 0;
  const Eigen::Index count = pre.estimate_count > 0 ? pre.estimate_count : log.samples();
  try {
    r->frequency_points = EstimateFrequencyPoints(log.y.data.middleRows(first, count),
                                                  log.u.data.middleRows(first, count), r->fs, f);
  } catch (const Error& e) {
    if (given || e.kind() == ErrorKind::kUsage) throw;
    r->notes.push_back(std::string("no frequency-domain estimate at the fitted tones: ") +
                       e.what());
    return;
  }
  const FrequencyPointEstimate& e = *r->frequency_points;
  std::vector<std::pair<std::string, std::function<Eigen::MatrixXcd(double)>>> models;
  if (r->clearbox) {
    const ArxModel& free = r->clearbox->disturbance_free.model;
    models.emplace_back("disturbance-free ARX",
                        [&free](double hz) { return ArxFrequencyResponse(free, hz); });
  }
  if (r->okid) {
    const StateSpace& ss = r->okid->okid.model;
    models.emplace_back("state space", [&ss](double hz) { return FrequencyResponse(ss, hz); });
  }
  if (r->subspace) {
    const StateSpace& ss = r->subspace->subspace.model;
    models.emplace_back("state space", [&ss](double hz) { return FrequencyResponse(ss, hz); });
  }
  if (r->frf) {
    const FirModel& fir = r->frf->fir;
    models.emplace_back("FIR", [&fir](double hz) { return FirFrequencyResponse(fir, hz); });
  }
  for (const auto& [name, response] : models) {
    FrequencyPointComparison c;
    c.model = name;
    for (size_t i = 0; i < e.frequency_hz.size(); ++i) {
      Eigen::MatrixXcd g;
      try {
        g = response(e.frequency_hz[i]);
      } catch (const Error&) {  // a pole on the unit circle at f
        c.relative_error.push_back(std::nan(""));
        c.normalised_error.push_back(std::nan(""));
        continue;
      }
      const Eigen::MatrixXcd diff = g - e.response[i];
      c.relative_error.push_back(diff.norm() / e.response[i].norm());
      c.normalised_error.push_back(
          (diff.cwiseAbs().array() / e.standard_error[i].array()).maxCoeff());
    }
    r->frequency_point_comparison.push_back(std::move(c));
  }
}

IdentifyMemoryEstimate EstimateIdentifyMemory(const IdentifyOptions& o, Eigen::Index m,
                                              Eigen::Index q, Eigen::Index n) {
  constexpr double kDouble = sizeof(double);
  const double dm = static_cast<double>(m), dq = static_cast<double>(std::max<Eigen::Index>(q, 1));
  const double dn = static_cast<double>(n);
  const std::string record = std::to_string(n) + " samples, " + std::to_string(m) + " inputs, " +
                             std::to_string(q) + " outputs";
  IdentifyMemoryEstimate e;
  switch (o.method) {
    case IdentifyMethod::kClearBox: {
      // The largest order tried: the given one, the top of an automatic sweep, or eq. (10).
      double p = o.order;
      std::string option = "--order " + std::to_string(o.order);
      if (o.automatic_order) {
        p = o.max_order > 0 ? o.max_order : 20.0;
        option = "--order auto up to " + ShortNumber(p) + (o.max_order > 0 ? " (--max-order)" : "");
      } else if (o.order == 0) {
        p = std::ceil((o.plant_order_bound + 2.0 * o.tone_bound + 1.0) / dq);
        option = "the eq. (10) order " + ShortNumber(p) + " (--plant-order, --tones)";
      }
      const double nb = o.input_order > 0 ? o.input_order : p;
      const double r = p * dq + nb * dm;
      if (dn - p < r) return e;         // too few samples: FitArx says so, more precisely
      e.bytes = 2.0 * r * r * kDouble;  // Gram and its Cholesky factor
      if (o.solver != ArxSolver::kCholesky) e.bytes += std::max(0.0, dn - p) * r * kDouble;
      e.what =
          "identify: " + option + " (ARX with " + ShortNumber(r) + " regressors; " + record + ")";
      e.advice = o.solver != ArxSolver::kCholesky
                     ? "lower --order, or --solver cholesky, which does not store the regressor"
                     : "lower --order";
      break;
    }
    case IdentifyMethod::kOkid: {
      const double p = o.order > 0 ? o.order : std::max(10, o.plant_order_bound);
      const double r = p * (dm + dq) + dm;
      if (dn - p < r) return e;  // too few samples: IdentifyOkid says so
      e.bytes = 2.0 * r * r * kDouble;
      e.what = "identify: observer order " + ShortNumber(p) + " (--order; " + ShortNumber(r) +
               " regressors; " + record + ")";
      e.advice = "lower --order";
      break;
    }
    case IdentifyMethod::kN4sid: {
      const double rows = 2.0 * o.block_rows * (dm + dq);
      if (dn < rows) return e;  // too few samples for the block rows: IdentifySubspace says so
      e.bytes = 3.0 * rows * rows * kDouble;  // the Gram, its factor and an SVD's copy
      e.what = "identify: --block-rows " + std::to_string(o.block_rows) + " (" + ShortNumber(rows) +
               " stacked lags; " + record + ")";
      e.advice = "lower --block-rows";
      break;
    }
    case IdentifyMethod::kFrf: {
      const double l = o.welch.segment_length > 0 ? static_cast<double>(o.welch.segment_length)
                                                  : std::min(dn, 4096.0);
      if (l > dn) return e;  // a segment longer than the record: refused as such
      const double channels = dm + dq;
      e.bytes = channels * channels * (l / 2.0 + 1.0) * 2.0 * kDouble + channels * l * kDouble;
      e.what = "identify: --segment-length " + ShortNumber(l) + " (" + record + ")";
      e.advice = "shorten --segment-length";
      break;
    }
  }
  return e;
}

}  // namespace vibiso
