#include "vibiso/report/report_inputs.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

constexpr const char* kAccepted =
    "vibiso report reads vibiso.replay, vibiso.model and vibiso.ff files";

InputProvenance ReadHeader(const h5::File& f, const std::string& path, const char* schema,
                           int version) {
  InputProvenance p;
  p.path = path;
  p.schema = schema;
  p.schema_version = h5::CheckSchema(f, schema, version);
  p.method = f.GetString("method", "");
  p.provenance = h5::ReadProvenance(f);
  p.sha256 = Sha256File(path);
  return p;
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
  h5::File f(path, h5::File::Mode::kRead);
  ReplayInput r;
  r.file = ReadHeader(f, path, kReplaySchema.name, kReplaySchema.version);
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

ModelInput ReadModelInput(const std::string& path) {
  h5::File f(path, h5::File::Mode::kRead);
  ModelInput r;
  r.file = ReadHeader(f, path, kModelSchema.name, kModelSchema.version);
  r.fs = f.GetDouble("sample_rate_hz");
  r.output_names = StringsOr(f, "output_names");
  r.input_names = StringsOr(f, "input_names");
  if (f.HasGroup("clearbox")) {
    h5::Group g = f.OpenGroup("clearbox");
    r.order = g.HasAttribute("order") ? g.GetInt("order") : 0;
    r.damping_threshold = g.GetDouble("damping_threshold");
    r.suggested_threshold = g.GetDouble("suggested_threshold");
    if (g.HasGroup("modes")) {
      h5::Group m = g.OpenGroup("modes");
      const Eigen::VectorXd fr = m.ReadVector("frequency_hz"), z = m.ReadVector("damping_ratio"),
                            mag = m.ReadVector("magnitude"), dist = m.ReadVector("disturbance"),
                            zi = m.ReadVector("z_imag");
      const Eigen::Index n = fr.size();
      if (z.size() != n || mag.size() != n || dist.size() != n || zi.size() != n)
        throw InputError(path + ":/clearbox/modes: the per-mode lists differ in length");
      for (Eigen::Index i = 0; i < n; ++i) {
        if (zi(i) < 0) continue;  // the conjugate member of a pair
        r.modes.push_back({fr(i), z(i), mag(i), dist(i) != 0.0});
      }
      std::stable_sort(r.modes.begin(), r.modes.end(), [](const ModeRow& a, const ModeRow& b) {
        return a.frequency_hz < b.frequency_hz;
      });
    }
    if (g.HasGroup("tones")) {
      h5::Group t = g.OpenGroup("tones");
      r.tone_hz = ToStd(t.ReadVector("frequency_hz"));
      r.tone_se_hz = ToStd(VectorOr(t, "frequency_se_hz"));
    } else {
      for (const ModeRow& m : r.modes)
        if (m.disturbance) r.tone_hz.push_back(m.frequency_hz);
    }
  } else if (f.HasGroup("okid")) {
    h5::Group g = f.OpenGroup("okid");
    r.order = g.HasAttribute("order") ? g.GetInt("order") : 0;
    if (g.HasDataset("model/A")) r.modes = ModesOfDiscreteA(g.ReadMatrix("model/A"), r.fs);
  }
  return r;
}

FeedforwardInput ReadFeedforwardInput(const std::string& path) {
  h5::File f(path, h5::File::Mode::kRead);
  FeedforwardInput r;
  r.file = ReadHeader(f, path, kFeedforwardSchema.name, kFeedforwardSchema.version);
  r.fs = f.GetDouble("sample_rate_hz", 0.0);
  r.actuator_names = StringsOr(f, "actuator_names");
  r.actuator_units = StringsOr(f, "actuator_units");
  r.sensor_names = StringsOr(f, "sensor_names");
  r.sensor_units = StringsOr(f, "sensor_units");
  if (r.file.method == "lqff" && f.HasGroup("lqff")) {
    h5::Group g = f.OpenGroup("lqff");
    LqffInput l;
    l.model = g.GetString("model", "");
    l.model_description = g.GetString("model_description", "");
    l.discrete = g.GetDouble("discrete_design", 0.0) != 0.0;
    l.state_names = StringsOr(g, "state_names");
    l.state_units = StringsOr(g, "state_units");
    l.input_name = g.GetString("input_name", "u");
    l.input_unit = g.GetString("input_unit", "");
    l.disturbance_name = g.GetString("disturbance_name", "w");
    l.disturbance_unit = g.GetString("disturbance_unit", "");
    l.K = g.ReadVector("K");
    for (int k = 0;; ++k) {
      const std::string name = "Kf_" + std::to_string(k);
      if (!g.HasDataset(name)) break;
      l.Kf.push_back(g.ReadVector(name));
    }
    l.poles_real = VectorOr(g, "poles_real");
    l.poles_imag = VectorOr(g, "poles_imag");
    if (g.HasGroup("bode")) {
      h5::Group b = g.OpenGroup("bode");
      l.bode_hz = VectorOr(b, "frequency_hz");
      l.bode_open_loop = VectorOr(b, "open_loop");
      l.bode_lqr = VectorOr(b, "lqr");
      l.bode_lqr_ff = VectorOr(b, "lqr_ff");
      const Eigen::Index n = l.bode_hz.size();
      if (l.bode_open_loop.size() != n || l.bode_lqr.size() != n ||
          (l.bode_lqr_ff.size() != 0 && l.bode_lqr_ff.size() != n))
        throw InputError(path + ":/lqff/bode: the curves differ in length from frequency_hz");
    }
    l.dc_gain_reduction = g.GetDouble("dc_gain_reduction");
    l.relative_residual = g.GetDouble("relative_residual");
    r.lqff = std::move(l);
  }
  if (f.HasGroup("prediction")) {
    h5::Group g = f.OpenGroup("prediction");
    PredictionInput p;
    p.frequencies_hz = VectorOr(g, "frequencies_hz");
    p.spectral_radius = VectorOr(g, "spectral_radius");
    p.norm = VectorOr(g, "norm");
    if (g.HasDataset("contraction")) p.contraction = g.ReadMatrix("contraction");
    if (g.HasDataset("plant_eigenvalues")) p.plant_eigenvalues = g.ReadMatrix("plant_eigenvalues");
    r.prediction = std::move(p);
  }
  if (r.file.method == "fdcb" && f.HasDataset("fdcb/plant_response_real")) {
    const Eigen::MatrixXd re = f.ReadMatrix("fdcb/plant_response_real");
    const Eigen::MatrixXd im = f.ReadMatrix("fdcb/plant_response_imag");
    const Eigen::Index q = static_cast<Eigen::Index>(r.sensor_names.size());
    const Eigen::Index m = static_cast<Eigen::Index>(r.actuator_names.size());
    r.fdcb_frequencies_hz = VectorOr(f, "fdcb/frequencies_hz");
    if (re.rows() != im.rows() || re.cols() != im.cols() || re.cols() != q * m ||
        re.rows() != r.fdcb_frequencies_hz.size())
      throw InputError(path + ":/fdcb/plant_response_real: expected (frequencies, q m) = (" +
                       std::to_string(r.fdcb_frequencies_hz.size()) + ", " + std::to_string(q * m) +
                       ") like /fdcb/plant_response_imag");
    r.fdcb_plant_eigenvalues.resize(re.rows(), q);
    for (Eigen::Index i = 0; i < re.rows(); ++i) {
      Eigen::MatrixXcd g(q, m);
      for (Eigen::Index a = 0; a < q; ++a)
        for (Eigen::Index b = 0; b < m; ++b) g(a, b) = {re(i, a * m + b), im(i, a * m + b)};
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(g * g.adjoint(), Eigen::EigenvaluesOnly);
      r.fdcb_plant_eigenvalues.row(i) = es.eigenvalues().reverse().transpose();
    }
  }
  return r;
}

}  // namespace vibiso
