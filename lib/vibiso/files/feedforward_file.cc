#include "vibiso/files/feedforward_file.h"

#include <cmath>
#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/field_hdf5.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/isolated_read.h"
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

// /melms keeps the name `mu` for the resolved step the controller runs with; the option is
// mu_option.
const h5::AttributeNames kLmsAttributeNames = {{"mu", "mu_option"}};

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

// A subgroup `name` of `g` holding a struct's field list (h5::WriteFields) and its description.
template <typename Fields>
h5::Group WriteFieldsGroup(const h5::Group& g, const std::string& name,
                           const std::string& description, const Fields& fields) {
  h5::Group c = g.CreateGroup(name);
  c.SetString("description", description);
  h5::WriteFields(c, fields);
  return c;
}

// The field list of the subgroup `name` of `g` (as WriteFieldsGroup writes it), or nullopt when
// `g` has no such group.
template <typename Fields>
std::optional<Fields> ReadOptionalFieldsGroup(const h5::Group& g, const std::string& name) {
  if (!g.HasGroup(name)) return std::nullopt;
  Fields fields;
  h5::ReadFields(g.OpenGroup(name), &fields);
  return fields;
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
  g.SetDouble("mu", m.mu);
  h5::WriteFields(g, m.options, kLmsAttributeNames);
  g.SetStrings("reference_names", m.reference_names);
  g.SetStrings("reference_units", m.reference_units);
  WritePlantModel(g, d, m, "the controller's plant model C, after any deliberate model error");
  if (m.bound) {
    const h5::Group b = WriteFieldsGroup(
        g, "step_bound",
        "eq. (7): lambda_max and trace of the filtered-reference correlation matrix R on the "
        "design log's reference; 0 < mu < 1/lambda_max",
        *m.bound);
    b.SetString("log", m.bound_log);
  }
}

MeLmsDesign ReadLms(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("melms");
  MeLmsDesign m;
  m.mu = g.GetDouble("mu");
  h5::ReadFields(g, &m.options, kLmsAttributeNames);
  std::string why;
  if (!m.options.IsValid(&why)) throw InputError(g.Where() + ": " + why);
  m.reference_names = g.GetStrings("reference_names");
  m.reference_units = g.GetStrings("reference_units");
  ReadPlantModel(g, d, &m);
  m.bound = ReadOptionalFieldsGroup<LmsStepBound>(g, "step_bound");
  if (m.bound) m.bound_log = g.OpenGroup("step_bound").GetString("log");
  return m;
}

