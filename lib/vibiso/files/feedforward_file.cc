#include "vibiso/files/feedforward_file.h"

#include <cmath>
#include <type_traits>
#include <variant>

#include "vibiso/core/error.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/field_hdf5.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/model_groups.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

std::vector<std::string> PlantPairUnits(const FeedforwardDesign& d) {
  std::vector<std::string> pair_units;
  for (const auto& ou : d.sensor_units) {
    for (const auto& iu : d.actuator_units) pair_units.push_back(ou + "/" + iu);
  }
  return pair_units;
}

// The controller's plant FIR (after any deliberate model error) and where it came from: the part
// of the melms and adjoint groups that is the same. Design is MeLmsDesign or AdjointRcDesign.
template <typename Design>
void WritePlantModel(const h5::Group& g, const FeedforwardDesign& d, const Design& m,
                     const std::string& description) {
  g.SetString("plant_fir_source", m.plant_fir_source);
  g.SetDouble("model_scale", m.model_scale);
  g.SetInt("model_delay", m.model_delay);
  WriteFirGroup(g, "plant_fir", m.plant_fir, PairNames(d.sensor_names, d.actuator_names),
                PlantPairUnits(d), description);
}

template <typename Design>
void ReadPlantModel(const h5::Group& g, const FeedforwardDesign& d, Design* m) {
  m->plant_fir_source = g.GetString("plant_fir_source");
  m->model_scale = g.GetDouble("model_scale");
  m->model_delay = static_cast<int>(g.GetInt("model_delay"));
  m->plant_fir = ReadFirGroup(g, "plant_fir", static_cast<Eigen::Index>(d.sensor_names.size()),
                              static_cast<Eigen::Index>(d.actuator_names.size()));
}

void WriteLms(const h5::File& f, const FeedforwardDesign& d, const MeLmsDesign& m) {
  h5::Group g = f.CreateGroup("melms");
  g.SetString(
      "description",
      "multiple-error LMS (Agrawal & Chen 2004, eqs. 1-7): controller FIR of `taps` taps per "
      "actuator and reference; plant_fir is the controller's plant model C");
  const MeLmsOptions& o = m.options;
  g.SetInt("taps", o.taps);
  g.SetDouble("mu", m.mu);
  g.SetDouble("mu_option", o.mu);
  g.SetDouble("mu_fraction", o.mu_fraction);
  g.SetDouble("leakage", o.leakage);
  g.SetInt("normalized", o.normalized ? 1 : 0);
  g.SetDouble("normalized_mu", o.normalized_mu);
  g.SetDouble("delta", o.delta);
  g.SetInt("bound_samples", o.bound_samples);
  g.SetDouble("error_band_low_hz", o.error_band_low_hz);
  g.SetDouble("error_band_high_hz", o.error_band_high_hz);
  g.SetInt("error_band_sections", o.error_band_sections);
  g.SetStrings("reference_names", m.reference_names);
  g.SetStrings("reference_units", m.reference_units);
  WritePlantModel(g, d, m, "the controller's plant model C, after any deliberate model error");
  if (m.bound) {
    const LmsStepBound& sb = *m.bound;
    h5::Group b = g.CreateGroup("step_bound");
    b.SetString("description",
                "eq. (7): lambda_max and trace of the filtered-reference correlation matrix R on "
                "the design log's reference; 0 < mu < 1/lambda_max");
    b.SetDouble("lambda_max", sb.lambda_max);
    b.SetDouble("trace", sb.trace);
    b.SetDouble("mu_max_eigen", sb.mu_max_eigen);
    b.SetDouble("mu_max_trace", sb.mu_max_trace);
    b.SetInt("samples_used", sb.samples_used);
    b.SetString("log", m.bound_log);
  }
}

