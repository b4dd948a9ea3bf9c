#include "vibiso/stages/lqff_stage.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "vibiso/control/lq/lq_preview.h"
#include "vibiso/control/lq/lqff_implementation.h"
#include "vibiso/control/lq/lqff_predictor.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/feedforward_file.h"
#include "vibiso/files/log_file.h"
#include "vibiso/plant/hampton_lq.h"

namespace vibiso {
namespace {

void CheckPositive(double v, const std::string& option) {
  if (!(v > 0) || !std::isfinite(v)) {
    throw UsageError(option + ": expected a positive number, got " + ShortNumber(v));
  }
}

double Rms(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return v.size() ? std::sqrt(v.squaredNorm() / static_cast<double>(v.size())) : 0.0;
}

std::string Complex(std::complex<double> z) {
  if (z.imag() == 0) return ShortNumber(z.real(), 5);
  return ShortNumber(z.real(), 5) + (z.imag() < 0 ? " - " : " + ") +
         ShortNumber(std::abs(z.imag()), 5) + "j";
}

void WriteTable1Csv(const std::vector<Table1Entry>& table, const std::string& path,
                    const std::string& command_line) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    f << "# Hampton et al. 1992, Table I: DC gain reduction with proportional feedforward; "
         "vibiso "
      << command_line << "\n";
    f << "w3,w11,w22,factor,paper,relative_error\n";
    f.precision(10);
    for (const Table1Entry& e : table) {
      f << e.w3 << "," << e.w11 << "," << e.w22 << "," << e.factor << "," << e.paper << ","
        << std::abs(e.factor - e.paper) / std::abs(e.paper) << "\n";
    }
    if (!f) throw OutputError(path + ": could not write the table");
  }
  out.Commit();
}

LqffSummary RunTable1(const LqffRequest& q) {
  LqffSummary s;
  s.model = "sdof";
  s.output = q.table1_csv;
  s.table1 = ReproduceTable1();
  for (const Table1Entry& e : s.table1) {
    s.table1_worst_relative_error =
        std::max(s.table1_worst_relative_error, std::abs(e.factor - e.paper) / std::abs(e.paper));
  }
  if (!q.table1_csv.empty()) {
    CheckOutputPath(q.table1_csv);
    WriteTable1Csv(s.table1, q.table1_csv, q.command_line);
  }
  return s;
}

HamptonLqWeights Weights(const LqffRequest& q, const HamptonLqModel& model) {
  HamptonLqWeights w;
  if (q.w11) w.w11 = *q.w11;
  if (q.w22) w.w22 = *q.w22;
  if (q.w3) w.w3 = *q.w3;
  if (q.rho) w.rho = *q.rho;
  w.diagonal = q.w1_diagonal;
  if (!(w.w3 > 0) || !std::isfinite(w.w3)) {
    throw UsageError("--w3: expected a positive control weight, got " + ShortNumber(w.w3));
  }
  for (double v : {w.w11, w.w22, w.rho}) {
    if (!(v >= 0) || !std::isfinite(v)) {
      throw UsageError("--w11/--w22/--rho: expected weights >= 0, got " + ShortNumber(v));
    }
  }
  if (!w.diagonal.empty() && static_cast<Eigen::Index>(w.diagonal.size()) != model.A.rows()) {
    throw UsageError("--w1: expected " + std::to_string(model.A.rows()) + " entries for model " +
                     model.name + " (one per state), got " + std::to_string(w.diagonal.size()));
  }
  return q.paper_units ? HamptonLqWeightsFromPaperUnits(model, w) : w;
}

// The design options' checks, before any file is read.
void CheckDesignRequest(const LqffRequest& q) {
  if (q.output.empty()) throw UsageError("-o: expected the design file to write (DESIGN.h5)");
  if (q.derivatives < 0 || q.derivatives > 8) {
    throw UsageError("--derivatives: expected 0 to 8, got " + std::to_string(q.derivatives));
  }
  if (q.discrete && q.derivatives > 0) {
    throw UsageError("--derivatives: the discrete design has the proportional term only (0)");
  }
  CheckPositive(q.process_noise, "--process-noise");
  CheckPositive(q.input_noise, "--input-noise");
  if (q.sensor_noise) CheckPositive(*q.sensor_noise, "--sensor-noise");
  if (!(q.bode_lo_hz > 0) || !(q.bode_hi_hz > q.bode_lo_hz) || q.bode_points < 2) {
    throw UsageError("--bode: expected 0 < LO < HI and at least 2 points");
  }
}