void WriteBasisOptions(const h5::Group& g, const AdaptiveBasisOptions& o) {
  WriteFieldsGroup(g, "basis", "adaptive basis of delayed eta, eq. (19); delays in samples", o);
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
  WriteFieldsGroup(g, "sincos", "sine/cosine basis at the tracked frequencies, eq. (18)",
                   m.options);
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
    WriteFieldsGroup(g, "proposition1",
                     "eq. (8): sup_w sigma_max(I - b G G^H) < 1 guarantees e -> 0; it holds for "
                     "b < 1 / sup_w sigma_max(G)^2 (gain_bound)",
                     *m.proposition1);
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
  m.proposition1 = ReadOptionalFieldsGroup<Proposition1Check>(g, "proposition1");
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
  // The predictions are finite numbers but for the repetition counts, infinite when an
  // iteration does not contract; NaN anywhere is a chunk lost in a damaged file.
  auto require_finite = [&g](const char* what, const auto& v) {
    if (FirstNonFinite(v)) {
      throw InputError(g.Where() + "/" + what + ": expected finite numbers, found NaN or Inf");
    }
  };
  require_finite("frequencies_hz", freq);
  require_finite("spectral_radius", radius);
  require_finite("norm", norm);
  require_finite("contraction", contraction);
  if (r20.hasNaN() || r40.hasNaN())
    throw InputError(g.Where() + "/repetitions_to_20db, _40db: NaN where counts are expected");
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

// /robust: the robust-convergence verdict (control/batch/robust_convergence.h), per frequency
// (row) and direction (column; NaN past a frequency's last direction).
void WriteRobust(const h5::File& f, const FeedforwardDesign& d) {
  if (d.robust.empty()) return;
  h5::Group g = f.CreateGroup("robust");
  g.SetString("description",
              "robust convergence of the chosen gain under the measured model error "
              "(Hatonen et al. 2007, point 3 after eq. 20): per frequency (row) and direction "
              "(column) of the model's G L, the measured multiplicative error u = U_ii, its "
              "uncertainty radius, the margins the gain tolerates and the verdict; verdict codes "
              "0 robust, 1 uncertain, 2 not robust");
  g.SetString("source", d.robust_source);
  g.SetDouble("confidence_factor", kRobustConfidenceFactor);
  const auto F = static_cast<Eigen::Index>(d.robust.size());
  Eigen::Index K = 0;
  for (const auto& r : d.robust) K = std::max(K, static_cast<Eigen::Index>(r.directions.size()));
  const double nan = std::nan("");
  Eigen::VectorXd freq(F), verdict(F), radius(F), herm(F);
  Eigen::MatrixXd dv = Eigen::MatrixXd::Constant(F, K, nan), ur = dv, ui = dv, er = dv, gm = dv,
                  pm = dv, mc = dv, lr = dv, li = dv;
  for (Eigen::Index i = 0; i < F; ++i) {
    const RobustFrequency& r = d.robust[static_cast<size_t>(i)];
    freq(i) = r.frequency_hz;
    verdict(i) = static_cast<double>(r.verdict);
    radius(i) = r.measured_spectral_radius;
    herm(i) = r.hermitian_part_min;
    for (size_t k = 0; k < r.directions.size(); ++k) {
      const RobustDirection& x = r.directions[k];
      const auto c = static_cast<Eigen::Index>(k);
      dv(i, c) = static_cast<double>(x.verdict);
      ur(i, c) = x.measured_error.real();
      ui(i, c) = x.measured_error.imag();
      er(i, c) = x.error_radius;
      gm(i, c) = x.gain_margin_pct;
      pm(i, c) = x.phase_margin_deg;
      mc(i, c) = x.measured_contraction;
      lr(i, c) = x.loop_gain.real();
      li(i, c) = x.loop_gain.imag();
    }
  }
  g.WriteVector("frequencies_hz", freq).SetString("units", "Hz");
  g.WriteVector("robust_verdict", verdict).SetString("description", "the worst direction's code");
  g.WriteVector("measured_spectral_radius", radius)
      .SetString("description", "spectral radius of I - G_measured L");
  g.WriteVector("hermitian_part_min", herm)
      .SetString("description", "smallest eigenvalue of (U + U^H) / 2: > 0 is Hatonen's condition");
  g.WriteMatrix("direction_verdict", dv).SetString("description", "verdict code per direction");
  g.WriteMatrix("measured_error_real", ur).SetString("description", "Re u_i");
  g.WriteMatrix("measured_error_imag", ui).SetString("description", "Im u_i");
  g.WriteMatrix("error_radius", er).SetString("description", "uncertainty radius of u_i");
  g.WriteMatrix("gain_margin_pct", gm)
      .SetString("description", "largest gain error the gain tolerates at zero phase, %");
  g.WriteMatrix("phase_margin_deg", pm)
      .SetString("description", "largest phase error the gain tolerates at unit gain, degrees");
  g.WriteMatrix("measured_contraction", mc)
      .SetString("description", "|1 - lambda_i u_i|: the contraction with the measured plant");
  g.WriteMatrix("loop_gain_real", lr).SetString("description", "Re lambda_i of the model's G L");
  g.WriteMatrix("loop_gain_imag", li).SetString("description", "Im lambda_i of the model's G L");
}

void ReadRobust(const h5::File& f, FeedforwardDesign* d) {
  if (!f.HasGroup("robust")) return;
  h5::Group g = f.OpenGroup("robust");
  d->robust_source = g.GetString("source");
  const Eigen::VectorXd freq = g.ReadVector("frequencies_hz");
  const Eigen::VectorXd verdict = g.ReadVector("robust_verdict");
  const Eigen::VectorXd radius = g.ReadVector("measured_spectral_radius");
  const Eigen::VectorXd herm = g.ReadVector("hermitian_part_min");
  const char* names[] = {"direction_verdict",    "measured_error_real", "measured_error_imag",
                         "error_radius",         "gain_margin_pct",     "phase_margin_deg",
                         "measured_contraction", "loop_gain_real",      "loop_gain_imag"};
  std::vector<Eigen::MatrixXd> m;
  for (const char* n : names) m.push_back(g.ReadMatrix(n));
  const Eigen::Index F = freq.size();
  bool ok = verdict.size() == F && radius.size() == F && herm.size() == F;
  for (const auto& x : m) ok = ok && x.rows() == F && x.cols() == m[0].cols();
  auto code_ok = [](double v) { return v == 0.0 || v == 1.0 || v == 2.0; };
  for (Eigen::Index i = 0; ok && i < F; ++i) ok = code_ok(verdict(i));
  if (!ok) {
    throw InputError(g.Where() + ": expected " + std::to_string(F) +
                     " rows (frequencies) in every dataset and verdict codes 0, 1 or 2");
  }
  for (Eigen::Index i = 0; i < F; ++i) {
    RobustFrequency r;
    r.frequency_hz = freq(i);
    r.verdict = static_cast<RobustVerdict>(static_cast<int>(verdict(i)));
    r.measured_spectral_radius = radius(i);
    r.hermitian_part_min = herm(i);
    for (Eigen::Index k = 0; k < m[0].cols(); ++k) {
      if (!code_ok(m[0](i, k))) continue;  // NaN: past this frequency's last direction
      RobustDirection x;
      x.verdict = static_cast<RobustVerdict>(static_cast<int>(m[0](i, k)));
      x.measured_error = {m[1](i, k), m[2](i, k)};
      x.error_radius = m[3](i, k);
      x.gain_margin_pct = m[4](i, k);
      x.phase_margin_deg = m[5](i, k);
      x.measured_contraction = m[6](i, k);
      x.loop_gain = {m[7](i, k), m[8](i, k)};
      r.directions.push_back(x);
    }
    d->robust.push_back(std::move(r));
  }
}

// One attribute or dataset of a group, by the member's type: strings and numbers as attributes
// (bool as int 0/1), string lists as string-array attributes, Eigen vectors and matrices as
// float64 datasets (a row vector as a vector).
void Put(const h5::Group& g, const std::string& name, const std::string& v) {
  g.SetString(name, v);
}
void Put(const h5::Group& g, const std::string& name, const std::vector<std::string>& v) {
  g.SetStrings(name, v);
}
void Put(const h5::Group& g, const std::string& name, double v) { g.SetDouble(name, v); }
void Put(const h5::Group& g, const std::string& name, int v) { g.SetInt(name, v); }
void Put(const h5::Group& g, const std::string& name, Eigen::Index v) { g.SetInt(name, v); }
void Put(const h5::Group& g, const std::string& name, bool v) { g.SetInt(name, v ? 1 : 0); }
void Put(const h5::Group& g, const std::string& name, const Eigen::MatrixXd& v) {
  g.WriteMatrix(name, v);
}
void Put(const h5::Group& g, const std::string& name, const Eigen::VectorXd& v) {
  g.WriteVector(name, v);
}
void Put(const h5::Group& g, const std::string& name, const Eigen::RowVectorXd& v) {
  g.WriteVector(name, v.transpose());
}
void Get(const h5::Group& g, const std::string& name, std::string* v) { *v = g.GetString(name); }
void Get(const h5::Group& g, const std::string& name, std::vector<std::string>* v) {
  *v = g.GetStrings(name);
}
void Get(const h5::Group& g, const std::string& name, double* v) { *v = g.GetDouble(name); }
void Get(const h5::Group& g, const std::string& name, int* v) {
  *v = static_cast<int>(g.GetInt(name));
}
void Get(const h5::Group& g, const std::string& name, Eigen::Index* v) { *v = g.GetInt(name); }
void Get(const h5::Group& g, const std::string& name, bool* v) { *v = g.GetInt(name) != 0; }
void Get(const h5::Group& g, const std::string& name, Eigen::MatrixXd* v) {
  *v = g.ReadMatrix(name);
}
void Get(const h5::Group& g, const std::string& name, Eigen::VectorXd* v) {
  *v = g.ReadVector(name);
}
void Get(const h5::Group& g, const std::string& name, Eigen::RowVectorXd* v) {
  *v = g.ReadVector(name).transpose();
}

// The members of /lqff and of its subgroups, named once for the writer and the reader: each
// calls visit(group, name, member) on its side's group. `design` is an LqffDesign, const or not.
template <typename Design, typename Visit>
void VisitLqffMembers(Design& r, const h5::Group& g, const h5::Group& bode,
                      const h5::Group& implementation, Visit visit) {
  visit(g, "model", r.model);
  visit(g, "model_description", r.model_description);
  visit(g, "state_names", r.state_names);
  visit(g, "state_units", r.state_units);
  visit(g, "input_name", r.input_name);
  visit(g, "input_unit", r.input_unit);
  visit(g, "disturbance_name", r.disturbance_name);
  visit(g, "disturbance_unit", r.disturbance_unit);
  visit(g, "A", r.A);
  visit(g, "B", r.B);
  visit(g, "E", r.E);
  visit(g, "W1", r.W1);
  visit(g, "W3", r.W3);
  visit(g, "discrete_design", r.discrete_design);
  visit(g, "P", r.P);
  visit(g, "K", r.K);
  visit(g, "relative_residual", r.relative_residual);
  visit(g, "schur_relative_residual", r.schur_relative_residual);
  visit(g, "newton_steps", r.newton_steps);
  visit(g, "dc_gain_reduction", r.dc_gain_reduction);
  visit(bode, "frequency_hz", r.bode_frequency_hz);
  visit(bode, "open_loop", r.bode_open_loop);
  visit(bode, "lqr", r.bode_lqr);
  visit(bode, "lqr_ff", r.bode_lqr_ff);
  auto& c = r.controller;
  visit(implementation, "dt", c.dt);
  visit(implementation, "Ad", c.Ad);
  visit(implementation, "Bd", c.Bd);
  visit(implementation, "Ed", c.Ed);
  visit(implementation, "K", c.K);
  visit(implementation, "g", c.g);
  visit(implementation, "L", c.L);
  visit(implementation, "Cy", c.Cy);
  visit(implementation, "Dy", c.Dy);
  visit(implementation, "Fy", c.Fy);
  visit(implementation, "current_row", c.current_row);
  visit(implementation, "current_input", c.current_input);
  visit(implementation, "current_state", c.current_state);
  visit(implementation, "process_noise", r.process_noise);
  visit(implementation, "input_noise", r.input_noise);
  visit(implementation, "sensor_noise", r.sensor_noise);
}

// /lqff: the design (continuous or discrete) and its digital implementation at fs.
void WriteLqff(const h5::File& f, const LqffDesign& r) {
  h5::Group g = f.CreateGroup("lqff");
  g.SetString("description",
              "LQR feedback + optimal preview feedforward (Hampton et al. 1992, eqs. 33, 35, 41): "
              "u = -K x + sum_r Kf_r f^(r), f = E w; the design model x' = A x + B u + E w with "
              "cost 1/2 int(x' W1 x + u' W3 u)");
  std::vector<std::string> names;
  Eigen::VectorXd values(static_cast<Eigen::Index>(r.parameters.size()));
  Eigen::Index i = 0;
  for (const auto& [name, value] : r.parameters) {
    names.push_back(name);
    values(i++) = value;
  }
  g.SetStrings("parameter_names", names);
  g.WriteVector("parameter_values", values);
  g.SetInt("derivatives", static_cast<int64_t>(r.feedforward.size()) - 1);
  for (size_t k = 0; k < r.feedforward.size(); ++k) {
    g.WriteMatrix("Kf_" + std::to_string(k), r.feedforward[k]);
  }
  g.WriteVector("poles_real", r.poles.real());
  g.WriteVector("poles_imag", r.poles.imag());
  h5::Group b = g.CreateGroup("bode");
  b.SetString("description",
              "transmissibility |x_e / d| from the wall to the experiment (equal to the "
              "acceleration ratio): open loop, LQR alone, LQR + feedforward; 1 = no isolation");
  h5::Group h = g.CreateGroup("implementation");
  h.SetString("description",
              "the digital controller at sample_rate_hz: ZOH model (Ad, Bd, Ed), gains K and g "
              "(feedforward on w and its backward differences), steady-state Kalman predictor "
              "L on the sensors y = Cy x + Dy u + Fy w; command = current_row x + current_input u");
  VisitLqffMembers(r, g, b, h, [](const h5::Group& group, const char* name, const auto& member) {
    Put(group, name, member);
  });
}

LqffDesign ReadLqff(const h5::File& f, const FeedforwardDesign& d) {
  h5::Group g = f.OpenGroup("lqff");
  LqffDesign r;
  const std::vector<std::string> names = g.GetStrings("parameter_names");
  const Eigen::VectorXd values = g.ReadVector("parameter_values");
  if (static_cast<Eigen::Index>(names.size()) != values.size()) {
    throw InputError(g.Where() + ": parameter_names and parameter_values differ in length");
  }
  for (size_t i = 0; i < names.size(); ++i)
    r.parameters[names[i]] = values(static_cast<Eigen::Index>(i));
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
  const h5::Group b = g.OpenGroup("bode");
  const h5::Group h = g.OpenGroup("implementation");
  VisitLqffMembers(r, g, b, h, [](const h5::Group& group, const char* name, auto& member) {
    Get(group, name, &member);
  });
  const LqffControllerData& c = r.controller;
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

// Reads the design of `method` with `read` (one of the Read* above) as the design variant; the
// variant's alternative at the method's index must be what `read` returns.
template <FeedforwardMethod method, auto read>
FeedforwardMethodDesign ReadMethodDesign(const h5::File& f, const FeedforwardDesign& d) {
  return FeedforwardMethodDesign(std::in_place_index<static_cast<std::size_t>(method)>, read(f, d));
}

using MethodDesignReader = FeedforwardMethodDesign (*)(const h5::File&, const FeedforwardDesign&);

// Indexed by FeedforwardMethod.
constexpr MethodDesignReader kMethodDesignReaders[] = {
    &ReadMethodDesign<FeedforwardMethod::kMeLms, &ReadLms>,
    &ReadMethodDesign<FeedforwardMethod::kSineCosine, &ReadSineCosine>,
    &ReadMethodDesign<FeedforwardMethod::kAdaptiveBasis, &ReadAdaptiveBasis>,
    &ReadMethodDesign<FeedforwardMethod::kFrequencyDomainClearBox, &ReadFdcb>,
    &ReadMethodDesign<FeedforwardMethod::kAdjoint, &ReadAdjoint>,
    &ReadMethodDesign<FeedforwardMethod::kLqff, &ReadLqff>,
};
static_assert(std::size(kMethodDesignReaders) == std::variant_size_v<FeedforwardMethodDesign>);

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
    WriteRobust(f, d);
    f.Close();
  }
  out.Commit();
}

FeedforwardDesign ReadFeedforwardFile(const std::string& path) {
  if (!InCheckedRead()) {
    return ReadIsolated(path, kHdf5Library, [&] { return ReadFeedforwardFile(path); });
  }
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
  d.fs = h5::ReadSampleRate(f);
  d.actuator_names = f.GetStrings("actuator_names");
  d.actuator_units = f.GetStrings("actuator_units");
  d.sensor_names = f.GetStrings("sensor_names");
  d.sensor_units = f.GetStrings("sensor_units");
  d.model_method = f.GetString("model_method");
  d.method_design = kMethodDesignReaders[static_cast<std::size_t>(method)](f, d);
  ReadPredictions(f, &d);
  ReadRobust(f, &d);
  d.provenance = h5::ReadProvenance(f);
  return d;
}

}  // namespace vibiso
