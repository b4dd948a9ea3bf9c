#include "vibiso/stages/replay_stage.h"

#include <cmath>
#include <sstream>
#include <variant>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/option_values.h"
#include "vibiso/dsp/detrend.h"
#include "vibiso/dsp/highpass.h"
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
#include "vibiso/replay/uncontrolled_record.h"

namespace vibiso {
namespace {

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
ClosedLoopOptions LoopOptions(const ReplayRequest& q, const Log& log, Eigen::Index m,
                              std::vector<std::string>* notes) {
  ClosedLoopOptions lo;
  if (q.saturation) {
    lo.limits.saturation = ParsePerChannel(*q.saturation, m, "--saturation", true, false);
  } else {
    const double limit = log.truth ? ActuatorLimitOfScenario(*log.truth) : 0.0;
    lo.limits.saturation = Eigen::VectorXd::Constant(m, limit);
    if (limit > 0) {
      notes->push_back("actuators saturate at +-" + ShortNumber(limit) +
                       " (the simulated plant's actuator limit; --saturation to change)");
    }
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

}  // namespace

ReplaySummary RunReplay(const ReplayRequest& q) {
  if (q.output.empty()) throw UsageError("-o: expected the replay file to write (REPLAY.h5)");
  if (q.ff.empty()) throw UsageError("--ff: expected the feedforward file (FF.h5)");
  if (q.log.empty()) throw UsageError("--log: expected the log to replay (LOG.h5)");
  std::vector<std::string> inputs = {q.ff, q.log};
  if (!q.model.empty()) inputs.push_back(q.model);
  CheckOutputPath(q.output, inputs);

  const Log log = ReadLog(q.log);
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
    s.notes.push_back("recorded log: the uncontrolled record is y - G u with G identified (" +
                      g.source + "); it holds what the model gets wrong");
    if (trends.y_trend.kind != DetrendKind::kNone) {
      s.notes.push_back("recorded log: the trend identify removed (--detrend " +
                        ToString(trends.y_trend.kind) + ", " + q.model +
                        " /preprocessing) is removed from u and y before y - G u");
    }
  }

  // Actuator limits.
  const ClosedLoopOptions lo = LoopOptions(q, log, m, &s.notes);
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
  s.status = loop.diverged ? "diverged" : "ok";
  s.divergence = loop.divergence;
  s.diverged_at_s = loop.diverged_at_s;
  if (loop.diverged && !q.allow_divergence) {
    throw NumericalError("replay: " + loop.divergence + "; the controller was stopped. " +
                         DivergenceHint(design) + " (--allow-divergence writes the record)");
  }

  // Metrics.
  AttenuationInputs in;
  in.fs = fs;
  in.sensor_names = log.y.names;
  in.sensor_units = log.y.units;
  in.actuator_names = design.actuator_names;
  in.actuator_units = design.actuator_units;
  in.saturated_fraction = loop.saturated_fraction;
  in.tone_hz = q.tones_hz;
  if (in.tone_hz.empty()) {
    if (mf) {
      for (const auto& t : mf->tones) in.tone_hz.push_back(t.frequency_hz);
    }
  }
  AttenuationOptions ao;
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
    throw UsageError(std::string("--window/--eval-window/--tones: ") + e.what());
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