// The rate, the sensors and their noise the digital controller is designed for.
struct Sensors {
  std::vector<std::string> names = {"experiment acceleration", "relative position"};
  std::vector<std::string> units = {"m/s^2", "m"};
  Eigen::VectorXd noise = Eigen::VectorXd::Constant(2, kLqffDefaultSensorNoise);  // rms per sensor
  double fs = kLqffDefaultFs;                                                     // Hz
};

// Defaults, then the log's (its rate, sensor names and units, its truth's noise RMS), then the
// options (--fs, --sensor-noise).
Sensors ReadSensors(const LqffRequest& q) {
  Sensors r;
  r.fs = q.fs.value_or(kLqffDefaultFs);
  if (!q.log.empty()) {
    const Log log = ReadLog(q.log);
    if (!q.fs) r.fs = log.fs();
    if (log.y.channels() != 2) {
      throw InputError(q.log +
                       ": lqff replays on the experiment-acceleration and "
                       "relative-position sensors (2 channels), the log has " +
                       std::to_string(log.y.channels()));
    }
    r.names = log.y.names;
    r.units = log.y.units;
    if (log.truth && !log.truth->sensor_noise.empty()) {
      for (Eigen::Index j = 0; j < 2; ++j) {
        const double rms = Rms(log.truth->sensor_noise.data.col(j));
        if (rms > 0) r.noise(j) = rms;
      }
    }
  }
  if (q.sensor_noise) r.noise.setConstant(*q.sensor_noise);
  CheckPositive(r.fs, "--fs");
  return r;
}

// Runs f; its NumericalError gets the stage's name in front and the flags that change the
// outcome after it.
template <typename F>
void WithFlagHint(const std::string& hint, F&& f) {
  try {
    f();
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kNumerical) throw;
    throw NumericalError(std::string("lqff: ") + e.what() + "; " + hint);
  }
}

// What the summary and the design record both keep of the LQR + preview design: the gains, the
// closed-loop poles and the Riccati solution's accuracy.
template <typename Out>
void CopyLqPreviewResults(const LqPreviewDesign& design, Out* out) {
  out->K = design.lqr.K;
  out->feedforward = design.feedforward;
  out->poles = design.lqr.closed_loop_poles;
  out->relative_residual = design.lqr.relative_residual;
  out->schur_relative_residual = design.lqr.schur_relative_residual;
  out->newton_steps = design.lqr.newton_steps;
}

}  // namespace

