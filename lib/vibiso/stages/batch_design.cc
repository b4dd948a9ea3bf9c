#include "vibiso/stages/batch_design.h"

#include <cmath>
#include <complex>
#include <functional>
#include <utility>
#include <variant>

#include "vibiso/control/plant_fir.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/option_values.h"
#include "vibiso/stages/model_plant.h"

namespace vibiso {
namespace {

std::vector<double> DisturbanceFrequencies(const SynthesizeRequest& q, const ModelFile& mf,
                                           const std::string& method) {
  if (!q.frequencies_hz.empty()) return q.frequencies_hz;
  std::vector<double> f;
  for (const auto& t : mf.tones) f.push_back(t.frequency_hz);
  if (f.empty()) {
    throw InputError(q.model + ": " + method +
                     " needs the disturbance frequencies: the model has no fitted tones "
                     "(identify --method clearbox fits them); give --frequencies");
  }
  return f;
}

std::string Join(const std::vector<double>& v, const std::string& unit) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + ShortNumber(x);
  return s + " " + unit;
}

std::string Repetitions(double r) {
  return std::isfinite(r) ? std::to_string(static_cast<long long>(r)) : "never";
}

// Robust convergence (control/batch/robust_convergence.h) at every frequency the model file holds
// a measured response for: `design_at(i)` gives the model's G_i and the law's L_i. A note names
// the frequencies without a measurement, and each direction the verdict does not call robust.
void CheckRobustness(
    const ModelFile& mf, const std::vector<double>& freqs,
    const std::function<std::pair<Eigen::MatrixXcd, Eigen::MatrixXcd>(size_t)>& design_at,
    FeedforwardDesign* d, std::vector<std::string>* notes) {
  d->robust.clear();
  d->robust_source.clear();
  std::string missing;
  for (size_t i = 0; i < freqs.size(); ++i) {
    const int k = FrequencyPointIndex(mf, freqs[i]);
    if (k < 0) {
      missing += (missing.empty() ? "" : ", ") + ShortNumber(freqs[i]);
      continue;
    }
    const FrequencyPointEstimate& e = *mf.frequency_points;
    const auto [g, l] = design_at(i);
    d->robust.push_back(CheckRobustConvergence(freqs[i], g, l, e.response[static_cast<size_t>(k)],
                                               e.standard_error[static_cast<size_t>(k)]));
    d->robust_source = "the model file's frequency-domain estimate (" + std::to_string(e.blocks) +
                       " blocks of " + std::to_string(e.block_length) + " samples), " +
                       ShortNumber(kRobustConfidenceFactor) + " standard errors";
  }
  if (!missing.empty()) {
    notes->push_back("no robust-convergence verdict at " + missing +
                     " Hz: the model file has no measured response there (identify "
                     "--frequencies on a log with excitation)");
  }
  for (const RobustFrequency& r : d->robust) {
    for (size_t k = 0; k < r.directions.size(); ++k) {
      if (r.directions[k].verdict == RobustVerdict::kRobust) continue;
      notes->push_back(ToString(r.directions[k].verdict) + " at " + ShortNumber(r.frequency_hz) +
                       " Hz, direction " + std::to_string(k + 1) +
                       ": the measured model error (with its uncertainty) is not inside the "
                       "region the gain tolerates; the replay may diverge there");
    }
  }
}

}  // namespace

std::string RobustTable(const FeedforwardDesign& d) {
  if (d.robust.empty()) return "";
  std::string s = "robust convergence under the measured model error (" + d.robust_source + "):\n";
  for (const RobustFrequency& r : d.robust) {
    s += "robust at " + ShortNumber(r.frequency_hz) + " Hz: " + ToString(r.verdict) +
         "; spectral radius of I - G_measured L " + ShortNumber(r.measured_spectral_radius, 4) +
         ", U + U^H > 0 " + (r.hatonen_condition() ? "holds" : "fails") + " (min eigenvalue " +
         ShortNumber(2 * r.hermitian_part_min, 4) + ")\n";
    for (size_t k = 0; k < r.directions.size(); ++k) {
      s += "  direction " + std::to_string(k + 1) + ": " +
           DescribeRobustDirection(r.directions[k]) + "\n";
    }
  }
  return s;
}

