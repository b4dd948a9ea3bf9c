#include "vibiso/stages/replay_stage.h"

#include <cmath>
#include <complex>
#include <sstream>
#include <variant>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/option_values.h"
#include "vibiso/dsp/band_limit.h"
#include "vibiso/dsp/detrend.h"
#include "vibiso/dsp/highpass.h"
#include "vibiso/dsp/tone_phasor.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/feedforward_file.h"
#include "vibiso/files/field_toml.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/replay_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/replay/batch_metrics.h"
#include "vibiso/replay/clip_repair.h"
#include "vibiso/replay/model_error.h"
#include "vibiso/replay/uncontrolled_record.h"
#include "vibiso/stages/channel_agreement.h"

namespace vibiso {
namespace {

// The default band starts at fs / 1000 (replay_stage.h): above DC and the few lowest bins of a
// record's DFT, where an offset or a drift a user did not remove sits, and below every plant
// mode and disturbance line of the built-in studies (fs / 1000 = 2 Hz for the UQP at 2 kHz,
// 0.05 Hz for the microgravity isolator at 50 Hz, whose lowest tone is 0.1 Hz).
constexpr double kBandLowFraction = 1e-3;
// Below the trusted band the loop runs on the record less its content there when the model
// error is more than this share of it (ChooseBand), with a low-pass of this order.
constexpr double kLoopLowCutShare = 0.5;
constexpr int kLoopLowCutOrder = 8;

ReplayPlant PlantFromModel(const ModelFile& mf) {
  ReplayPlant p;
  if (mf.state_space) {
    p.model = *mf.state_space;
    p.source = "identified: OKID state space (" + std::to_string(mf.state_space->states()) +
               " states, " + mf.path + ")";
  } else if (mf.disturbance_free) {
    StateSpace ss = ArxCanonical(*mf.disturbance_free);
    ss.dt = 1.0 / mf.fs;
    p.model = std::move(ss);
    p.source = "identified: disturbance-free ARX of order " +
               std::to_string(mf.disturbance_free->order()) + " (" + mf.path + ")";
  } else if (mf.fir) {
    p.model = *mf.fir;
    p.source = "identified: FIR of " + std::to_string(mf.fir->length()) + " taps (" + mf.path + ")";
  } else {
    throw InputError(mf.path + ": the model file holds no plant model (okid, clearbox or fir)");
  }
  return p;
}

// "T0:T1" in s with either side possibly empty (-1 = automatic).
std::pair<double, double> ParseSpan(const std::string& text, const std::string& option) {
  const auto [t0, t1] = ParseRange(text, option, "T0:T1 in seconds", true);
  for (const auto& t : {t0, t1}) {
    if (t && *t < 0) {
      throw UsageError(option + ": expected times >= 0 s, got '" + text + "'");
    }
  }
  return {t0.value_or(-1.0), t1.value_or(-1.0)};
}

// "NAME=T0:T1" in s; an empty side is the record's start or end (duration_s).
MetricsWindow ParseEvalWindow(const std::string& w, double duration_s) {
  const size_t eq = w.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError("--eval-window: expected NAME=T0:T1, got '" + w + "'");
  }
  MetricsWindow mw;
  mw.name = w.substr(0, eq);
  std::tie(mw.start_s, mw.end_s) = ParseSpan(w.substr(eq + 1), "--eval-window " + mw.name);
  if (mw.start_s < 0) mw.start_s = 0;
  if (mw.end_s < 0) mw.end_s = duration_s;
  return mw;
}

double ActuatorLimitOfScenario(const LogTruth& truth) {
  if (truth.scenario.empty()) return 0.0;
  const Scenario s = ResolveScenario(truth.scenario, "log truth scenario");
  return MakeBuiltinPlant(s.plant.name, s.plant.parameters).actuator_limit;
}

// The loop's options: the actuator limits (--saturation, else the simulated plant's limit;
// --rate-limit) for m actuators, snapshots, divergence test and adaptation start.
ClosedLoopOptions LoopOptions(const ReplayRequest& q, const Log& log, Eigen::Index m) {
  ClosedLoopOptions lo;
  if (q.saturation) {
    lo.limits.saturation = ParsePerChannel(*q.saturation, m, "--saturation", true, false);
  } else {
    const double limit = log.truth ? ActuatorLimitOfScenario(*log.truth) : 0.0;
    lo.limits.saturation = Eigen::VectorXd::Constant(m, limit);
  }
  if (q.rate_limit) lo.limits.rate = ParsePerChannel(*q.rate_limit, m, "--rate-limit", true, false);
  lo.snapshot_interval_s = q.snapshot_interval_s;
  lo.divergence_db = q.divergence_db;
  lo.adapt_start_s = q.adapt_start_s;
  lo.progress = q.progress;
  return lo;
}

std::string DivergenceHint(const FeedforwardDesign& d) {
  switch (d.method()) {
    case FeedforwardMethod::kFrequencyDomainClearBox:
      return "check the model's response at the controlled frequencies (synthesize --plant) or "
             "lower --learning-gain";
    case FeedforwardMethod::kAdjoint:
      return "check eq. (8) and the prediction of synthesize, lower --adjoint-gain, or use more "
             "plant taps (--plant-taps, --period)";
    case FeedforwardMethod::kMeLms:
      return "check the sign and delay of the controller's plant model (synthesize --plant, "
             "--model-scale, --model-delay) or lower mu (now " +
             ShortNumber(std::get<MeLmsDesign>(d.method_design).mu) + ")";
    case FeedforwardMethod::kSineCosine:
    case FeedforwardMethod::kAdaptiveBasis:
      return "check the disturbance-free model against the plant, or raise the forgetting "
             "factor";
    case FeedforwardMethod::kLqff:
      return "check that the design's model (vibiso lqff --model) is the log's plant, or design "
             "for the log's rate with --discrete";
  }
  return "";
}

// Names and units of the log against the design and the model file (channel_agreement.h),
// after --unit-scale has scaled the log's groups.
void CheckReplayChannels(const ReplayRequest& q, const FeedforwardDesign& design,
                         const ModelFile* mf, Log* log, std::vector<std::string>* notes) {
  const std::map<std::string, double> scales = ParseUnitScales(q.unit_scale, "--unit-scale");
  for (const auto& [group, factor] : scales) {
    Signals* sig = group == "y" ? &log->y : group == "u" ? &log->u : log->x ? &*log->x : nullptr;
    if (sig == nullptr) throw UsageError("--unit-scale: " + q.log + " has no /x to scale");
    sig->data *= factor;
    if (group == "y" && log->truth) {
      log->truth->disturbance.data *= factor;
      log->truth->sensor_noise.data *= factor;
    }
    notes->push_back("the log's " + group + " channels were multiplied by " + ShortNumber(factor) +
                     " (--unit-scale)");
  }
  const std::string flag = "--allow-unit-mismatch";
  auto check = [&](const ChannelGroupRef& a, const ChannelGroupRef& b) {
    const std::string note = CheckChannelsAgree(a, b, q.allow_unit_mismatch, flag);
    if (!note.empty()) notes->push_back(note);
  };
  // lqff designs name the model's sensor states, not a log's columns: only the count is theirs.
  if (design.method() != FeedforwardMethod::kLqff) {
    check({q.log, "y (sensors)", &log->y.names, &log->y.units},
          {q.ff, "y (sensors)", &design.sensor_names, &design.sensor_units});
    if (log->u.channels() != 0) {
      check({q.log, "u (actuators)", &log->u.names, &log->u.units},
            {q.ff, "u (actuators)", &design.actuator_names, &design.actuator_units});
    }
    const auto* lms = std::get_if<MeLmsDesign>(&design.method_design);
    if (lms != nullptr && log->x && !lms->reference_names.empty()) {
      check({q.log, "x (reference)", &log->x->names, &log->x->units},
            {q.ff, "x (reference)", &lms->reference_names, &lms->reference_units});
    }
  }
  if (mf != nullptr) {
    check({q.log, "y (sensors)", &log->y.names, &log->y.units},
          {q.model, "y (sensors)", &mf->output_names, &mf->output_units});
    if (log->u.channels() != 0 && !mf->input_names.empty()) {
      check({q.log, "u (actuators)", &log->u.names, &log->u.units},
            {q.model, "u (actuators)", &mf->input_names, &mf->input_units});
    }
  }
}

// A recorded log's clipped sensor samples (replay/clip_repair.h): y0 is filled across them from
// a local fit of the tones, with one note per clipped channel.
void FillClipped(const Log& log, double fs, const std::vector<double>& tones_hz,
                 Eigen::MatrixXd& y0, std::vector<std::string>* notes) {
  std::vector<ClippedRun> runs = FindClippedRuns(log.y.data);
  if (runs.empty()) return;
  FillClippedRuns(&runs, tones_hz, fs, y0);
  for (Eigen::Index c = 0; c < log.y.channels(); ++c) {
    Eigen::Index samples = 0, filled = 0, count = 0;
    for (const ClippedRun& r : runs) {
      if (r.channel != c) continue;
      ++count;
      samples += r.end - r.begin;
      if (r.filled) filled += r.end - r.begin;
    }
    if (count == 0) continue;
    const std::string& name = log.y.names[static_cast<std::size_t>(c)];
    notes->push_back(
        "recorded log: " + name + " has " + std::to_string(samples) + " samples in " +
        std::to_string(count) + " clipped runs; the uncontrolled record is filled across " +
        std::to_string(filled) + " of them from a local fit of " +
        (tones_hz.empty() ? std::string("a quadratic") : "the tones") +
        " (the clipping is no disturbance a controller could cancel; --keep-clipped keeps it)");
  }
}

// The content of y0 below edge_hz: the tones (their phasors over the whole record,
// dsp/tone_phasor.h) and the mean are taken out first, so that the low-pass (8th-order
// zero-phase Butterworth, dsp/band_limit.h) sees no line whose edges it could ring on.
Eigen::MatrixXd BelowEdge(const Eigen::MatrixXd& y0, const std::vector<double>& tones_hz, double fs,
                          double edge_hz) {
  const Eigen::Index n = y0.rows();
  Eigen::MatrixXd low = y0;
  if (!tones_hz.empty()) {
    TonePhasorEstimator phasors(tones_hz, fs, static_cast<int>(n), static_cast<int>(y0.cols()));
    Eigen::MatrixXcd a(static_cast<Eigen::Index>(tones_hz.size()), y0.cols());
    phasors.Estimate(y0, 0, a);
    for (std::size_t t = 0; t < tones_hz.size(); ++t) {
      const double w = 2.0 * M_PI * tones_hz[t] / fs;
      for (Eigen::Index k = 0; k < n; ++k) {
        const std::complex<double> e = std::polar(1.0, w * static_cast<double>(k));
        low.row(k) -= (a.row(static_cast<Eigen::Index>(t)) * e).real();
      }
    }
  }
  low.rowwise() -= low.colwise().mean();
  ButterworthZeroPhase(0.0, edge_hz, fs, kLoopLowCutOrder, low, "--band");
  return low;
}

// The band of the broadband figures (replay_stage.h). For a recorded log with an excitation it
// also fills the model error and the noise floor of `in`.
std::pair<double, double> ChooseBand(const ReplayRequest& q, const Log& log,
                                     const Eigen::MatrixXd& recorded_u, Eigen::MatrixXd& y0,
                                     double fs, AttenuationInputs& in,
                                     std::vector<std::string>* notes) {
  std::optional<double> lo, hi;
  if (q.band) {
    std::tie(lo, hi) = ParseRange(*q.band, "--band", "LO:HI in Hz", true);
    if ((lo && !(*lo >= 0.0 && *lo < fs / 2)) || (hi && !(*hi > 0.0)) ||
        (lo && hi && !(*lo < *hi))) {
      throw UsageError("--band: expected 0 <= LO < HI, LO below fs/2 = " + ShortNumber(fs / 2) +
                       " Hz, got '" + *q.band + "'");
    }
  }
  const double top = hi ? std::min(*hi, fs / 2) : fs / 2;
  if (log.truth) {
    // A simulated log's disturbance is known exactly, without offset or drift: the whole record.
    in.band_source = lo || hi ? "--band" : "";
    return {lo.value_or(0.0), hi.value_or(0.0)};
  }
  const double default_lo = std::min(kBandLowFraction * fs, 0.5 * top);
  double chosen_lo = lo.value_or(default_lo);
  in.band_source = lo ? "--band" : "default: below fs/1000 excluded (DC, offsets, drift)";
  ModelErrorSpectrum me;
  try {
    me = EstimateModelErrorSpectrum(y0, recorded_u, fs, in.tone_hz, ModelErrorOptions{});
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kInput) throw;
    notes->push_back(
        "recorded log: too short for the model-error estimate (16 Welch averages of "
        "32 samples); the broadband figures are over the default band and the "
        "noise floor is unknown");
    return {chosen_lo, hi ? *hi : 0.0};
  }
  const bool excited = recorded_u.cols() > 0 && recorded_u.cwiseAbs().maxCoeff() > 0.0;
  if (excited && !lo) {
    const double edge = TrustedBandLow(me, default_lo, top, ModelErrorOptions{}.max_share);
    const Eigen::VectorXd below = BandPower(me, me.error_psd, 0.0, edge, true);
    if (edge >= top) {
      notes->push_back(
          "recorded log: the identified model's error on the excitation dominates the "
          "uncontrolled record at every frequency up to " +
          ShortNumber(top) +
          " Hz; the broadband figures are the model's, not the controller's (identify a "
          "better model, or give --band)");
    } else if (edge > default_lo) {
      chosen_lo = edge;
      in.band_source = "recorded log: below " + ShortNumber(edge) +
                       " Hz the model's error on the excitation dominates";
      notes->push_back("recorded log: below " + ShortNumber(edge, 3) +
                       " Hz the identified model's error on the excitation (" +
                       ShortNumber(std::sqrt(below.sum()), 3) +
                       " RMS) dominates the uncontrolled record; broadband figures are over " +
                       ShortNumber(edge, 3) + " - " + ShortNumber(top, 4) +
                       " Hz (--band to change)");
      // A controller should not adapt to an artefact of the excitation either (fdcb's
      // per-repetition DFT picks up a slow component's leakage at its tones): where the model
      // error is most of the record below the edge, the loop runs on the record less its
      // content below the edge.
      const Eigen::VectorXd record_below = BandPower(me, me.record_psd, default_lo, edge, true);
      if (below.sum() > kLoopLowCutShare * record_below.sum()) {
        y0 -= BelowEdge(y0, in.tone_hz, fs, edge);
        // The estimate is biased up by about r / K of the rest: above 100 % reads "all of it".
        const double share = std::min(1.0, below.sum() / record_below.sum());
        notes->push_back("recorded log: the model error is about " + ShortNumber(100.0 * share, 2) +
                         " % of the uncontrolled record below " + ShortNumber(edge, 3) +
                         " Hz, so the loop runs on the record less its content there (--band "
                         "LO: keeps it)");
      }
    }
  }
  if (excited) {
    in.model_error_band_ms = BandPower(me, me.error_psd, chosen_lo, top, true);
    in.model_error_total_ms = BandPower(me, me.error_psd, 0.0, fs / 2, true);
  }
  const Eigen::VectorXd between = BandPower(me, me.record_psd, chosen_lo, top, true);
  const Eigen::VectorXd floor_ms =
      (between - (excited ? in.model_error_band_ms : Eigen::VectorXd::Zero(between.size())))
          .cwiseMax(0.0);
  in.noise_rms = floor_ms.cwiseSqrt();
  in.noise_source = "estimated: the uncontrolled record between its tone lines" +
                    std::string(excited ? ", less the model error" : "");
  return {chosen_lo, hi ? *hi : 0.0};
}

}  // namespace

