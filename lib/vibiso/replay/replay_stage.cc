#include "vibiso/replay/replay_stage.h"

#include <cmath>
#include <sstream>

#include "vibiso/control/feedforward_file.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/ident/model_file.h"
#include "vibiso/io/atomic_output.h"
#include "vibiso/io/checksum.h"
#include "vibiso/io/log_file.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/plant/simulate.h"
#include "vibiso/replay/replay_file.h"
#include "vibiso/scenario/scenario.h"

namespace vibiso {
namespace {

ReplayPlant PlantFromModel(const ModelFile& mf) {
  ReplayPlant p;
  if (mf.state_space) {
    p.state_space = *mf.state_space;
    p.source = "identified: OKID state space (" + std::to_string(mf.state_space->states()) +
               " states, " + mf.path + ")";
  } else if (mf.disturbance_free) {
    p.state_space = ArxCanonical(*mf.disturbance_free);
    p.state_space->dt = 1.0 / mf.fs;
    p.source = "identified: disturbance-free ARX of order " +
               std::to_string(mf.disturbance_free->order()) + " (" + mf.path + ")";
  } else if (mf.fir) {
    p.fir = *mf.fir;
    p.source = "identified: FIR of " + std::to_string(mf.fir->length()) + " taps (" + mf.path + ")";
  } else {
    throw InputError(mf.path + ": the model file holds no plant model (okid, clearbox or fir)");
  }
  return p;
}

Eigen::MatrixXd ResponseTo(const ReplayPlant& p, const Eigen::MatrixXd& u) {
  return p.state_space ? SimulateDiscrete(*p.state_space, u) : SimulateFir(*p.fir, u);
}

// "none", one value, or m comma-separated values (>= 0; 0 = none on that actuator).
Eigen::VectorXd ParseLimits(const std::string& text, Eigen::Index m, const std::string& option) {
  if (text == "none") return Eigen::VectorXd::Zero(m);
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v) || v < 0) {
      throw UsageError(option + ": expected 'none', a value >= 0 or " + std::to_string(m) +
                       " comma-separated values, got '" + text + "'");
    }
    values.push_back(v);
  }
  if (values.size() == 1) return Eigen::VectorXd::Constant(m, values[0]);
  if (static_cast<Eigen::Index>(values.size()) != m) {
    throw UsageError(option + ": expected 1 or " + std::to_string(m) +
                     " values (one per "
                     "actuator), got " +
                     std::to_string(values.size()));
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), m);
}

double ParseTime(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < 0) {
    throw UsageError(option + ": expected a time >= 0 in s, got '" + text + "'");
  }
  return v;
}

// "T0:T1" with either side possibly empty (-1 = automatic).
std::pair<double, double> ParseSpan(const std::string& text, const std::string& option) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) {
    throw UsageError(option + ": expected T0:T1 in seconds (either may be empty), got '" + text +
                     "'");
  }
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  return {a.empty() ? -1.0 : ParseTime(a, option), b.empty() ? -1.0 : ParseTime(b, option)};
}

double ActuatorLimitOfScenario(const LogTruth& truth) {
  if (truth.scenario.empty()) return 0.0;
  const Scenario s = ResolveScenario(truth.scenario, "log truth scenario");
  return MakeBuiltinPlant(s.plant.name, s.plant.parameters).actuator_limit;
}

std::string DivergenceHint(const FeedforwardDesign& d) {
  switch (d.method) {
    case FeedforwardMethod::kMeLms:
      return "check the sign and delay of the controller's plant model (synthesize --plant, "
             "--model-scale, --model-delay) or lower mu (now " +
             ShortNumber(d.mu) + ")";
    case FeedforwardMethod::kSineCosine:
    case FeedforwardMethod::kAdaptiveBasis:
      return "check the disturbance-free model against the plant, or raise the forgetting "
             "factor";
  }
  return "";
}

}  // namespace