nlohmann::json RobustJson(const FeedforwardDesign& d) {
  nlohmann::json a = nlohmann::json::array();
  for (const RobustFrequency& r : d.robust) {
    nlohmann::json dirs = nlohmann::json::array();
    for (const RobustDirection& x : r.directions) {
      dirs.push_back({{"robust_verdict", ToString(x.verdict)},
                      {"loop_gain", {x.loop_gain.real(), x.loop_gain.imag()}},
                      {"measured_error_gain_pct", 100.0 * (std::abs(x.measured_error) - 1.0)},
                      {"measured_error_phase_deg", std::arg(x.measured_error) * 180.0 / M_PI},
                      {"error_radius_pct", 100.0 * x.error_radius},
                      {"measured_contraction", x.measured_contraction},
                      {"robust_gain_margin_pct", x.gain_margin_pct},
                      {"robust_phase_margin_deg", x.phase_margin_deg}});
    }
    a.push_back({{"frequency_hz", r.frequency_hz},
                 {"robust_verdict", ToString(r.verdict)},
                 {"measured_spectral_radius", r.measured_spectral_radius},
                 {"hatonen_condition", r.hatonen_condition()},
                 {"hermitian_part_min", r.hermitian_part_min},
                 {"directions", dirs}});
  }
  return a;
}

std::string PredictionTable(const FeedforwardDesign& d) {
  std::string s;
  const bool adjoint = d.method() == FeedforwardMethod::kAdjoint;
  for (const auto& p : d.predictions) {
    const IterationAnalysis& it = p.iteration;
    s += "prediction at " + ShortNumber(p.frequency_hz) + " Hz: spectral radius " +
         ShortNumber(it.spectral_radius) + ", sigma_max(I - G L) " + ShortNumber(it.norm) + "\n";
    if (it.OutsideRange() > 0) {
      s += "  " + std::to_string(it.OutsideRange()) +
           " direction(s) outside range(G) (contraction 1): the residual there is the "
           "least-squares limit (I - G G^+) d; the others contract by at most " +
           ShortNumber(it.ControlledRadius()) + "\n";
    }
    const Eigen::Index q = it.contraction.size();
    const bool adjoint_eig = adjoint && p.plant_eigenvalues.size() == q;
    if (!adjoint_eig && q > 1 && it.contraction.maxCoeff() - it.contraction.minCoeff() < 1e-9) {
      s += "  all " + std::to_string(q) + " directions: contraction " +
           ShortNumber(it.contraction(0)) + " per repetition, -20 dB in " +
           Repetitions(it.repetitions_to_20db(0)) + ", -40 dB in " +
           Repetitions(it.repetitions_to_40db(0)) + "\n";
      continue;
    }
    for (Eigen::Index i = 0; i < it.contraction.size(); ++i) {
      s += "  direction " + std::to_string(i + 1) + ":";
      if (adjoint && p.plant_eigenvalues.size() == it.contraction.size()) {
        s += " lambda(G G^H) " + ShortNumber(p.plant_eigenvalues(i)) + ",";
      }
      s += " contraction " + ShortNumber(it.contraction(i)) + " per repetition, -20 dB in " +
           Repetitions(it.repetitions_to_20db(i)) + ", -40 dB in " +
           Repetitions(it.repetitions_to_40db(i)) + "\n";
    }
  }
  return s;
}

nlohmann::json PredictionJson(const FeedforwardDesign& d) {
  nlohmann::json a = nlohmann::json::array();
  auto vec = [](const Eigen::VectorXd& v) {
    nlohmann::json j = nlohmann::json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      j.push_back(std::isfinite(v(i)) ? nlohmann::json(v(i)) : nlohmann::json(nullptr));
    }
    return j;
  };
  for (const auto& p : d.predictions) {
    a.push_back({{"frequency_hz", p.frequency_hz},
                 {"spectral_radius", p.iteration.spectral_radius},
                 {"outside_range", p.iteration.OutsideRange()},
                 {"controlled_radius", p.iteration.ControlledRadius()},
                 {"norm", p.iteration.norm},
                 {"contraction", vec(p.iteration.contraction)},
                 {"repetitions_to_20db", vec(p.iteration.repetitions_to_20db)},
                 {"repetitions_to_40db", vec(p.iteration.repetitions_to_40db)},
                 {"plant_eigenvalues", vec(p.plant_eigenvalues)}});
  }
  return a;
}

