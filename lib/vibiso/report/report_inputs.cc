#include "vibiso/report/report_inputs.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <variant>

#include "vibiso/core/error.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/feedforward_file.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/isolated_read.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

constexpr const char* kAccepted =
    "vibiso report reads vibiso.replay, vibiso.model and vibiso.ff files";

InputProvenance ReadHeader(const h5::File& f, const std::string& path, const SchemaId& schema) {
  InputProvenance p;
  p.path = path;
  p.schema = schema.name;
  p.schema_version = h5::CheckSchema(f, schema.name, schema.version);
  p.method = f.GetString("method", "");
  p.provenance = h5::ReadProvenance(f);
  p.sha256 = Sha256File(path);
  return p;
}

// The header alone, for files whose contents a typed reader of files/ reads.
InputProvenance ReadHeader(const std::string& path, const SchemaId& schema) {
  if (!InCheckedRead()) {
    return ReadIsolated(path, kHdf5Library, [&] { return ReadHeader(path, schema); });
  }
  const h5::File f(path, h5::File::Mode::kRead);
  return ReadHeader(f, path, schema);
}

std::vector<std::string> NamesOf(const h5::File& f, const std::string& dataset) {
  if (!f.HasDataset(dataset)) return {};
  h5::Dataset d = f.OpenDataset(dataset);
  return d.HasAttribute("channel_names") ? d.GetStrings("channel_names")
                                         : std::vector<std::string>{};
}

std::vector<std::string> UnitsOf(const h5::File& f, const std::string& dataset) {
  if (!f.HasDataset(dataset)) return {};
  h5::Dataset d = f.OpenDataset(dataset);
  return d.HasAttribute("units") ? d.GetStrings("units") : std::vector<std::string>{};
}

Eigen::VectorXd VectorOr(const h5::Location& g, const std::string& name) {
  return g.HasDataset(name) ? g.ReadVector(name) : Eigen::VectorXd();
}

std::vector<std::string> StringsOr(const h5::Object& o, const std::string& name) {
  return o.HasAttribute(name) ? o.GetStrings(name) : std::vector<std::string>{};
}

std::vector<double> ToStd(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// Modes of a discrete state matrix: z = eig(A), s = ln(z) fs, f = |Im s| / 2 pi, zeta = -Re s /
// |s|.
std::vector<ModeRow> ModesOfDiscreteA(const Eigen::MatrixXd& a, double fs) {
  std::vector<ModeRow> rows;
  if (a.rows() == 0) return rows;
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const std::complex<double> z = es.eigenvalues()(i);
    if (z.imag() < 0) continue;
    ModeRow r;
    r.magnitude = std::abs(z);
    const std::complex<double> s = std::log(z) * fs;
    r.frequency_hz = std::abs(s.imag()) / (2 * M_PI);
    r.damping_ratio = std::abs(s) > 0 ? -s.real() / std::abs(s) : 1.0;
    rows.push_back(r);
  }
  std::sort(rows.begin(), rows.end(),
            [](const ModeRow& x, const ModeRow& y) { return x.frequency_hz < y.frequency_hz; });
  return rows;
}

}  // namespace

ReportInputKind ClassifyReportInput(const std::string& path) {
  if (!InCheckedRead()) {
    return ReadIsolated(path, kHdf5Library, [&] { return ClassifyReportInput(path); });
  }
  h5::File f(path, h5::File::Mode::kRead);
  if (f.AttributeKind("schema") != h5::AttrKind::kString)
    throw InputError(path +
                     ": HDF5 file but not a vibiso file (no string root attribute "
                     "'schema'); " +
                     kAccepted);
  const std::string schema = f.GetString("schema");
  if (schema == kReplaySchema.name) return ReportInputKind::kReplay;
  if (schema == kModelSchema.name) return ReportInputKind::kModel;
  if (schema == kFeedforwardSchema.name) return ReportInputKind::kFeedforward;
  if (schema == kLogSchema.name)
    throw InputError(path +
                     ": schema is 'vibiso.log' (a log: replay it first with vibiso "
                     "replay); " +
                     kAccepted);
  throw InputError(path + ": schema is '" + schema + "'; " + kAccepted);
}

