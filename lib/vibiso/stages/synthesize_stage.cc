#include "vibiso/stages/synthesize_stage.h"

#include <cmath>
#include <cstddef>
#include <iterator>
#include <sstream>
#include <variant>

#include "vibiso/control/plant_fir.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/resources.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/model_file.h"
#include "vibiso/stages/batch_design.h"
#include "vibiso/stages/model_plant.h"

namespace vibiso {
namespace {

// The frequency tracker's shortest window (control/adaptive/frequency_tracker.h).
constexpr long kMinTrackerWindowSamples = 8;

void DesignLms(const SynthesizeRequest& q, const ModelFile& mf, FeedforwardDesign* d,
               std::vector<std::string>* notes) {
  MeLmsDesign& m = d->method_design.emplace<MeLmsDesign>();
  MeLmsOptions& o = m.options;
  if (q.taps) o.taps = *q.taps;
  if (q.mu) o.mu = *q.mu;
  if (q.mu_fraction) o.mu_fraction = *q.mu_fraction;
  if (q.leakage) o.leakage = *q.leakage;
  o.normalized = q.normalized;
  if (q.normalized_mu) o.normalized_mu = *q.normalized_mu;
  if (q.error_band) {
    o.error_band_low_hz = q.error_band->first;
    o.error_band_high_hz = q.error_band->second;
  }
  if (q.error_band_sections) o.error_band_sections = *q.error_band_sections;
  o.Validate();
  if (o.weighted() && !(o.error_band_high_hz < mf.fs / 2)) {
    throw UsageError("--error-band: the upper edge must be below fs/2 = " + ShortNumber(mf.fs / 2) +
                     " Hz, got " + ShortNumber(o.error_band_high_hz));
  }
  const int plant_taps = q.plant_taps.value_or(kDefaultMeLmsPlantTaps);
  if (plant_taps < 1)
    throw UsageError("--plant-taps: expected J >= 1, got " + std::to_string(plant_taps));
  if (!std::isfinite(q.model_scale) || q.model_scale == 0.0) {
    throw UsageError("--model-scale: expected a finite non-zero factor, got " +
                     ShortNumber(q.model_scale));
  }
  if (q.model_delay <= -plant_taps || q.model_delay >= plant_taps) {
    throw UsageError("--model-delay: expected |delay| < --plant-taps = " +
                     std::to_string(plant_taps) + ", got " + std::to_string(q.model_delay));
  }
  // By preference OKID's state space (the paper's route), the clear box's ARX, the frf FIR.
  // The disturbance the LMS is to cancel: the model's tones, where the plant model must be right.
  std::vector<double> tones;
  for (const auto& t : mf.tones) tones.push_back(t.frequency_hz);
  FirModel fir = PlantFirWithModelError(mf, q.plant, plant_taps, q.model_scale, q.model_delay,
                                        &m.plant_fir_source, notes, tones);
  m.model_scale = q.model_scale;
  m.model_delay = q.model_delay;

  const bool step_given = o.normalized || o.mu > 0;
  if (q.log.empty()) {
    if (!step_given) {
      throw UsageError(
          "melms: the step size needs --log LOG.h5 (its reference sets the bound of eq. 7) or an "
          "explicit --mu (or --normalized)");
    }
    m.reference_names.clear();
  } else {
    const Log log = ReadLog(q.log);
    if (!log.x || log.x->channels() == 0) {
      throw InputError(q.log +
                       ": melms needs a reference (dataset /x) correlated with the "
                       "disturbance; this log has none");
    }
    if (std::abs(log.fs() - mf.fs) > 1e-9 * mf.fs) {
      throw InputError(q.log + ": sample rate " + ShortNumber(log.fs()) +
                       " Hz differs from the "
                       "model's " +
                       ShortNumber(mf.fs) + " Hz (" + mf.path + ")");
    }
    m.reference_names = log.x->names;
    m.reference_units = log.x->units;
    m.bound = EstimateLmsStepBound(fir, WeightedReference(o, mf.fs, log.x->data), o.taps,
                                   o.bound_samples);
    m.bound_log = q.log;
  }
  if (!step_given && !m.bound) {
    throw UsageError("melms: no step bound could be estimated; give --mu");
  }
  m.mu = m.bound ? ResolveLmsStepSize(o, *m.bound) : (o.normalized ? o.normalized_mu : o.mu);
  if (m.bound && !o.normalized) {
    const LmsStepBound& b = *m.bound;
    if (m.mu >= b.mu_max_eigen) {
      const std::string msg =
          "--mu " + ShortNumber(m.mu) +
          " is at or above the bound 1/lambda_max = " + ShortNumber(b.mu_max_eigen) +
          " of eq. (7) for " + q.log;
      if (!q.force_mu) throw UsageError(msg + " (expect divergence; --force-mu to run it anyway)");
      notes->push_back(msg + ": forced, expect divergence");
    } else if (m.mu >= b.mu_max_trace) {
      notes->push_back("mu " + ShortNumber(m.mu) +
                       " is above the trace bound 1/tr(R) = " + ShortNumber(b.mu_max_trace) +
                       " (below 1/lambda_max = " + ShortNumber(b.mu_max_eigen) + ")");
    }
  }
  m.plant_fir = std::move(fir);
}

// The disturbance-free ARX both clear-box methods run on (dt from the model's fs when unknown)
// and the model's fitted tone frequencies.
ArxModel ClearBoxModel(const SynthesizeRequest& q, const ModelFile& mf,
                       std::vector<std::string>* notes, std::vector<double>* model_tones) {
  const std::string method = ToString(q.method);
  if (!mf.disturbance_free) {
    throw InputError(q.model + ": " + method +
                     " needs a clear-box model (the "
                     "disturbance-free ARX of `vibiso identify --method clearbox`); this one is " +
                     mf.method);
  }
  if (!q.log.empty()) notes->push_back("--log is not used by " + method);
  ArxModel arx = *mf.disturbance_free;
  if (arx.dt <= 0) arx.dt = 1.0 / mf.fs;
  for (const auto& t : mf.tones) model_tones->push_back(t.frequency_hz);
  return arx;
}

// The design of a clear-box method (Design: SineCosineDesign or AdaptiveBasisDesign) set up in
// *d on the model's disturbance-free ARX (ClearBoxModel, which fills *model_tones), with the
// --forgetting and --initial-covariance of the RLS both methods run.
template <typename Design>
Design& EmplaceClearBoxDesign(const SynthesizeRequest& q, const ModelFile& mf, FeedforwardDesign* d,
                              std::vector<std::string>* notes, std::vector<double>* model_tones) {
  Design& m = d->method_design.emplace<Design>();
  m.disturbance_free = ClearBoxModel(q, mf, notes, model_tones);
  if (q.forgetting) m.options.rls.forgetting = *q.forgetting;
  if (q.initial_covariance) m.options.rls.initial_covariance = *q.initial_covariance;
  return m;
}

void DesignSineCosine(const SynthesizeRequest& q, const ModelFile& mf, FeedforwardDesign* d,
                      std::vector<std::string>* notes) {
  std::vector<double> model_tones;
  SineCosineOptions& o =
      EmplaceClearBoxDesign<SineCosineDesign>(q, mf, d, notes, &model_tones).options;
  o.frequencies_hz = q.frequencies_hz.empty() ? model_tones : q.frequencies_hz;
  if (o.frequencies_hz.empty()) {
    throw InputError(q.model +
                     ": sincos needs start frequencies: the model has no fitted "
                     "tones; give --frequencies");
  }
  o.tones = static_cast<int>(o.frequencies_hz.size());
  if (q.update_interval_s) {
    // The tracker's window is the update interval: name the flag, not the option it sets.
    const double samples = *q.update_interval_s * mf.fs;
    if (!(std::lround(samples) >= kMinTrackerWindowSamples)) {
      throw UsageError(
          "--update-interval: expected at least " + std::to_string(kMinTrackerWindowSamples) +
          " samples (" + ShortNumber(kMinTrackerWindowSamples / mf.fs) + " s at " +
          ShortNumber(mf.fs) + " Hz), got " + ShortNumber(*q.update_interval_s) + " s");
    }
    o.tracker.update_interval_s = *q.update_interval_s;
    o.tracker.window_s = *q.update_interval_s;
  }
  o.track = !q.no_tracking;
  if (q.tracker) o.tracker.estimator = *q.tracker;
  std::string why;
  if (!o.IsValid(mf.fs, &why)) throw UsageError(why);
}

void DesignAdaptiveBasis(const SynthesizeRequest& q, const ModelFile& mf, FeedforwardDesign* d,
                         std::vector<std::string>* notes) {
  std::vector<double> model_tones;
  AdaptiveBasisOptions& o =
      EmplaceClearBoxDesign<AdaptiveBasisDesign>(q, mf, d, notes, &model_tones).options;
  o.frequencies = std::max<int>(1, static_cast<int>(model_tones.size()));
  if (q.basis_count) o.count = *q.basis_count;
  if (!q.delays.empty()) {
    o.delays = q.delays;
    const BasisDelayCheck c = CheckBasisDelays(o.delays);
    if (!c.ok()) throw UsageError("--delays: " + c.message);
  } else {
    const int n = o.count > 0 ? o.count : DefaultBasisCount(o.frequencies);
    BasisDelayOptions g;
    g.band_hz = o.band_hz;
    g.fs_hz = mf.fs;
    g.offset = o.offset;
    o.delays = GenerateBasisDelays(n, g);
  }
  o.count = static_cast<int>(o.delays.size());
  std::string why;
  if (!o.IsValid(&why)) throw UsageError(why);
}

nlohmann::json LmsJson(const MeLmsDesign& m) {
  nlohmann::json j;
  const MeLmsOptions& o = m.options;
  j["taps"] = o.taps;
  j["plant_taps"] = m.plant_fir.length();
  j["plant_source"] = m.plant_fir_source;
  j["references"] = m.reference_names;
  j["mu"] = m.mu;
  j["normalized"] = o.normalized;
  j["leakage"] = o.leakage;
  j["error_band_hz"] = o.weighted() ? nlohmann::json{o.error_band_low_hz, o.error_band_high_hz}
                                    : nlohmann::json(nullptr);
  j["model_scale"] = m.model_scale;
  j["model_delay"] = m.model_delay;
  if (m.bound) {
    const LmsStepBound& b = *m.bound;
    j["step_bound"] = {{"lambda_max", b.lambda_max},     {"trace", b.trace},
                       {"mu_max_eigen", b.mu_max_eigen}, {"mu_max_trace", b.mu_max_trace},
                       {"samples_used", b.samples_used}, {"log", m.bound_log}};
  } else {
    j["step_bound"] = nullptr;
  }
  return j;
}

nlohmann::json SineCosineJson(const SineCosineDesign& m) {
  return {{"frequencies_hz", m.options.frequencies_hz},
          {"forgetting", m.options.rls.forgetting},
          {"tracking", m.options.track},
          {"update_interval_s", m.options.tracker.update_interval_s},
          {"tracker", ToString(m.options.tracker.estimator)},
          {"arx_order", m.disturbance_free.order()}};
}

nlohmann::json AdaptiveBasisJson(const AdaptiveBasisDesign& m) {
  return {{"delays", m.options.delays},
          {"forgetting", m.options.rls.forgetting},
          {"arx_order", m.disturbance_free.order()}};
}

// How synthesize sets each method up from a model file, indexed by FeedforwardMethod; lqff has
// none (its design comes from a model of the paper: vibiso lqff).
using MethodDesigner = void (*)(const SynthesizeRequest&, const ModelFile&, FeedforwardDesign*,
                                std::vector<std::string>*);
constexpr MethodDesigner kMethodDesigners[] = {&DesignLms,           &DesignSineCosine,
                                               &DesignAdaptiveBasis, &DesignFrequencyDomainClearBox,
                                               &DesignAdjointRc,     nullptr};
static_assert(std::size(kMethodDesigners) == std::variant_size_v<FeedforwardMethodDesign>);
static_assert(static_cast<std::size_t>(FeedforwardMethod::kLqff) ==
              std::size(kMethodDesigners) - 1);

// The largest arrays a method's controller allocates for the sizes the options give (core/
// resources.h): the LMS weights and filtered references (2 q m L per reference channel; one
// assumed, the reference comes from the log at replay) and plant FIR (q m J); the adjoint's
// period buffers and spectra (about 8 N (m + q)) and FIR (J q m, twice: taps and folded); the
// basis RLS covariance ((m N_b)^2, and its update); fdcb's batch buffers (8 B (m + q)). Only
// the sizes given on the command line are checked: the defaults are small.
void CheckSynthesizeMemory(const SynthesizeRequest& q, double m, double p) {
  constexpr double kDouble = sizeof(double);
  double bytes = 0.0;
  std::string what, advice;
  switch (q.method) {
    case FeedforwardMethod::kMeLms:
      if (!q.taps && !q.plant_taps) return;
      bytes = kDouble * (2.0 * p * m * q.taps.value_or(0) +
                         p * m * q.plant_taps.value_or(kDefaultMeLmsPlantTaps));
      what = "synthesize: --method melms with " +
             (q.taps ? "--taps " + std::to_string(*q.taps) : std::string()) +
             (q.taps && q.plant_taps ? " and " : "") +
             (q.plant_taps ? "--plant-taps " + std::to_string(*q.plant_taps) : std::string());
      advice = "fewer taps";
      break;
    case FeedforwardMethod::kAdjoint: {
      if (!q.period && !q.plant_taps) return;
      const double n = q.period.value_or(0);
      const double j = q.plant_taps.value_or(static_cast<int>(n));
      bytes = kDouble * (8.0 * n * (m + p) + 2.0 * j * p * m);
      what = "synthesize: --method adjoint with " +
             (q.period ? "--period " + std::to_string(*q.period) : std::string()) +
             (q.period && q.plant_taps ? " and " : "") +
             (q.plant_taps ? "--plant-taps " + std::to_string(*q.plant_taps) : std::string());
      advice = "a shorter --period or fewer --plant-taps";
      break;
    }
    case FeedforwardMethod::kAdaptiveBasis: {
      if (!q.basis_count) return;
      const double regressors = m * *q.basis_count;
      bytes = kDouble * 2.0 * regressors * regressors;
      what = "synthesize: --method basis with --basis-count " + std::to_string(*q.basis_count);
      advice = "a smaller --basis-count";
      break;
    }
    case FeedforwardMethod::kFrequencyDomainClearBox:
      if (!q.batch) return;
      bytes = kDouble * 8.0 * *q.batch * (m + p);
      what = "synthesize: --method fdcb with --batch " + std::to_string(*q.batch);
      advice = "a shorter --batch";
      break;
    default:
      return;
  }
  CheckMemoryFor(
      bytes, what + " (" + ShortNumber(m) + " actuators, " + ShortNumber(p) + " sensors)", advice);
}

}  // namespace

FeedforwardDesign DesignFeedforward(const SynthesizeRequest& q, std::vector<std::string>* notes) {
  FeedforwardDesign d;
  const ModelFile mf = ReadModelFile(q.model);
  d.fs = mf.fs;
  d.actuator_names = mf.input_names;
  d.actuator_units = mf.input_units;
  d.sensor_names = mf.output_names;
  d.sensor_units = mf.output_units;
  d.model_method = mf.method;
  if (mf.input_names.empty()) {
    throw InputError(q.model +
                     ": the model has no inputs (an output-only AR model): there is "
                     "no actuator to synthesise a signal for");
  }
  if (q.method == FeedforwardMethod::kLqff) {
    throw UsageError(
        "--method lqff: the LQR + preview design comes from a model of the "
        "paper, not from a model file; use vibiso lqff");
  }
  CheckSynthesizeMemory(q, static_cast<double>(mf.input_names.size()),
                        static_cast<double>(mf.output_names.size()));
  kMethodDesigners[static_cast<std::size_t>(q.method)](q, mf, &d, notes);
  return d;
}

SynthesizeSummary RunSynthesize(const SynthesizeRequest& q) {
  if (q.output.empty()) throw UsageError("-o: expected the feedforward file to write (FF.h5)");
  std::vector<std::string> inputs = {q.model};
  if (!q.log.empty()) inputs.push_back(q.log);
  CheckOutputPath(q.output, inputs);
  SynthesizeSummary s;
  s.design = DesignFeedforward(q, &s.notes);
  s.description = MakeController(s.design)->Describe();
  Provenance prov;
  prov.command_line = q.command_line;
  for (const auto& in : inputs) prov.inputs.push_back({in, Sha256File(in)});
  WriteFeedforwardFile(s.design, q.output, prov, inputs);
  s.output = q.output;
  return s;
}

std::string SynthesizeSummary::BriefReport() const {
  std::ostringstream o;
  o << description;
  if (!description.empty() && description.back() != '\n') o << "\n";
  o << PredictionTable(design);
  o << RobustTable(design);
  for (const auto& n : notes) o << "note: " << n << "\n";
  return o.str();
}

nlohmann::json SynthesizeSummary::ToJson() const {
  nlohmann::json j;
  j["method"] = ToString(design.method());
  j["output"] = output;
  j["sample_rate_hz"] = design.fs;
  j["actuators"] = design.actuator_names;
  j["sensors"] = design.sensor_names;
  j["notes"] = notes;
  if (const auto* m = std::get_if<MeLmsDesign>(&design.method_design)) j.update(LmsJson(*m));
  if (const auto* m = std::get_if<SineCosineDesign>(&design.method_design)) {
    j.update(SineCosineJson(*m));
  }
  if (const auto* m = std::get_if<AdaptiveBasisDesign>(&design.method_design)) {
    j.update(AdaptiveBasisJson(*m));
  }
  if (const nlohmann::json b = BatchDesignJson(design); !b.is_null()) j.update(b);
  return j;
}

}  // namespace vibiso