nlohmann::json BatchDesignJson(const FeedforwardDesign& d) {
  nlohmann::json j;
  if (const auto* m = std::get_if<FrequencyDomainClearBoxDesign>(&d.method_design)) {
    const FrequencyDomainClearBoxOptions& o = m->options;
    j["frequencies_hz"] = o.frequencies_hz;
    j["batch"] = o.batch;
    j["settle"] = o.settle;
    j["law"] = ToString(o.learning.law);
    j["learning_gain"] = o.learning.gain;
    j["magnitude_floor"] = o.learning.magnitude_floor;
    j["allocation"] = ToString(o.allocation);
    j["u_max"] = std::vector<double>(o.u_max.data(), o.u_max.data() + o.u_max.size());
    j["plant_source"] = m->plant_response_source;
    j["model_scale"] = m->model_scale;
    j["model_delay"] = m->model_delay;
  } else if (const auto* m = std::get_if<AdjointRcDesign>(&d.method_design)) {
    const AdjointRcOptions& o = m->options;
    j["period"] = o.period;
    j["adjoint_gain"] = o.gain;
    j["taps"] = o.taps;
    j["form"] = ToString(o.form);
    j["plant_source"] = m->plant_fir_source;
    if (m->proposition1) {
      const Proposition1Check& p = *m->proposition1;
      j["proposition1"] = {{"sup_norm", p.sup_norm},
                           {"worst_frequency_hz", p.worst_frequency_hz},
                           {"gain_bound", p.gain_bound},
                           {"satisfied", p.satisfied}};
    }
    j["model_scale"] = m->model_scale;
    j["model_delay"] = m->model_delay;
  } else {
    return j;
  }
  j["prediction"] = PredictionJson(d);
  j["robust"] = RobustJson(d);
  j["robust_source"] = d.robust_source;
  return j;
}

Eigen::VectorXd ParseActuatorValues(const std::string& text, Eigen::Index m,
                                    const std::string& what) {
  return ParsePerChannel(text, m, what, false, true);
}