ReplayInput ReadReplayInput(const std::string& path, bool series) {
  if (!InCheckedRead()) {
    return ReadIsolated(path, kHdf5Library, [&] { return ReadReplayInput(path, series); });
  }
  h5::File f(path, h5::File::Mode::kRead);
  ReplayInput r;
  r.file = ReadHeader(f, path, kReplaySchema);
  r.plant = f.GetString("plant", "");
  r.status = f.GetString("status", "");
  r.controller = f.GetString("controller", "");
  r.notes = StringsOr(f, "notes");
  r.fs = f.GetDouble("sample_rate_hz");
  r.samples = f.GetInt("n_samples");
  r.sensor_names = NamesOf(f, "y");
  r.sensor_units = UnitsOf(f, "y");
  r.actuator_names = NamesOf(f, "u");
  r.actuator_units = UnitsOf(f, "u");
  if (!f.HasGroup("metrics"))
    throw InputError(path + ": missing group /metrics (every replay file has it)");
  h5::Group m = f.OpenGroup("metrics");
  const std::string text = m.GetString("json");
  try {
    r.metrics = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(path + ":/metrics attribute 'json' is not valid JSON: " + e.what());
  }
  if (!r.metrics.is_object())
    throw InputError(path + ":/metrics attribute 'json' is not a JSON object");
  r.envelope_time_s = VectorOr(m, "envelope_time_s");
  r.envelope_before = VectorOr(m, "envelope_before");
  r.envelope_after = VectorOr(m, "envelope_after");
  if (r.envelope_before.size() != r.envelope_time_s.size() ||
      r.envelope_after.size() != r.envelope_time_s.size())
    throw InputError(path +
                     ":/metrics: envelope_time_s, envelope_before and envelope_after "
                     "differ in length");
  r.envelope_unit = m.GetString("envelope_unit", "");
  if (f.HasGroup("repetitions")) {
    h5::Group g = f.OpenGroup("repetitions");
    RepetitionsInput p;
    p.repetition_samples =
        g.HasAttribute("repetition_samples") ? g.GetInt("repetition_samples") : 0;
    p.repetitions_to_20db =
        g.HasAttribute("repetitions_to_20db") ? g.GetInt("repetitions_to_20db") : -1;
    p.time_s = VectorOr(g, "time_s");
    p.error_rms = VectorOr(g, "error_rms");
    p.uncontrolled_rms = VectorOr(g, "uncontrolled_rms");
    p.frequencies_hz = VectorOr(g, "frequencies_hz");
    if (g.HasDataset("tone_residual")) p.tone_residual = g.ReadMatrix("tone_residual");
    if (g.HasDataset("tone_uncontrolled")) p.tone_uncontrolled = g.ReadMatrix("tone_uncontrolled");
    p.final_tone_attenuation_db = VectorOr(g, "final_tone_attenuation_db");
    if (p.error_rms.size() != p.time_s.size() || p.uncontrolled_rms.size() != p.time_s.size())
      throw InputError(path +
                       ":/repetitions: time_s, error_rms and uncontrolled_rms differ in length");
    r.repetitions = std::move(p);
  }
  if (f.HasGroup("directions")) {
    h5::Group d = f.OpenGroup("directions");
    for (std::size_t k = 0;; ++k) {
      const std::string name = std::to_string(k);
      if (!d.HasGroup(name)) break;
      h5::Group g = d.OpenGroup(name);
      DirectionInput x;
      x.frequency_hz = g.GetDouble("frequency_hz");
      if (g.HasDataset("magnitude")) x.magnitude = g.ReadMatrix("magnitude");
      x.predicted_contraction = VectorOr(g, "predicted_contraction");
      x.measured_contraction = VectorOr(g, "measured_contraction");
      x.predicted_repetitions_to_20db = VectorOr(g, "predicted_repetitions_to_20db");
      x.measured_repetitions_to_20db = VectorOr(g, "measured_repetitions_to_20db");
      x.observed_repetitions_to_20db = VectorOr(g, "observed_repetitions_to_20db");
      x.plant_eigenvalues = VectorOr(g, "plant_eigenvalues");
      r.directions.push_back(std::move(x));
    }
  }
  // Files written before /actuator_limits was added do not state the limits: none shown.
  if (f.HasGroup("actuator_limits")) {
    h5::Group g = f.OpenGroup("actuator_limits");
    r.saturation = g.ReadVector("saturation");
    r.rate_limit = g.ReadVector("rate");
    const auto m = static_cast<Eigen::Index>(r.actuator_names.size());
    if (r.saturation.size() != m || r.rate_limit.size() != m) {
      throw InputError(path + ":/actuator_limits: expected " + std::to_string(m) +
                       " entries (one per actuator) in saturation and rate");
    }
  }
  if (series) {
    ReplaySeries s;
    for (const char* name : {"y", "uncontrolled", "u", "u_command"}) {
      if (!f.HasDataset(name))
        throw InputError(path + ": missing dataset /" + name + " (every replay file has it)");
    }
    s.y = f.ReadMatrix("y");
    s.uncontrolled = f.ReadMatrix("uncontrolled");
    s.u = f.ReadMatrix("u");
    s.u_command = f.ReadMatrix("u_command");
    if (s.y.rows() != r.samples || s.uncontrolled.rows() != r.samples || s.u.rows() != r.samples ||
        s.u_command.rows() != r.samples)
      throw InputError(path + ": /y, /uncontrolled, /u and /u_command must have n_samples = " +
                       std::to_string(r.samples) + " rows");
    if (s.y.cols() != s.uncontrolled.cols() || s.u.cols() != s.u_command.cols())
      throw InputError(path + ": /y and /uncontrolled (or /u and /u_command) differ in columns");
    r.series = std::move(s);
  }
  return r;
}