LqffSummary RunLqff(const LqffRequest& q) {
  if (q.table1) return RunTable1(q);
  CheckDesignRequest(q);
  std::vector<std::string> inputs;
  if (!q.log.empty()) inputs.push_back(q.log);
  CheckOutputPath(q.output, inputs);

  const HamptonLqModel model = MakeHamptonLqModel(q.model, q.parameters);
  const HamptonLqWeights weights = Weights(q, model);
  const Eigen::MatrixXd W1 = HamptonLqStateWeight(model, weights);
  const Eigen::MatrixXd W3 = Eigen::MatrixXd::Constant(1, 1, weights.w3);
  const Eigen::Index n = model.A.rows();

  LqffSummary s;
  s.model = model.name;
  s.output = q.output;
  s.discrete = q.discrete;
  s.state_names = model.state_names;

  // Rate, sensors and their noise: from the log when one is given.
  const Sensors sensors = ReadSensors(q);
  const std::vector<std::string>& sensor_names = sensors.names;
  const std::vector<std::string>& sensor_units = sensors.units;
  const Eigen::VectorXd& sensor_noise = sensors.noise;
  const double fs = sensors.fs;
  s.fs = fs;
  const double dt = 1.0 / fs;

  // The zero-order-hold model at fs.
  const SampledLqffModel zoh = SampleLqffModel(model.A, model.B, model.E, dt);
  const Eigen::MatrixXd& Ad = zoh.Ad;
  const Eigen::MatrixXd& Bd = zoh.Bd;
  const Eigen::MatrixXd& Ed = zoh.Ed;

  LqPreviewOptions po;
  po.derivatives = q.derivatives;
  const LqPreviewDesign design = q.discrete
                                     ? DesignDiscreteLqPreview(Ad, Bd, W1 * dt, W3 * dt, dt, po)
                                     : DesignLqPreview(model.A, model.B, W1, W3, po);
  CopyLqPreviewResults(design, &s);
  s.eigenvector_difference = design.eigenvector_relative_difference;

  // Feedforward on w: f = E w continuous, f_k = Ed w(k) for the discrete design.
  s.feedforward_on_w = FeedforwardOnDisturbance(design.feedforward, q.discrete ? Ed : model.E);

  // The sampled loop the replay runs.
  WithFlagHint("design for that rate with --discrete, or raise --fs",
               [&] { s.sampled_poles = CheckSampledLoop(Ad, Bd, design.lqr.K, fs).poles; });

  // Sensors and the steady-state Kalman predictor.
  LqffControllerData c;
  c.dt = dt;
  c.Ad = Ad;
  c.Bd = Bd;
  c.Ed = Ed;
  c.K = design.lqr.K.row(0);
  c.g = s.feedforward_on_w;
  if (q.feedback_only) {
    c.g.setZero();
    s.notes.push_back("--feedback-only: the digital controller runs the LQR feedback alone");
  }
  c.Cy.resize(2, n);
  c.Cy << model.acceleration_row, model.position_row;
  c.Dy = Eigen::Vector2d(model.acceleration_input, 0.0);
  c.Fy = Eigen::Vector2d(model.acceleration_disturbance, 0.0);
  c.current_row = model.current_row;
  c.current_input = model.current_input;
  // The current of sdof-accel is the controller's own integrator: known, not estimated.
  c.current_state = KnownCurrentState(model.current_row, model.current_input);
  LqffPredictorOptions predictor_options;
  predictor_options.process_noise = q.process_noise;
  predictor_options.input_noise = q.input_noise;
  predictor_options.sensor_noise = sensor_noise;
  predictor_options.known_state = c.current_state;
  const LqffPredictor predictor = DesignLqffPredictor(zoh, c.Cy, predictor_options);
  c.L = predictor.L;
  s.observer_spectral_radius = predictor.spectral_radius;
  WithFlagHint("check --sensor-noise and --process-noise", [&] { CheckPredictor(predictor); });

  // Evaluation.
  s.dc_gain_reduction = DcGainReduction(design, model.E.col(0), model.position_row);
  TransmissibilityCurve bode;
  if (!q.discrete) {
    bode =
        ComputeTransmissibility(design, model.E.col(0), model.wall_polynomial, model.position_row,
                                model.position_wall, q.bode_lo_hz, q.bode_hi_hz, q.bode_points);
  } else {
    s.notes.push_back("discrete design: no continuous transmissibility curve is written");
  }
  if (model.disturbance_unit != "m/s^2") {
    s.notes.push_back("w is the " + model.disturbance_name + " (" + model.disturbance_unit +
                      "): vibiso replay needs it as the log's reference /x; the built-in "
                      "scenarios record the wall acceleration (models sdof-accel, two-mass-*)");
  }

  FeedforwardDesign d;
  d.fs = fs;
  d.actuator_names = {"i"};
  d.actuator_units = {"A"};
  d.sensor_names = sensor_names;
  d.sensor_units = sensor_units;
  d.model_method = "hampton";
  LqffDesign r;
  r.model = model.name;
  r.model_description = model.description;
  r.parameters = model.parameters;
  r.state_names = model.state_names;
  r.state_units = model.state_units;
  r.input_name = model.input_name;
  r.input_unit = model.input_unit;
  r.disturbance_name = model.disturbance_name;
  r.disturbance_unit = model.disturbance_unit;
  r.A = model.A;
  r.B = model.B;
  r.E = model.E;
  r.W1 = W1;
  r.W3 = W3;
  r.discrete_design = q.discrete;
  r.P = design.lqr.X;
  CopyLqPreviewResults(design, &r);
  r.dc_gain_reduction = s.dc_gain_reduction;
  r.bode_frequency_hz = bode.frequency_hz;
  r.bode_open_loop = bode.open_loop;
  r.bode_lqr = bode.lqr;
  r.bode_lqr_ff = bode.lqr_ff;
  r.process_noise = q.process_noise;
  r.input_noise = q.input_noise;
  r.sensor_noise = sensor_noise;
  r.controller = c;
  d.method_design = std::move(r);
  Provenance prov;
  prov.command_line = q.command_line;
  for (const auto& in : inputs) prov.inputs.push_back({in, Sha256File(in)});
  WriteFeedforwardFile(d, q.output, prov, inputs);
  return s;
}