void DesignFrequencyDomainClearBox(const SynthesizeRequest& q, const ModelFile& mf,
                                   FeedforwardDesign* d, std::vector<std::string>* notes) {
  FrequencyDomainClearBoxDesign& m = d->method_design.emplace<FrequencyDomainClearBoxDesign>();
  FrequencyDomainClearBoxOptions& o = m.options;
  o.frequencies_hz = DisturbanceFrequencies(q, mf, "fdcb");
  if (q.batch) o.batch = *q.batch;
  if (q.settle) o.settle = *q.settle;
  LearningGainOptions& l = o.learning;
  if (q.law) l.law = *q.law;
  if (l.law == LearningLaw::kEq32) {
    // Eq. (32) as printed; a gamma or g0 the user gives still wins, and the design says so.
    l.gain = kEq32Gain;
    l.magnitude_floor = kEq32MagnitudeFloor;
    std::string given;
    if (q.learning_gain) given = "--learning-gain " + ShortNumber(*q.learning_gain);
    if (q.magnitude_floor) {
      given += (given.empty() ? "" : " and ") + std::string("--magnitude-floor ") +
               ShortNumber(*q.magnitude_floor);
    }
    if (!given.empty()) {
      notes->push_back("--law eq32 with " + given +
                       ": not eq. (32) as printed (gamma = 1, g0 = 1)");
    }
  }
  if (q.learning_gain) l.gain = *q.learning_gain;
  if (q.magnitude_floor) l.magnitude_floor = *q.magnitude_floor;
  if (q.regularization) l.regularization = *q.regularization;
  if (q.adjoint_gain) l.adjoint_gain = *q.adjoint_gain;
  if (l.law == LearningLaw::kAdjoint && !q.adjoint_gain) {
    throw UsageError("--law adjoint: give the gain b with --adjoint-gain");
  }
  o.allocation = q.allocation.value_or(CancellationAllocationRule::kNone);
  const auto actuators = static_cast<Eigen::Index>(d->actuator_names.size());
  if (q.u_max) o.u_max = ParseActuatorValues(*q.u_max, actuators, "--u-max");
  if (o.allocation != CancellationAllocationRule::kNone && o.u_max.size() == 0) {
    throw UsageError("--allocation " + ToString(o.allocation) +
                     ": give the actuator limit with --u-max (one value or " +
                     std::to_string(actuators) + ", in " +
                     (d->actuator_units.empty() ? "the input unit" : d->actuator_units[0]) + ")");
  }
  if (!q.log.empty()) notes->push_back("--log is not used by fdcb");
  std::string why;
  if (!o.IsValid(d->fs, actuators, &why)) throw UsageError(why);
  m.plant_response = PlantResponseFromModel(
      mf, q.plant, o.frequencies_hz,
      {PlantModelChoice::kOkid, PlantModelChoice::kClearBox, PlantModelChoice::kFir},
      &m.plant_response_source);
  if (q.model_scale != 1.0 || q.model_delay != 0) {
    if (!std::isfinite(q.model_scale) || q.model_scale == 0.0) {
      throw UsageError("--model-scale: expected a finite non-zero factor, got " +
                       ShortNumber(q.model_scale));
    }
    for (size_t i = 0; i < o.frequencies_hz.size(); ++i) {
      const double w = 2 * M_PI * o.frequencies_hz[i] / d->fs;
      m.plant_response[i] *= q.model_scale * std::polar(1.0, -w * q.model_delay);
    }
    notes->push_back("deliberate model error: G_i times " + ShortNumber(q.model_scale) +
                     ", delayed " + std::to_string(q.model_delay) + " samples");
  }
  m.model_scale = q.model_scale;
  m.model_delay = q.model_delay;
  // The controller resolves batch and settle and forms L_i; record what it chose.
  const FrequencyDomainClearBox c(m.plant_response, d->fs, o);
  o.batch = c.batch();
  o.settle = c.settle();
  if (!c.synchronous()) {
    notes->push_back("a batch of " + std::to_string(o.batch) +
                     " samples does not hold whole periods of every frequency (" +
                     Join(o.frequencies_hz, "Hz") +
                     "): phasors by the joint least-squares fit at the exact frequencies");
  }
  d->predictions.clear();
  for (size_t i = 0; i < o.frequencies_hz.size(); ++i) {
    ConvergencePrediction p;
    p.frequency_hz = o.frequencies_hz[i];
    p.iteration = c.predicted()[i];
    if (!p.iteration.converges() && !q.force_gain) {
      throw UsageError("fdcb: the learning law does not converge at " +
                       ShortNumber(p.frequency_hz) + " Hz with the model (spectral radius " +
                       ShortNumber(p.iteration.ControlledRadius()) +
                       " of I - G L); lower the gain, or --force-gain to run it anyway");
    }
    d->predictions.push_back(std::move(p));
  }
  CheckRobustness(
      mf, o.frequencies_hz,
      [&](size_t i) { return std::make_pair(m.plant_response[i], c.learning_matrices()[i]); }, d,
      notes);
}