MeLmsDesign ReadLms(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("melms");
  MeLmsDesign m;
  MeLmsOptions& o = m.options;
  o.taps = static_cast<int>(g.GetInt("taps"));
  m.mu = g.GetDouble("mu");
  o.mu = g.GetDouble("mu_option");
  o.mu_fraction = g.GetDouble("mu_fraction");
  o.leakage = g.GetDouble("leakage");
  o.normalized = g.GetInt("normalized") != 0;
  o.normalized_mu = g.GetDouble("normalized_mu");
  o.delta = g.GetDouble("delta");
  o.bound_samples = g.GetInt("bound_samples");
  o.error_band_low_hz = g.GetDouble("error_band_low_hz");
  o.error_band_high_hz = g.GetDouble("error_band_high_hz");
  o.error_band_sections = static_cast<int>(g.GetInt("error_band_sections"));
  std::string why;
  if (!o.IsValid(&why)) throw InputError(g.Where() + ": " + why);
  m.reference_names = g.GetStrings("reference_names");
  m.reference_units = g.GetStrings("reference_units");
  ReadPlantModel(g, d, &m);
  if (g.HasGroup("step_bound")) {
    h5::Group b = g.OpenGroup("step_bound");
    LmsStepBound sb;
    sb.lambda_max = b.GetDouble("lambda_max");
    sb.trace = b.GetDouble("trace");
    sb.mu_max_eigen = b.GetDouble("mu_max_eigen");
    sb.mu_max_trace = b.GetDouble("mu_max_trace");
    sb.samples_used = b.GetInt("samples_used");
    m.bound = sb;
    m.bound_log = b.GetString("log");
  }
  return m;
}

void WriteBasisOptions(const h5::Group& g, const AdaptiveBasisOptions& o) {
  h5::Group b = g.CreateGroup("basis");
  b.SetString("description", "adaptive basis of delayed eta, eq. (19); delays in samples");
  h5::WriteFields(b, o);
}

AdaptiveBasisOptions ReadBasisOptions(const h5::Group& g) {
  h5::Group b = g.OpenGroup("basis");
  AdaptiveBasisOptions o;
  h5::ReadFields(b, &o);
  std::string why;
  if (!o.IsValid(&why)) throw InputError(b.Where() + ": " + why);
  return o;
}

// /clearbox with the disturbance-free ARX; the caller adds the method's options.
h5::Group WriteClearBox(const h5::File& f, const ArxModel& disturbance_free) {
  h5::Group g = f.CreateGroup("clearbox");
  g.SetString("description",
              "time-domain clear box (Agrawal & Chen 2004, sec. 3.2): the disturbance-free ARX "
              "computes eta(k) (eq. 16); u_f = Psi b(k) with Psi by RLS on eq. (17)");
  WriteArxGroup(g, "disturbance_free", disturbance_free,
                "disturbance-free ARX, eq. (15): alpha = [alpha_1 ... alpha_p] (q x pq), beta = "
                "[beta_1 ... beta_p] (q x pm)");
  return g;
}

void WriteSineCosine(const h5::File& f, const SineCosineDesign& m) {
  const h5::Group g = WriteClearBox(f, m.disturbance_free);
  const SineCosineOptions& o = m.options;
  h5::Group s = g.CreateGroup("sincos");
  s.SetString("description", "sine/cosine basis at the tracked frequencies, eq. (18)");
  h5::WriteFields(s, o);
}

void WriteAdaptiveBasis(const h5::File& f, const AdaptiveBasisDesign& m) {
  WriteBasisOptions(WriteClearBox(f, m.disturbance_free), m.options);
}

ArxModel ReadDisturbanceFree(const h5::Group& g, const FeedforwardDesign& d) {
  return ReadArxGroup(g, "disturbance_free", static_cast<Eigen::Index>(d.sensor_names.size()),
                      static_cast<Eigen::Index>(d.actuator_names.size()));
}

SineCosineDesign ReadSineCosine(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("clearbox");
  SineCosineDesign m;
  m.disturbance_free = ReadDisturbanceFree(g, d);
  std::string why;
  h5::Group s = g.OpenGroup("sincos");
  SineCosineOptions& o = m.options;
  h5::ReadFields(s, &o);
  if (!o.IsValid(d.fs, &why)) throw InputError(s.Where() + ": " + why);
  return m;
}

AdaptiveBasisDesign ReadAdaptiveBasis(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("clearbox");
  AdaptiveBasisDesign m;
  m.disturbance_free = ReadDisturbanceFree(g, d);
  m.options = ReadBasisOptions(g);
  return m;
}

