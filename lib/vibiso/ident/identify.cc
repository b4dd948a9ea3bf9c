#include "vibiso/ident/identify.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iterator>
#include <sstream>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/progress.h"
#include "vibiso/ident/canonical.h"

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

ClearBoxResult RunClearBox(const Log& log, const IdentifyOptions& o, IdentifyResult* r,
                           Progress* progress) {
  ClearBoxResult cb;
  const double dt = 1.0 / log.fs();
  const Eigen::Index q = log.y.channels();
  ArxOptions ao;
  ao.order = o.order;
  ao.plant_order_bound = o.plant_order_bound;
  ao.disturbance_frequency_bound = o.tone_bound;
  ao.solver = o.solver;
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
  progress->Update(3);
  const std::vector<double> starts = ToneStarts(cb.modes, log.fs());
  if (o.refine_tones && !starts.empty()) {
    cb.tones = FitTones(cb.eta.data, log.fs(), starts, o.tone_fit);
    cb.sensor_tones = ToSensors(*cb.tones, cb.disturbance_free.model, log.fs(), p);
    for (const ToneEstimate& t : cb.tones->tones) {
      if (!t.converged) {
        r->notes.push_back("tone fit started at " + ShortNumber(t.start_hz) +
                           " Hz did not converge (ended at " + ShortNumber(t.frequency_hz) +
                           " Hz); its modal estimate is the better figure");
      }
    }
  }
  progress->Update(4);
  cb.validation = ValidateArx(cb.corrupted.model, log.y.data, log.u.data, o.whiteness_lags);
  return cb;
}

OkidStageResult RunOkid(const Log& log, const IdentifyOptions& o, IdentifyResult* r) {
  OkidOptions ok;
  ok.observer_order = o.order;
  ok.plant_order_bound = o.plant_order_bound;
  ok.order = o.model_order;
  ok.solver = o.solver;
  OkidStageResult s;
  s.okid = IdentifyOkid(log.y.data, log.u.data, 1.0 / log.fs(), ok);
  s.modes = DecomposeModes(s.okid.model, ModesOptions{});
  s.validation = ValidateStateSpace(s.okid.model, s.okid.observer_gain, log.y.data, log.u.data,
                                    o.whiteness_lags);
  const StateSpace& m = s.okid.model;
  if (m.states() > 0) {
    const double model_radius = m.A.eigenvalues().cwiseAbs().maxCoeff();
    if (!(model_radius < 1.0)) {
      r->notes.push_back("the identified model is unstable (spectral radius " +
                         ShortNumber(model_radius) +
                         "), so its free run diverges: an undamped disturbance in the log or "
                         "noise at the truncation order; fix --model-order from the singular "
                         "values, or use --method clearbox on disturbance-corrupted logs");
    }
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
  s.modes = DecomposeModes(s.subspace.model, ModesOptions{});
  s.validation = ValidateStateSpace(s.subspace.model, s.subspace.observer_gain, log.y.data,
                                    log.u.data, o.whiteness_lags);
  const double model_radius = s.subspace.model.A.eigenvalues().cwiseAbs().maxCoeff();
  if (!(model_radius < 1.0)) {
    r->notes.push_back("the identified model is unstable (spectral radius " +
                       ShortNumber(model_radius) +
                       "), so its free run diverges; lower --model-order or raise --block-rows");
  }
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
  s.validation = ValidateFir(s.fir, log.y.data, log.u.data, o.whiteness_lags);
  return s;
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
    std::snprintf(line, sizeof line, "  %-*s  %s  %s  %s\n", static_cast<int>(w),
                  outputs[c].c_str(), pct(v.one_step_fit_pct(i)).c_str(),
                  pct(v.free_run_fit_pct(i)).c_str(),
                  has_w ? (v.whiteness.white[c] ? "white" : "not white") : "-");
    s << line;
  }
  s << "  " << v.one_step_note << "\n  " << v.free_run_note << "\n";
  return s.str();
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
  if (method == IdentifyMethod::kN4sid && order != 0) {
    return fail(
        "--order is the clear box ARX / OKID observer order; n4sid takes its state order "
        "from --model-order");
  }
  if (method == IdentifyMethod::kN4sid && block_rows < 2) {
    return fail("--block-rows must be >= 2, got " + std::to_string(block_rows));
  }
  if (method != IdentifyMethod::kFrf && method != IdentifyMethod::kN4sid && order == 0 &&
      plant_order_bound < 1) {
    return fail("--order or --plant-order is needed: the " + ToString(method) +
                " order is chosen from an upper bound on the plant order (eq. 10)");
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
  IdentifyResult r;
  r.method = options.method;
  r.options = options;
  r.fs = log.fs();
  r.samples = log.samples();
  r.input_names = log.u.names;
  r.input_units = log.u.units;
  r.output_names = log.y.names;
  r.output_units = log.y.units;
  Progress progress("identify " + ToString(options.method), 4, progress_on);
  switch (options.method) {
    case IdentifyMethod::kClearBox:
      r.clearbox = RunClearBox(log, options, &r, &progress);
      r.options.order = r.clearbox->corrupted.model.order();
      break;
    case IdentifyMethod::kOkid:
      r.okid = RunOkid(log, options, &r);
      r.options.order = r.okid->okid.observer_order;
      break;
    case IdentifyMethod::kFrf:
      r.frf = RunFrf(log, options, &r.options);
      break;
    case IdentifyMethod::kN4sid:
      r.subspace = RunSubspace(log, options, &r);
      break;
  }
  progress.Finish();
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
  const int lags = r->options.whiteness_lags;
  if (r->clearbox) {
    cv.validation = ValidateArx(r->clearbox->corrupted.model, other.y.data, other.u.data, lags);
  } else if (r->okid) {
    cv.validation = ValidateStateSpace(r->okid->okid.model, r->okid->okid.observer_gain,
                                       other.y.data, other.u.data, lags);
  } else if (r->subspace) {
    cv.validation =
        ValidateStateSpace(r->subspace->subspace.model, r->subspace->subspace.observer_gain,
                           other.y.data, other.u.data, lags);
  } else if (r->frf) {
    cv.validation = ValidateFir(r->frf->fir, other.y.data, other.u.data, lags);
  }
  r->cross_validation = std::move(cv);
}

std::string IdentifyResult::BriefReport() const {
  std::ostringstream s;
  char line[512];
  s << "identify " << ToString(method) << ": " << samples << " samples at " << ShortNumber(fs)
    << " Hz, " << input_names.size() << " inputs, " << output_names.size() << " outputs\n";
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
  for (const auto& n : notes) s << "note: " << n << "\n";
  return s.str();
}

nlohmann::json IdentifyResult::ToJson() const {
  nlohmann::json j;
  j["method"] = ToString(method);
  j["fs_hz"] = fs;
  j["samples"] = samples;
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
    j["okid"] = {
        {"observer_order", o.observer_order}, {"order", o.order},
        {"order_rule", o.order_rule},         {"singular_values", VectorJson(o.singular_values)},
        {"condition", o.condition},           {"modes", modes}};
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
  j["notes"] = notes;
  return j;
}

}  // namespace vibiso