// The model is read by the same reader as synthesize and replay use (files/model_file.h), which
// checks every group it reads; the report keeps what it shows.
ModelInput ReadModelInput(const std::string& path) {
  // One checked read of the whole input (its header and body), not one per part.
  if (!InCheckedRead())
    return ReadIsolated(path, kHdf5Library, [&] { return ReadModelInput(path); });
  ModelInput r;
  r.file = ReadHeader(path, kModelSchema);
  const ModelFile mf = ReadModelFile(path);
  r.fs = mf.fs;
  r.output_names = mf.output_names;
  r.input_names = mf.input_names;
  r.output_units = mf.output_units;
  r.input_units = mf.input_units;
  r.evidence = mf.evidence;
  r.order_selection = mf.order_selection;
  if (mf.corrupted) {
    r.order = mf.corrupted->order();
    r.damping_threshold = mf.damping_threshold;
    r.suggested_threshold = mf.suggested_threshold;
    for (const Mode& m : mf.modes) {
      if (m.z.imag() < 0) continue;  // the conjugate member of a pair
      // |z| is the pole radius for every method; the residue magnitude has its own column.
      ModeRow row;
      row.frequency_hz = m.frequency_hz;
      row.damping_ratio = m.damping_ratio;
      row.magnitude = std::abs(m.z);
      row.residue = m.magnitude;
      row.disturbance = m.disturbance;
      r.modes.push_back(row);
    }
    std::stable_sort(r.modes.begin(), r.modes.end(), [](const ModeRow& a, const ModeRow& b) {
      return a.frequency_hz < b.frequency_hz;
    });
    if (!mf.tones.empty()) {
      for (const SensorTone& t : mf.tones) r.tone_hz.push_back(t.frequency_hz);
      r.tone_se_hz = ToStd(mf.tone_frequency_se_hz);
    } else {
      for (const ModeRow& m : r.modes)
        if (m.disturbance) r.tone_hz.push_back(m.frequency_hz);
    }
  } else if (mf.state_space) {
    r.order = mf.state_space->states();
    r.modes = ModesOfDiscreteA(mf.state_space->A, r.fs);
  }
  return r;
}