void WriteFdcb(const h5::File& f, const FeedforwardDesign& d,
               const FrequencyDomainClearBoxDesign& m) {
  h5::Group g = f.CreateGroup("fdcb");
  g.SetString("description",
              "frequency-domain clear box in batch mode (Agrawal & Chen 2004, sec. 3.3): "
              "U_i <- U_i + L_i (beta_i D_i - Y_i) per controlled frequency and repetition, L_i "
              "from the model response G_i (plant_response) by the learning law");
  const FrequencyDomainClearBoxOptions& o = m.options;
  h5::WriteFields(g, o);
  if (o.u_max.size() > 0) {
    g.WriteVector("u_max", o.u_max).SetStrings("units", d.actuator_units);
  }
  g.SetString("plant_response_source", m.plant_response_source);
  WriteComplexMatrices(g, "plant_response", m.plant_response,
                       PairNames(d.sensor_names, d.actuator_names),
                       "the model's G_i at frequencies_hz[i], one row per frequency");
}

FrequencyDomainClearBoxDesign ReadFdcb(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("fdcb");
  FrequencyDomainClearBoxDesign m;
  FrequencyDomainClearBoxOptions& o = m.options;
  h5::ReadFields(g, &o);
  if (g.HasDataset("u_max")) o.u_max = g.ReadVector("u_max");
  m.plant_response_source = g.GetString("plant_response_source");
  const auto q = static_cast<Eigen::Index>(d.sensor_names.size());
  const auto actuators = static_cast<Eigen::Index>(d.actuator_names.size());
  m.plant_response = ReadComplexMatrices(g, "plant_response", q, actuators);
  if (m.plant_response.size() != o.frequencies_hz.size()) {
    throw InputError(g.Where() + "/plant_response_real: expected one row per frequency (" +
                     std::to_string(o.frequencies_hz.size()) + "), found " +
                     std::to_string(m.plant_response.size()));
  }
  std::string why;
  if (!o.IsValid(d.fs, actuators, &why)) throw InputError(g.Where() + ": " + why);
  return m;
}

void WriteAdjoint(const h5::File& f, const FeedforwardDesign& d, const AdjointRcDesign& m) {
  h5::Group g = f.CreateGroup("adjoint");
  g.SetString("description",
              "adjoint MIMO repetitive control (Hatonen et al. 2007, eq. 6): u(t) = u(t - N) - "
              "b sum_i G_i^T y(t - N + i), G_i the plant_fir taps (J of them)");
  const AdjointRcOptions& o = m.options;
  h5::WriteFields(g, o);
  WritePlantModel(g, d, m, "the controller's plant model G, after any deliberate model error");
  if (m.proposition1) {
    const Proposition1Check& p = *m.proposition1;
    h5::Group c = g.CreateGroup("proposition1");
    c.SetString("description",
                "eq. (8): sup_w sigma_max(I - b G G^H) < 1 guarantees e -> 0; it holds for "
                "b < 1 / sup_w sigma_max(G)^2 (gain_bound)");
    c.SetDouble("gain", p.gain);
    c.SetDouble("sup_norm", p.sup_norm);
    c.SetDouble("worst_frequency_hz", p.worst_frequency_hz);
    c.SetDouble("sup_gain_squared", p.sup_gain_squared);
    c.SetDouble("gain_bound", p.gain_bound);
    c.SetInt("satisfied", p.satisfied ? 1 : 0);
  }
}

AdjointRcDesign ReadAdjoint(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("adjoint");
  AdjointRcDesign m;
  AdjointRcOptions& o = m.options;
  h5::ReadFields(g, &o);
  std::string why;
  if (!o.IsValid(&why)) throw InputError(g.Where() + ": " + why);
  ReadPlantModel(g, d, &m);
  if (g.HasGroup("proposition1")) {
    h5::Group c = g.OpenGroup("proposition1");
    Proposition1Check p;
    p.gain = c.GetDouble("gain");
    p.sup_norm = c.GetDouble("sup_norm");
    p.worst_frequency_hz = c.GetDouble("worst_frequency_hz");
    p.sup_gain_squared = c.GetDouble("sup_gain_squared");
    p.gain_bound = c.GetDouble("gain_bound");
    p.satisfied = c.GetInt("satisfied") != 0;
    m.proposition1 = p;
  }
  return m;
}