void DesignAdjointRc(const SynthesizeRequest& q, const ModelFile& mf, FeedforwardDesign* d,
                     std::vector<std::string>* notes) {
  AdjointRcDesign& m = d->method_design.emplace<AdjointRcDesign>();
  AdjointRcOptions& o = m.options;
  const std::vector<double> freqs = DisturbanceFrequencies(q, mf, "adjoint");
  if (!q.log.empty()) notes->push_back("--log is not used by adjoint");
  double f0 = freqs[0];
  for (double f : freqs) f0 = std::min(f0, f);
  if (q.period) {
    o.period = *q.period;
  } else {
    const double n = d->fs / f0;
    if (!(f0 > 0) || std::abs(n - std::round(n)) > 1e-6 * n) {
      throw UsageError("adjoint: fs / f0 = " + ShortNumber(n) +
                       " samples (f0 = " + ShortNumber(f0) +
                       " Hz, the lowest disturbance frequency) is not whole; give --period N, a "
                       "whole number of samples holding whole periods of the disturbance");
    }
    o.period = static_cast<int>(std::round(n));
  }
  for (double f : freqs) {
    const double cycles = f * o.period / d->fs;
    if (std::abs(cycles - std::round(cycles)) > 1e-3) {
      notes->push_back("the period of " + std::to_string(o.period) + " samples holds " +
                       ShortNumber(cycles) + " periods of " + ShortNumber(f) +
                       " Hz, not a whole number: that component is not repetitive at N");
    }
  }
  o.taps = q.plant_taps.value_or(o.period);
  if (q.form) o.form = *q.form;
  if (o.taps < 1 || o.taps > o.period) {
    throw UsageError("--plant-taps: expected 1 <= J <= N = " + std::to_string(o.period) +
                     " (the causal law uses y(t - N + i) for i < J), got " +
                     std::to_string(o.taps));
  }
  // The base period (fs / f0, or --period) is what a longer period must be a multiple of.
  FirModel fir = PlantFirWithModelError(mf, q.plant, o.taps, q.model_scale, q.model_delay,
                                        &m.plant_fir_source, notes, freqs, o.period);
  m.model_scale = q.model_scale;
  m.model_delay = q.model_delay;
  const Proposition1Check unit = CheckProposition1(fir, 1.0);
  if (q.adjoint_gain) {
    o.gain = *q.adjoint_gain;
  } else {
    const double fraction = q.gain_fraction.value_or(kDefaultAdjointGainFraction);
    if (!(fraction > 0) || !std::isfinite(fraction)) {
      throw UsageError("--gain-fraction: expected a fraction > 0 of eq. (8)'s bound, got " +
                       ShortNumber(fraction));
    }
    o.gain = fraction * unit.gain_bound;
  }
  std::string why;
  if (!o.IsValid(&why)) throw UsageError(why);
  const Proposition1Check p1 = CheckProposition1(fir, o.gain);
  m.proposition1 = p1;
  const size_t sensors = d->sensor_names.size(), actuators = d->actuator_names.size();
  if (!p1.satisfied && sensors > actuators && !(p1.sup_norm > 1.0 + 1e-9)) {
    // A tall G G^H is singular at every frequency: sigma_max(I - b G G^H) = 1 from the
    // directions outside range(G), whatever b. Not a divergence: Remark 1's limit.
    notes->push_back("eq. (8) holds on range(G) only: with " + std::to_string(sensors) +
                     " sensors and " + std::to_string(actuators) +
                     " actuators sigma_max(I - b G G^H) = 1 at every frequency; the residual "
                     "converges to the least-squares limit (I - G G^+) d (Hatonen et al. "
                     "2007, Remark 1; b < " +
                     ShortNumber(p1.gain_bound) + " keeps the rest contracting)");
  } else if (!p1.satisfied) {
    notes->push_back("eq. (8) does not hold for b = " + ShortNumber(o.gain) +
                     ": sup sigma_max(I - b G G^H) = " + ShortNumber(p1.sup_norm) + " at " +
                     ShortNumber(p1.worst_frequency_hz) +
                     " Hz; convergence is not guaranteed (b < " + ShortNumber(p1.gain_bound) +
                     " is sufficient)");
  }
  d->predictions.clear();
  for (double f : freqs) {
    ConvergencePrediction p;
    p.frequency_hz = f;
    AdjointConvergencePrediction a = PredictAdjointConvergence(fir, o.gain, f);
    p.iteration = std::move(a.iteration);
    p.plant_eigenvalues = std::move(a.plant_eigenvalues);
    if (!p.iteration.converges() && !q.force_gain) {
      throw UsageError(
          "adjoint: b = " + ShortNumber(o.gain) + " diverges at " + ShortNumber(f) +
          " Hz (|1 - b lambda| = " + ShortNumber(p.iteration.ControlledRadius()) +
          " >= 1 with lambda_max(G G^H) = " + ShortNumber(p.plant_eigenvalues.maxCoeff()) +
          "); lower --adjoint-gain, or --force-gain to run it anyway");
    }
    d->predictions.push_back(std::move(p));
  }
  // The adjoint law at f: L = b G^H with G the (perturbed) FIR's response, as predicted above.
  CheckRobustness(
      mf, freqs,
      [&](size_t i) {
        const Eigen::MatrixXcd g = FirFrequencyResponse(fir, freqs[i]);
        return std::make_pair(g, Eigen::MatrixXcd(o.gain * g.adjoint()));
      },
      d, notes);
  m.plant_fir = std::move(fir);
}

}  // namespace vibiso