ReplaySummary RunReplay(const ReplayRequest& q) {
  if (q.output.empty()) throw UsageError("-o: expected the replay file to write (REPLAY.h5)");
  if (q.ff.empty()) throw UsageError("--ff: expected the feedforward file (FF.h5)");
  if (q.log.empty()) throw UsageError("--log: expected the log to replay (LOG.h5)");
  std::vector<std::string> inputs = {q.ff, q.log};
  if (!q.model.empty()) inputs.push_back(q.model);
  CheckOutputPath(q.output, inputs);

  Log log = ReadLog(q.log);
  // The model file is needed for the identified plant (--plant model, recorded logs) and gives
  // the tones the metrics report; a simulated log replayed on its true plant can do without.
  std::optional<ModelFile> mf;
  if (!q.model.empty()) mf = ReadModelFile(q.model);
  auto model_file = [&](const std::string& why) -> const ModelFile& {
    if (!mf) throw UsageError("--model: expected the model file (MODEL.h5): " + why);
    return *mf;
  };
  const FeedforwardDesign design = ReadFeedforwardFile(q.ff);
  const double fs = log.fs();
  auto same_fs = [&](double other, const std::string& what) {
    if (std::abs(other - fs) > 1e-9 * fs) {
      throw InputError(what + ": sample rate " + ShortNumber(other) +
                       " Hz differs from the log's " + ShortNumber(fs) + " Hz (" + q.log + ")");
    }
  };
  if (mf) same_fs(mf->fs, q.model);
  same_fs(design.fs, q.ff);
  const Eigen::Index q_out = log.y.channels();
  const Eigen::Index m = static_cast<Eigen::Index>(design.actuator_names.size());
  if (static_cast<Eigen::Index>(design.sensor_names.size()) != q_out) {
    throw InputError(q.ff + ": designed for " + std::to_string(design.sensor_names.size()) +
                     " sensors, but " + q.log + " has " + std::to_string(q_out));
  }
  if (log.u.channels() != 0 && log.u.channels() != m) {
    throw InputError(q.ff + ": designed for " + std::to_string(m) + " actuators, but " + q.log +
                     " has " + std::to_string(log.u.channels()));
  }

  ReplaySummary s;
  CheckReplayChannels(q, design, mf ? &*mf : nullptr, &log, &s.notes);
  s.method = ToString(design.method());
  s.output = q.output;
  s.fs = fs;
  s.samples = log.samples();

  // Plant and the uncontrolled record.
  ReplayPlantChoice which = q.plant;
  if (which == ReplayPlantChoice::kAuto) {
    which = log.truth && log.truth->plant ? ReplayPlantChoice::kTruth : ReplayPlantChoice::kModel;
  }
  ReplayPlant plant;
  bool identified = false;  // plant is the model file's (reused for y - G u below)
  Eigen::MatrixXd y0;
  Eigen::MatrixXd noise;
  Eigen::MatrixXd recorded_u;  // a recorded log's u as the model saw it (trend removed)
  if (which == ReplayPlantChoice::kTruth) {
    if (!log.truth || !log.truth->plant) {
      throw UsageError("--plant truth: " + q.log +
                       " is a recorded log (no /truth/plant); use "
                       "--plant model");
    }
    plant.model = *log.truth->plant;
    plant.source = "true plant (" + q.log + " /truth/plant)";
  } else {
    plant = PlantFromModel(model_file("--plant model replays on the identified plant"));
    identified = true;
  }
  s.plant_source = plant.source;
  if (log.truth) {
    UncontrolledRecord r = UncontrolledFromTruth(*log.truth);
    y0 = std::move(r.y0);
    noise = std::move(r.noise);
  } else {
    // The output disturbance as the identified model sees it.
    ReplayPlant from_model;
    const ReplayPlant& g =
        identified ? plant
                   : (from_model = PlantFromModel(model_file(
                          "a recorded log's uncontrolled record is y - G u with G identified")));
    // The model describes the record less the trend identify removed: remove the same trend
    // from the raw u and y first, or the offset and drift would dominate y0 and every metric.
    const ModelFile& trends = *mf;
    Signals u = log.u, y = log.y;
    if (trends.u_trend.offset.size() == u.channels()) RemoveTrend(trends.u_trend, fs, 0, u.data);
    if (trends.y_trend.offset.size() == y.channels()) RemoveTrend(trends.y_trend, fs, 0, y.data);
    if (trends.highpass_hz > 0.0) {
      HighPassZeroPhase(trends.highpass_hz, fs, u.data);
      HighPassZeroPhase(trends.highpass_hz, fs, y.data);
    }
    y0 = UncontrolledFromRecording(y, u, g);
    recorded_u = std::move(u.data);
    if (u.channels() == 0) {
      s.notes.push_back(
          "recorded log without actuator channels: the uncontrolled record is the "
          "recorded y itself (whatever drove the plant during the record stays in "
          "it)");
    } else {
      s.notes.push_back("recorded log: the uncontrolled record is y - G u with G identified (" +
                        g.source + "); it holds what the model gets wrong");
    }
    if (trends.y_trend.kind != DetrendKind::kNone) {
      s.notes.push_back("recorded log: the trend identify removed (--detrend " +
                        ToString(trends.y_trend.kind) + ", " + q.model +
                        " /preprocessing) is removed from u and y before y - G u");
    }
  }

  // The tones the metrics report, and the band of the broadband figures (with the model error
  // and the noise floor of a recorded log).
  AttenuationInputs in;
  in.tone_hz = q.tones_hz;
  if (in.tone_hz.empty() && mf) {
    for (const auto& t : mf->tones) in.tone_hz.push_back(t.frequency_hz);
  }
  if (!log.truth && !q.keep_clipped) FillClipped(log, fs, in.tone_hz, y0, &s.notes);
  AttenuationOptions ao;
  std::tie(ao.band_lo_hz, ao.band_hi_hz) = ChooseBand(q, log, recorded_u, y0, fs, in, &s.notes);

  // Actuator limits.
  const ClosedLoopOptions lo = LoopOptions(q, log, m);
  s.saturation = lo.limits.saturation;
  s.rate_limit = lo.limits.rate;

  // Controller and its reference.
  std::unique_ptr<FeedforwardController> controller = MakeController(design);
  Eigen::MatrixXd reference;
  if (controller->references() > 0) {
    if (!log.x || log.x->channels() != controller->references()) {
      throw InputError(q.log + ": the " + s.method + " controller needs " +
                       std::to_string(controller->references()) +
                       " reference channel(s) (dataset /x), the log has " +
                       std::to_string(log.x ? log.x->channels() : 0));
    }
    reference = log.x->data;
    const auto* lms = std::get_if<MeLmsDesign>(&design.method_design);
    if (lms != nullptr && !lms->options.normalized) {
      const LmsStepBound b =
          EstimateLmsStepBound(lms->plant_fir, WeightedReference(lms->options, fs, reference),
                               lms->options.taps, lms->options.bound_samples);
      if (lms->mu >= b.mu_max_eigen) {
        s.notes.push_back("mu " + ShortNumber(lms->mu) +
                          " is at or above 1/lambda_max = " + ShortNumber(b.mu_max_eigen) +
                          " of this log's filtered reference (eq. 7)");
      }
    }
  }
  s.controller = controller->Describe();

  const ClosedLoopResult loop = RunClosedLoop(plant, y0, reference, fs, *controller, lo);
  // A note on the limits only when one was reached: a note on every run ("actuators saturate
  // at +-10") reads as a warning the run does not deserve. The largest fraction is named.
  if (loop.saturated_fraction.size() > 0 && loop.saturated_fraction.maxCoeff() > 0) {
    Eigen::Index worst = 0;
    const double fraction = loop.saturated_fraction.maxCoeff(&worst);
    const double limit = worst < lo.limits.saturation.size() ? lo.limits.saturation(worst) : 0.0;
    const std::string name = static_cast<std::size_t>(worst) < design.actuator_names.size()
                                 ? design.actuator_names[static_cast<std::size_t>(worst)]
                                 : "u" + std::to_string(worst + 1);
    const std::string source = q.saturation ? std::string("--saturation")
                                            : std::string(
                                                  "the simulated plant's actuator limit; "
                                                  "--saturation to change");
    s.notes.push_back("actuator " + name + " was limited in " + ShortNumber(100.0 * fraction, 3) +
                      " % of the samples, the largest saturated fraction (" +
                      (limit > 0 ? "limit +-" + ShortNumber(limit) + ": " + source
                                 : std::string("--rate-limit")) +
                      ")");
  }
  s.status = loop.diverged ? "diverged" : "ok";
  s.divergence = loop.divergence;
  s.diverged_at_s = loop.diverged_at_s;
  if (loop.diverged && !q.allow_divergence) {
    throw NumericalError("replay: " + loop.divergence + "; the controller was stopped. " +
                         DivergenceHint(design) + " (--allow-divergence writes the record)");
  }

  // Metrics.
  in.fs = fs;
  in.sensor_names = log.y.names;
  in.sensor_units = log.y.units;
  in.actuator_names = design.actuator_names;
  in.actuator_units = design.actuator_units;
  in.saturated_fraction = loop.saturated_fraction;
  if (q.window) std::tie(ao.steady_start_s, ao.steady_end_s) = ParseSpan(*q.window, "--window");
  for (const auto& w : q.eval_windows) {
    ao.windows.push_back(ParseEvalWindow(w, static_cast<double>(log.samples()) / fs));
  }
  s.loop_options = lo;
  s.metrics_options = ao;
  try {
    s.metrics = ComputeAttenuation(y0, loop.y, loop.u, in, ao, noise);
  } catch (const Error& e) {
    // The metrics name their own fields; say which flags set them.
    if (e.kind() != ErrorKind::kUsage) throw;
    throw UsageError(std::string("--window/--eval-window/--tones/--band: ") + e.what());
  }

  // The batch methods' repetitions and decays along the predicted directions.
  std::vector<DirectionPrediction> predictions;
  for (const auto& p : design.predictions) {
    const DirectionPrediction dp{p.frequency_hz, p.iteration.coordinates, p.iteration.contraction,
                                 p.plant_eigenvalues};
    predictions.push_back(dp);
  }
  BatchMetrics batch =
      ComputeBatchMetrics(loop.y, y0, noise, fs, controller->RepetitionSamples(), predictions);
  s.repetitions = std::move(batch.repetitions);
  s.directions = std::move(batch.directions);

  Provenance prov;
  prov.command_line = q.command_line;
  prov.options = FieldsToToml(lo, "replay_loop") + "\n" + FieldsToToml(ao, "replay_metrics");
  for (const auto& path : inputs) prov.inputs.push_back({path, Sha256File(path)});
  ReplayRecord record{&log, &design, &loop, &y0, &s};
  WriteReplayFile(record, q.output, prov, inputs);
  return s;
}

}  // namespace vibiso