// /prediction: per frequency row, per direction column.
void WritePredictions(const h5::File& f, const FeedforwardDesign& d) {
  if (d.predictions.empty()) return;
  h5::Group g = f.CreateGroup("prediction");
  g.SetString("description",
              "predicted repetition-to-repetition convergence per frequency (row) and direction "
              "(column): the error iteration E_j = T E_{j-1}, T = I - G L of the controller's "
              "model; directions are T's eigenvectors, c = coordinates E the decoupled errors");
  const auto P = static_cast<Eigen::Index>(d.predictions.size());
  const Eigen::Index q = d.predictions[0].iteration.contraction.size();
  Eigen::VectorXd freq(P), radius(P), norm(P);
  Eigen::MatrixXd contraction(P, q), r20(P, q), r40(P, q), plant_eig(P, q);
  std::vector<Eigen::MatrixXcd> coordinates, directions, eigenvalues;
  bool have_plant_eig = true;
  for (Eigen::Index k = 0; k < P; ++k) {
    const ConvergencePrediction& c = d.predictions[static_cast<size_t>(k)];
    freq(k) = c.frequency_hz;
    radius(k) = c.iteration.spectral_radius;
    norm(k) = c.iteration.norm;
    contraction.row(k) = c.iteration.contraction.transpose();
    r20.row(k) = c.iteration.repetitions_to_20db.transpose();
    r40.row(k) = c.iteration.repetitions_to_40db.transpose();
    if (c.plant_eigenvalues.size() == q) {
      plant_eig.row(k) = c.plant_eigenvalues.transpose();
    } else {
      have_plant_eig = false;
    }
    coordinates.push_back(c.iteration.coordinates);
    directions.push_back(c.iteration.directions);
    eigenvalues.push_back(c.iteration.eigenvalues.transpose());
  }
  g.WriteVector("frequencies_hz", freq).SetString("units", "Hz");
  g.WriteVector("spectral_radius", radius);
  g.WriteVector("norm", norm);
  g.WriteMatrix("contraction", contraction)
      .SetString("description", "|eigenvalue of T| per direction: the factor per repetition");
  g.WriteMatrix("repetitions_to_20db", r20);
  g.WriteMatrix("repetitions_to_40db", r40);
  if (have_plant_eig) {
    g.WriteMatrix("plant_eigenvalues", plant_eig)
        .SetString("description", "lambda_i(G G^H) at each frequency (Hatonen et al. Table 1)");
  }
  WriteComplexMatrices(g, "eigenvalues", eigenvalues, {}, "eigenvalues of T, one row each");
  WriteComplexMatrices(g, "directions", directions, {}, "T's eigenvectors (columns), q x q");
  WriteComplexMatrices(g, "coordinates", coordinates, {}, "inverse of directions, q x q");
}

void ReadPredictions(const h5::File& f, FeedforwardDesign* d) {
  if (!f.HasGroup("prediction")) return;
  h5::Group g = f.OpenGroup("prediction");
  const Eigen::VectorXd freq = g.ReadVector("frequencies_hz");
  const Eigen::VectorXd radius = g.ReadVector("spectral_radius");
  const Eigen::VectorXd norm = g.ReadVector("norm");
  const Eigen::MatrixXd contraction = g.ReadMatrix("contraction");
  const Eigen::MatrixXd r20 = g.ReadMatrix("repetitions_to_20db");
  const Eigen::MatrixXd r40 = g.ReadMatrix("repetitions_to_40db");
  const Eigen::Index P = freq.size(), q = static_cast<Eigen::Index>(d->sensor_names.size());
  if (radius.size() != P || norm.size() != P || contraction.rows() != P ||
      contraction.cols() != q || r20.rows() != P || r20.cols() != q || r40.rows() != P ||
      r40.cols() != q) {
    throw InputError(g.Where() + ": expected " + std::to_string(P) + " rows (frequencies) and " +
                     std::to_string(q) + " columns (sensors) in every dataset");
  }
  Eigen::MatrixXd plant_eig;
  if (g.HasDataset("plant_eigenvalues")) plant_eig = g.ReadMatrix("plant_eigenvalues");
  const auto eig = ReadComplexMatrices(g, "eigenvalues", 1, q);
  const auto dirs = ReadComplexMatrices(g, "directions", q, q);
  const auto coords = ReadComplexMatrices(g, "coordinates", q, q);
  if (static_cast<Eigen::Index>(eig.size()) != P || static_cast<Eigen::Index>(dirs.size()) != P ||
      static_cast<Eigen::Index>(coords.size()) != P) {
    throw InputError(g.Where() + ": eigenvalues/directions/coordinates need one row per frequency");
  }
  for (Eigen::Index k = 0; k < P; ++k) {
    ConvergencePrediction c;
    c.frequency_hz = freq(k);
    c.iteration.spectral_radius = radius(k);
    c.iteration.norm = norm(k);
    c.iteration.contraction = contraction.row(k).transpose();
    c.iteration.repetitions_to_20db = r20.row(k).transpose();
    c.iteration.repetitions_to_40db = r40.row(k).transpose();
    c.iteration.eigenvalues = eig[static_cast<size_t>(k)].row(0).transpose();
    c.iteration.gain_eigenvalues = Eigen::VectorXcd::Ones(q) - c.iteration.eigenvalues;
    c.iteration.directions = dirs[static_cast<size_t>(k)];
    c.iteration.coordinates = coords[static_cast<size_t>(k)];
    if (plant_eig.rows() == P && plant_eig.cols() == q) {
      c.plant_eigenvalues = plant_eig.row(k).transpose();
    }
    d->predictions.push_back(std::move(c));
  }
}