std::string LqffSummary::BriefReport() const {
  std::ostringstream o;
  if (!table1.empty()) {
    o << "Hampton et al. 1992, Table I (DC gain reduction with proportional feedforward):\n";
    o << "  W3      W11     factor (W22 = 0.01 ... 100)   paper\n";
    for (const Table1Entry& e : table1) {
      if (e.w22 != 0.01) continue;  // one line per (W3, W11): the factor does not depend on W22
      o << "  " << ShortNumber(e.w3) << std::string(8 - ShortNumber(e.w3).size(), ' ')
        << ShortNumber(e.w11) << std::string(8 - ShortNumber(e.w11).size(), ' ')
        << ShortNumber(e.factor, 7) << std::string(30 - ShortNumber(e.factor, 7).size(), ' ')
        << ShortNumber(e.paper, 7) << "\n";
    }
    o << "  " << table1.size() << " entries; worst relative difference from the paper "
      << ShortNumber(table1_worst_relative_error, 2) << "\n";
    return o.str();
  }
  o << "lqff: model " << model << ", " << (discrete ? "discrete (DARE)" : "continuous (CARE)")
    << " design, implemented at " << ShortNumber(fs) << " Hz\n";
  o << "  K =";
  for (Eigen::Index i = 0; i < K.cols(); ++i) o << " " << ShortNumber(K(0, i), 5);
  o << "   (u = -K x; states ";
  for (size_t i = 0; i < state_names.size(); ++i) o << (i ? ", " : "") << state_names[i];
  o << ")\n";
  for (size_t r = 0; r < feedforward.size(); ++r) {
    o << "  Kf_" << r << " =";
    for (Eigen::Index i = 0; i < feedforward[r].cols(); ++i) {
      o << " " << ShortNumber(feedforward[r](0, i), 5);
    }
    o << "   (on w" << std::string(r, '\'') << ": " << ShortNumber(feedforward_on_w(r), 5) << ")\n";
  }
  o << "  closed-loop poles:";
  for (Eigen::Index i = 0; i < poles.size(); ++i) o << (i ? ", " : " ") << Complex(poles(i));
  o << "\n  Riccati relative residual " << ShortNumber(relative_residual, 2) << " (Schur "
    << ShortNumber(schur_relative_residual, 2) << ", " << newton_steps << " Newton step(s))";
  if (!discrete) o << "; eigenvector method agrees to " << ShortNumber(eigenvector_difference, 2);
  o << "\n  DC gain reduction by the feedforward: "
    << (std::isfinite(dc_gain_reduction) ? ShortNumber(dc_gain_reduction, 7) : "undefined")
    << "\n  sampled loop at " << ShortNumber(fs) << " Hz: largest |z| "
    << ShortNumber(sampled_poles.cwiseAbs().maxCoeff(), 6) << "; state predictor |z| "
    << ShortNumber(observer_spectral_radius, 6) << "\n";
  for (const std::string& n : notes) o << "  note: " << n << "\n";
  return o.str();
}

nlohmann::json LqffSummary::ToJson() const {
  nlohmann::json j;
  auto nan_to_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  if (!table1.empty()) {
    j["table1"] = nlohmann::json::array();
    for (const Table1Entry& e : table1) {
      j["table1"].push_back(
          {{"w3", e.w3}, {"w11", e.w11}, {"w22", e.w22}, {"factor", e.factor}, {"paper", e.paper}});
    }
    j["worst_relative_error"] = table1_worst_relative_error;
    if (!output.empty()) j["output"] = output;
    return j;
  }
  j["model"] = model;
  j["output"] = output;
  j["discrete"] = discrete;
  j["sample_rate_hz"] = fs;
  j["states"] = state_names;
  j["K"] = std::vector<double>(K.data(), K.data() + K.size());
  j["feedforward"] = nlohmann::json::array();
  for (const Eigen::MatrixXd& f : feedforward) {
    j["feedforward"].push_back(std::vector<double>(f.data(), f.data() + f.size()));
  }
  j["feedforward_on_w"] = std::vector<double>(feedforward_on_w.data(),
                                              feedforward_on_w.data() + feedforward_on_w.size());
  auto poles_json = [](const Eigen::VectorXcd& p) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < p.size(); ++i) a.push_back({p(i).real(), p(i).imag()});
    return a;
  };
  j["closed_loop_poles"] = poles_json(poles);
  j["sampled_poles"] = poles_json(sampled_poles);
  j["relative_residual"] = relative_residual;
  j["schur_relative_residual"] = schur_relative_residual;
  j["newton_steps"] = newton_steps;
  j["eigenvector_difference"] = nan_to_null(eigenvector_difference);
  j["dc_gain_reduction"] = nan_to_null(dc_gain_reduction);
  j["observer_spectral_radius"] = observer_spectral_radius;
  j["notes"] = notes;
  return j;
}

}  // namespace vibiso