ReplaySummary RunReplay(const ReplayRequest& q) {
  if (q.output.empty()) throw UsageError("-o: expected the replay file to write (REPLAY.h5)");
  if (q.model.empty()) throw UsageError("--model: expected the model file (MODEL.h5)");
  if (q.ff.empty()) throw UsageError("--ff: expected the feedforward file (FF.h5)");
  if (q.log.empty()) throw UsageError("--log: expected the log to replay (LOG.h5)");
  const std::vector<std::string> inputs = {q.model, q.ff, q.log};
  CheckOutputPath(q.output, inputs);

  const Log log = ReadLog(q.log);
  const ModelFile mf = ReadModelFile(q.model);
  const FeedforwardDesign design = ReadFeedforwardFile(q.ff);
  const double fs = log.fs();
  auto same_fs = [&](double other, const std::string& what) {
    if (std::abs(other - fs) > 1e-9 * fs) {
      throw InputError(what + ": sample rate " + ShortNumber(other) +
                       " Hz differs from the log's " + ShortNumber(fs) + " Hz (" + q.log + ")");
    }
  };
  same_fs(mf.fs, q.model);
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
  s.method = ToString(design.method);
  s.output = q.output;
  s.fs = fs;
  s.samples = log.samples();

  // Plant and the uncontrolled record.
  std::string which = q.plant;
  if (which == "auto") which = log.truth && log.truth->plant ? "truth" : "model";
  ReplayPlant plant;
  bool identified = false;  // plant is the model file's (reused for y - G u below)
  Eigen::MatrixXd y0;
  Eigen::MatrixXd noise;
  if (which == "truth") {
    if (!log.truth || !log.truth->plant) {
      throw UsageError("--plant truth: " + q.log +
                       " is a recorded log (no /truth/plant); use "
                       "--plant model");
    }
    plant.state_space = *log.truth->plant;
    plant.source = "true plant (" + q.log + " /truth/plant)";
  } else if (which == "model") {
    plant = PlantFromModel(mf);
    identified = true;
  } else {
    throw UsageError("--plant: expected auto, truth or model, got '" + q.plant + "'");
  }
  s.plant_source = plant.source;
  if (log.truth) {
    y0 = log.truth->disturbance.data;
    if (!log.truth->sensor_noise.empty()) {
      noise = log.truth->sensor_noise.data;
      y0 += noise;
    }
  } else {
    // The output disturbance as the identified model sees it.
    ReplayPlant from_model;
    const ReplayPlant& g = identified ? plant : (from_model = PlantFromModel(mf));
    y0 = log.y.data;
    if (log.u.channels() > 0) y0 -= ResponseTo(g, log.u.data);
    s.notes.push_back("recorded log: the uncontrolled record is y - G u with G identified (" +
                      g.source + "); it holds what the model gets wrong");
  }

  // Actuator limits.
  ClosedLoopOptions lo;
  if (q.saturation) {
    lo.limits.saturation = ParseLimits(*q.saturation, m, "--saturation");
  } else {
    const double limit = log.truth ? ActuatorLimitOfScenario(*log.truth) : 0.0;
    lo.limits.saturation = Eigen::VectorXd::Constant(m, limit);
    if (limit > 0) {
      s.notes.push_back("actuators saturate at +-" + ShortNumber(limit) +
                        " (the simulated plant's actuator limit; --saturation to change)");
    }
  }
  if (q.rate_limit) lo.limits.rate = ParseLimits(*q.rate_limit, m, "--rate-limit");
  lo.snapshot_interval_s = q.snapshot_interval_s;
  lo.divergence_db = q.divergence_db;
  lo.adapt_start_s = q.adapt_start_s;
  lo.progress = q.progress;
  s.saturation = lo.limits.saturation;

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
    if (design.method == FeedforwardMethod::kMeLms && design.plant_fir && !design.lms.normalized) {
      const LmsStepBound b =
          EstimateLmsStepBound(*design.plant_fir, WeightedReference(design.lms, fs, reference),
                               design.lms.taps, design.lms.bound_samples);
      if (design.mu >= b.mu_max_eigen) {
        s.notes.push_back("mu " + ShortNumber(design.mu) +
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
    for (const auto& t : mf.tones) in.tone_hz.push_back(t.frequency_hz);
  }
  AttenuationOptions ao;
  if (q.window) std::tie(ao.steady_start_s, ao.steady_end_s) = ParseSpan(*q.window, "--window");
  for (const auto& w : q.eval_windows) {
    const size_t eq = w.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--eval-window: expected NAME=T0:T1, got '" + w + "'");
    }
    MetricsWindow mw;
    mw.name = w.substr(0, eq);
    std::tie(mw.start_s, mw.end_s) = ParseSpan(w.substr(eq + 1), "--eval-window " + mw.name);
    if (mw.start_s < 0) mw.start_s = 0;
    if (mw.end_s < 0) mw.end_s = static_cast<double>(log.samples()) / fs;
    ao.windows.push_back(mw);
  }
  try {
    s.metrics = ComputeAttenuation(y0, loop.y, loop.u, in, ao, noise);
  } catch (const Error& e) {
    // The metrics name their own fields; say which flags set them.
    if (e.kind() != ErrorKind::kUsage) throw;
    throw UsageError(std::string("--window/--eval-window/--tones: ") + e.what());
  }

  Provenance prov;
  prov.command_line = q.command_line;
  for (const auto& path : inputs) prov.inputs.push_back({path, Sha256File(path)});
  ReplayRecord record{&log, &design, &loop, &y0, &s};
  WriteReplayFile(record, q.output, prov, inputs);
  return s;
}

std::string ReplaySummary::BriefReport() const {
  std::ostringstream o;
  o << "replay: " << method << " on " << plant_source << ", " << samples << " samples at "
    << ShortNumber(fs) << " Hz\n";
  o << controller;
  if (!controller.empty() && controller.back() != '\n') o << "\n";
  if (status == "diverged") o << "DIVERGED: " << divergence << "\n";
  o << metrics.BriefReport();
  for (const auto& n : notes) o << "note: " << n << "\n";
  return o.str();
}

nlohmann::json ReplaySummary::ToJson() const {
  nlohmann::json j = metrics.ToJson();
  j["method"] = method;
  j["plant"] = plant_source;
  j["output"] = output;
  j["status"] = status;
  j["divergence"] = divergence.empty() ? nlohmann::json(nullptr) : nlohmann::json(divergence);
  j["diverged_at_s"] =
      status == "diverged" ? nlohmann::json(diverged_at_s) : nlohmann::json(nullptr);
  j["notes"] = notes;
  return j;
}

}  // namespace vibiso