// /lqff: the design (continuous or discrete) and its digital implementation at fs.
void WriteLqff(const h5::File& f, const LqffDesign& r) {
  h5::Group g = f.CreateGroup("lqff");
  g.SetString("description",
              "LQR feedback + optimal preview feedforward (Hampton et al. 1992, eqs. 33, 35, 41): "
              "u = -K x + sum_r Kf_r f^(r), f = E w; the design model x' = A x + B u + E w with "
              "cost 1/2 int(x' W1 x + u' W3 u)");
  g.SetString("model", r.model);
  g.SetString("model_description", r.model_description);
  std::vector<std::string> names;
  Eigen::VectorXd values(static_cast<Eigen::Index>(r.parameters.size()));
  Eigen::Index i = 0;
  for (const auto& [name, value] : r.parameters) {
    names.push_back(name);
    values(i++) = value;
  }
  g.SetStrings("parameter_names", names);
  g.WriteVector("parameter_values", values);
  g.SetStrings("state_names", r.state_names);
  g.SetStrings("state_units", r.state_units);
  g.SetString("input_name", r.input_name);
  g.SetString("input_unit", r.input_unit);
  g.SetString("disturbance_name", r.disturbance_name);
  g.SetString("disturbance_unit", r.disturbance_unit);
  g.WriteMatrix("A", r.A);
  g.WriteMatrix("B", r.B);
  g.WriteMatrix("E", r.E);
  g.WriteMatrix("W1", r.W1);
  g.WriteMatrix("W3", r.W3);
  g.SetInt("discrete_design", r.discrete_design ? 1 : 0);
  g.WriteMatrix("P", r.P);
  g.WriteMatrix("K", r.K);
  g.SetInt("derivatives", static_cast<int64_t>(r.feedforward.size()) - 1);
  for (size_t k = 0; k < r.feedforward.size(); ++k) {
    g.WriteMatrix("Kf_" + std::to_string(k), r.feedforward[k]);
  }
  g.WriteVector("poles_real", r.poles.real());
  g.WriteVector("poles_imag", r.poles.imag());
  g.SetDouble("relative_residual", r.relative_residual);
  g.SetDouble("schur_relative_residual", r.schur_relative_residual);
  g.SetInt("newton_steps", r.newton_steps);
  g.SetDouble("dc_gain_reduction", r.dc_gain_reduction);
  h5::Group b = g.CreateGroup("bode");
  b.SetString("description",
              "transmissibility |x_e / d| from the wall to the experiment (equal to the "
              "acceleration ratio): open loop, LQR alone, LQR + feedforward; 1 = no isolation");
  b.WriteVector("frequency_hz", r.bode_frequency_hz);
  b.WriteVector("open_loop", r.bode_open_loop);
  b.WriteVector("lqr", r.bode_lqr);
  b.WriteVector("lqr_ff", r.bode_lqr_ff);
  const LqffControllerData& c = r.controller;
  h5::Group h = g.CreateGroup("implementation");
  h.SetString("description",
              "the digital controller at sample_rate_hz: ZOH model (Ad, Bd, Ed), gains K and g "
              "(feedforward on w and its backward differences), steady-state Kalman predictor "
              "L on the sensors y = Cy x + Dy u + Fy w; command = current_row x + current_input u");
  h.SetDouble("dt", c.dt);
  h.WriteMatrix("Ad", c.Ad);
  h.WriteMatrix("Bd", c.Bd);
  h.WriteMatrix("Ed", c.Ed);
  h.WriteVector("K", c.K.transpose());
  h.WriteVector("g", c.g);
  h.WriteMatrix("L", c.L);
  h.WriteMatrix("Cy", c.Cy);
  h.WriteVector("Dy", c.Dy);
  h.WriteVector("Fy", c.Fy);
  h.WriteVector("current_row", c.current_row.transpose());
  h.SetDouble("current_input", c.current_input);
  h.SetInt("current_state", c.current_state);
  h.SetDouble("process_noise", r.process_noise);
  h.SetDouble("input_noise", r.input_noise);
  h.WriteVector("sensor_noise", r.sensor_noise);
}