namespace {

Eigen::VectorXd Flattened(const Eigen::MatrixXd& m) {
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

LqffInput LqffInputOf(const LqffDesign& d) {
  LqffInput l;
  l.model = d.model;
  l.model_description = d.model_description;
  l.discrete = d.discrete_design;
  l.state_names = d.state_names;
  l.state_units = d.state_units;
  l.input_name = d.input_name;
  l.input_unit = d.input_unit;
  l.disturbance_name = d.disturbance_name;
  l.disturbance_unit = d.disturbance_unit;
  l.K = Flattened(d.K);
  for (const Eigen::MatrixXd& kf : d.feedforward) l.Kf.push_back(Flattened(kf));
  l.poles_real = d.poles.real();
  l.poles_imag = d.poles.imag();
  l.bode_hz = d.bode_frequency_hz;
  l.bode_open_loop = d.bode_open_loop;
  l.bode_lqr = d.bode_lqr;
  l.bode_lqr_ff = d.bode_lqr_ff;
  l.dc_gain_reduction = d.dc_gain_reduction;
  l.relative_residual = d.relative_residual;
  return l;
}

PredictionInput PredictionInputOf(const std::vector<ConvergencePrediction>& predictions) {
  const auto n = static_cast<Eigen::Index>(predictions.size());
  const Eigen::Index q = predictions[0].iteration.contraction.size();
  PredictionInput p;
  p.frequencies_hz.resize(n);
  p.spectral_radius.resize(n);
  p.norm.resize(n);
  p.contraction.resize(n, q);
  bool plant_eigenvalues = true;
  for (Eigen::Index k = 0; k < n; ++k) {
    const ConvergencePrediction& c = predictions[static_cast<size_t>(k)];
    p.frequencies_hz(k) = c.frequency_hz;
    p.spectral_radius(k) = c.iteration.spectral_radius;
    p.norm(k) = c.iteration.norm;
    p.contraction.row(k) = c.iteration.contraction.transpose();
    plant_eigenvalues = plant_eigenvalues && c.plant_eigenvalues.size() == q;
  }
  if (plant_eigenvalues) {
    p.plant_eigenvalues.resize(n, q);
    for (Eigen::Index k = 0; k < n; ++k) {
      p.plant_eigenvalues.row(k) =
          predictions[static_cast<size_t>(k)].plant_eigenvalues.transpose();
    }
  }
  return p;
}

}  // namespace

// The design is read by the same reader as replay and synthesize use (files/feedforward_file.h),
// which checks every group of the schema; the report keeps what it shows.
FeedforwardInput ReadFeedforwardInput(const std::string& path) {
  // One checked read of the whole input (its header and body), not one per part.
  if (!InCheckedRead())
    return ReadIsolated(path, kHdf5Library, [&] { return ReadFeedforwardInput(path); });
  FeedforwardInput r;
  r.file = ReadHeader(path, kFeedforwardSchema);
  const FeedforwardDesign d = ReadFeedforwardFile(path);
  r.fs = d.fs;
  r.actuator_names = d.actuator_names;
  r.actuator_units = d.actuator_units;
  r.sensor_names = d.sensor_names;
  r.sensor_units = d.sensor_units;
  if (const auto* lqff = std::get_if<LqffDesign>(&d.method_design)) r.lqff = LqffInputOf(*lqff);
  if (!d.predictions.empty()) r.prediction = PredictionInputOf(d.predictions);
  if (const auto* fdcb = std::get_if<FrequencyDomainClearBoxDesign>(&d.method_design)) {
    // lambda_i(G G^H) of the design's plant response at each controlled frequency, descending.
    const std::vector<double>& hz = fdcb->options.frequencies_hz;
    r.fdcb_frequencies_hz =
        Eigen::Map<const Eigen::VectorXd>(hz.data(), static_cast<Eigen::Index>(hz.size()));
    const auto q = static_cast<Eigen::Index>(d.sensor_names.size());
    r.fdcb_plant_eigenvalues.resize(static_cast<Eigen::Index>(fdcb->plant_response.size()), q);
    for (size_t i = 0; i < fdcb->plant_response.size(); ++i) {
      const Eigen::MatrixXcd& g = fdcb->plant_response[i];
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(g * g.adjoint(), Eigen::EigenvaluesOnly);
      r.fdcb_plant_eigenvalues.row(static_cast<Eigen::Index>(i)) =
          es.eigenvalues().reverse().transpose();
    }
  }
  return r;
}

}  // namespace vibiso