LqffDesign ReadLqff(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("lqff");
  LqffDesign r;
  r.model = g.GetString("model");
  r.model_description = g.GetString("model_description");
  const std::vector<std::string> names = g.GetStrings("parameter_names");
  const Eigen::VectorXd values = g.ReadVector("parameter_values");
  if (static_cast<Eigen::Index>(names.size()) != values.size()) {
    throw InputError(g.Where() + ": parameter_names and parameter_values differ in length");
  }
  for (size_t i = 0; i < names.size(); ++i)
    r.parameters[names[i]] = values(static_cast<Eigen::Index>(i));
  r.state_names = g.GetStrings("state_names");
  r.state_units = g.GetStrings("state_units");
  r.input_name = g.GetString("input_name");
  r.input_unit = g.GetString("input_unit");
  r.disturbance_name = g.GetString("disturbance_name");
  r.disturbance_unit = g.GetString("disturbance_unit");
  r.A = g.ReadMatrix("A");
  r.B = g.ReadMatrix("B");
  r.E = g.ReadMatrix("E");
  r.W1 = g.ReadMatrix("W1");
  r.W3 = g.ReadMatrix("W3");
  r.discrete_design = g.GetInt("discrete_design") != 0;
  r.P = g.ReadMatrix("P");
  r.K = g.ReadMatrix("K");
  const int64_t derivatives = g.GetInt("derivatives");
  if (derivatives < 0 || derivatives > 64) {
    throw InputError(g.WhereAttr("derivatives") + " must be between 0 and 64");
  }
  for (int64_t k = 0; k <= derivatives; ++k)
    r.feedforward.push_back(g.ReadMatrix("Kf_" + std::to_string(k)));
  const Eigen::VectorXd pr = g.ReadVector("poles_real"), pi = g.ReadVector("poles_imag");
  if (pr.size() != pi.size())
    throw InputError(g.Where() + ": poles_real and poles_imag differ in length");
  r.poles = pr.cast<std::complex<double>>() +
            std::complex<double>(0, 1) * pi.cast<std::complex<double>>();
  r.relative_residual = g.GetDouble("relative_residual");
  r.schur_relative_residual = g.GetDouble("schur_relative_residual");
  r.newton_steps = static_cast<int>(g.GetInt("newton_steps"));
  r.dc_gain_reduction = g.GetDouble("dc_gain_reduction");
  h5::Group b = g.OpenGroup("bode");
  r.bode_frequency_hz = b.ReadVector("frequency_hz");
  r.bode_open_loop = b.ReadVector("open_loop");
  r.bode_lqr = b.ReadVector("lqr");
  r.bode_lqr_ff = b.ReadVector("lqr_ff");
  h5::Group h = g.OpenGroup("implementation");
  LqffControllerData& c = r.controller;
  c.dt = h.GetDouble("dt");
  c.Ad = h.ReadMatrix("Ad");
  c.Bd = h.ReadMatrix("Bd");
  c.Ed = h.ReadMatrix("Ed");
  c.K = h.ReadVector("K").transpose();
  c.g = h.ReadVector("g");
  c.L = h.ReadMatrix("L");
  c.Cy = h.ReadMatrix("Cy");
  c.Dy = h.ReadVector("Dy");
  c.Fy = h.ReadVector("Fy");
  c.current_row = h.ReadVector("current_row").transpose();
  c.current_input = h.GetDouble("current_input");
  c.current_state = static_cast<Eigen::Index>(h.GetInt("current_state"));
  r.process_noise = h.GetDouble("process_noise");
  r.input_noise = h.GetDouble("input_noise");
  r.sensor_noise = h.ReadVector("sensor_noise");
  std::string why;
  if (!c.IsValid(&why)) throw InputError(h.Where() + ": " + why);
  if (std::abs(c.dt * d.fs - 1.0) > 1e-9) {
    throw InputError(h.WhereAttr("dt") + " disagrees with the file's sample_rate_hz");
  }
  if (c.Cy.rows() != static_cast<Eigen::Index>(d.sensor_names.size()) ||
      d.actuator_names.size() != 1) {
    throw InputError(h.Where() + ": expected one actuator and Cy rows = the sensors");
  }
  return r;
}

}  // namespace

void WriteFeedforwardFile(const FeedforwardDesign& d, const std::string& path,
                          const Provenance& provenance, const std::vector<std::string>& protect) {
  AtomicOutput out(path, protect);
  {
    h5::File f(out.temp_path(), h5::File::Mode::kCreate, path);
    h5::WriteHeader(f, kFeedforwardSchema.name, kFeedforwardSchema.version, provenance);
    f.SetString("method", ToString(d.method()));
    f.SetDouble("sample_rate_hz", d.fs);
    f.SetStrings("actuator_names", d.actuator_names);
    f.SetStrings("actuator_units", d.actuator_units);
    f.SetStrings("sensor_names", d.sensor_names);
    f.SetStrings("sensor_units", d.sensor_units);
    f.SetString("model_method", d.model_method);
    std::visit(
        [&](const auto& m) {
          using M = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<M, MeLmsDesign>) {
            WriteLms(f, d, m);
          } else if constexpr (std::is_same_v<M, SineCosineDesign>) {
            WriteSineCosine(f, m);
          } else if constexpr (std::is_same_v<M, AdaptiveBasisDesign>) {
            WriteAdaptiveBasis(f, m);
          } else if constexpr (std::is_same_v<M, FrequencyDomainClearBoxDesign>) {
            WriteFdcb(f, d, m);
          } else if constexpr (std::is_same_v<M, AdjointRcDesign>) {
            WriteAdjoint(f, d, m);
          } else {
            static_assert(std::is_same_v<M, LqffDesign>, "a method without a writer");
            WriteLqff(f, m);
          }
        },
        d.method_design);
    WritePredictions(f, d);
    f.Close();
  }
  out.Commit();
}

FeedforwardDesign ReadFeedforwardFile(const std::string& path) {
  h5::File f(path, h5::File::Mode::kRead);
  h5::CheckSchema(f, kFeedforwardSchema.name, kFeedforwardSchema.version);
  FeedforwardDesign d;
  const std::string method_name = f.GetString("method");
  FeedforwardMethod method = FeedforwardMethod::kMeLms;
  try {
    method = FeedforwardMethodFromString(method_name, f.WhereAttr("method"));
  } catch (const Error& e) {
    throw InputError(e.what());
  }
  d.fs = f.GetDouble("sample_rate_hz");
  if (!(d.fs > 0) || !std::isfinite(d.fs)) {
    throw InputError(f.WhereAttr("sample_rate_hz") + " must be a positive number of Hz");
  }
  d.actuator_names = f.GetStrings("actuator_names");
  d.actuator_units = f.GetStrings("actuator_units");
  d.sensor_names = f.GetStrings("sensor_names");
  d.sensor_units = f.GetStrings("sensor_units");
  d.model_method = f.GetString("model_method");
  switch (method) {
    case FeedforwardMethod::kMeLms:
      d.method_design = ReadLms(f, d);
      break;
    case FeedforwardMethod::kSineCosine:
      d.method_design = ReadSineCosine(f, d);
      break;
    case FeedforwardMethod::kAdaptiveBasis:
      d.method_design = ReadAdaptiveBasis(f, d);
      break;
    case FeedforwardMethod::kFrequencyDomainClearBox:
      d.method_design = ReadFdcb(f, d);
      break;
    case FeedforwardMethod::kAdjoint:
      d.method_design = ReadAdjoint(f, d);
      break;
    case FeedforwardMethod::kLqff:
      d.method_design = ReadLqff(f, d);
      break;
  }
  ReadPredictions(f, &d);
  d.provenance = h5::ReadProvenance(f);
  return d;
}

}  // namespace vibiso
