#include "vibiso/plant/hampton_lq.h"

#include <cassert>
#include <cmath>

#include "vibiso/core/error.h"
#include "vibiso/plant/hampton.h"
#include "vibiso/plant/hampton_fields.h"
#include "vibiso/plant/param_table.h"

namespace vibiso {
namespace {

using plant_internal::kInf;

// One parameter set for all five models; each model's table lists the fields it uses.
struct LqParams {
  double mass = 100 * kPoundMass;
  double stiffness = 0.3 * kPoundForce / kFoot;
  double damping = 0.000622 * kPoundForce / kFoot;
  double alpha = 5 * kPoundForce;
  double accel_mass = 0.05;
  double accel_frequency = 100.0;
  double accel_damping = 0.7;
  double plate_mass = 0.5;
  double cell_stiffness = 1e7;
  double cell_damping = 0.0;
  int integral_state = 0;
};

using LqField = plant_internal::ParamField<LqParams>;
using LqFields = std::vector<LqField>;

const LqFields& SingleMassFields() {
  static const LqFields fields = plant_internal::HamptonSingleMassFields<LqParams>();
  return fields;
}

const LqFields& AccelerometerFields() {
  static const LqFields fields = [] {
    LqFields f = SingleMassFields();
    f.push_back({"accel_mass", &LqParams::accel_mass, 0, kInf, true, "kg"});
    f.push_back({"accel_frequency", &LqParams::accel_frequency, 0, kInf, true, "Hz"});
    f.push_back({"accel_damping", &LqParams::accel_damping, 0, kInf, true, "1"});
    f.push_back({"integral_state", &LqParams::integral_state, 0, 1, false, "1"});
    return f;
  }();
  return fields;
}

const LqFields& LoadCellFields() {
  static const LqFields fields = [] {
    LqFields f = SingleMassFields();
    f.push_back({"plate_mass", &LqParams::plate_mass, 0, kInf, true, "kg"});
    f.push_back({"cell_stiffness", &LqParams::cell_stiffness, 0, kInf, true, "N/m"});
    f.push_back({"cell_damping", &LqParams::cell_damping, 0, kInf, false, "1"});
    f.push_back({"integral_state", &LqParams::integral_state, 0, 1, false, "1"});
    return f;
  }();
  return fields;
}

std::string LqUmbilicalText(double m, double k, double c) {
  return "m = " + ShortNumber(m) + " kg, k = " + ShortNumber(k) + " N/m, c = " + ShortNumber(c) +
         " N s/m";
}

// The end of the single-mass models' descriptions: their parameters.
std::string SingleMassText(const LqParams& p) {
  return LqUmbilicalText(p.mass, p.stiffness, p.damping) + ", alpha = " + ShortNumber(p.alpha) +
         " N/A.";
}

// What models 1 and 2 share: states x (or x - d) and the absolute velocity x', so that
// x'' = (-k x - c x' - alpha i)/m plus a disturbance term, and the position is the first state.
HamptonLqModel SingleMassAbsoluteVelocity(const LqParams& p) {
  const double m = p.mass, k = p.stiffness, c = p.damping, a = p.alpha;
  HamptonLqModel model;
  model.A.resize(2, 2);
  model.A << 0, 1, -k / m, -c / m;
  model.B.resize(2, 1);
  model.B << 0, -a / m;
  model.E.resize(2, 1);
  model.position_row.resize(2);
  model.position_row << 1, 0;
  model.acceleration_row.resize(2);
  model.acceleration_row << -k / m, -c / m;
  model.acceleration_input = -a / m;
  model.state_units = {"m", "m/s"};
  return model;
}

// Model 1 (eq. 3): absolute states, the umbilical force of the wall per unit mass as disturbance.
HamptonLqModel Sdof(const LqParams& p) {
  const double m = p.mass, k = p.stiffness, c = p.damping;
  HamptonLqModel model = SingleMassAbsoluteVelocity(p);
  model.E << 0, 1;
  model.disturbance_name = "umbilical forcing per unit mass (k d + c d')/m";
  model.disturbance_unit = "m/s^2";
  model.wall_polynomial << k / m, c / m, 0;
  model.position_wall = 0;
  model.acceleration_disturbance = 1;
  model.state_names = {"experiment_position", "experiment_velocity"};
  model.description =
      "Hampton et al. 1992 model 1 (eq. 3): absolute-state single-mass isolator, states x and "
      "x', input i, disturbance (k d + c d')/m; " +
      SingleMassText(p);
  return model;
}

// Model 2 (eq. 4 lost): relative position and absolute velocity keep the disturbance a velocity.
HamptonLqModel SdofRelative(const LqParams& p) {
  const double c_per_m = p.damping / p.mass;
  HamptonLqModel model = SingleMassAbsoluteVelocity(p);
  model.E << -1, c_per_m;
  model.disturbance_name = "wall velocity d'";
  model.disturbance_unit = "m/s";
  model.wall_polynomial << 0, 1, 0;
  model.position_wall = 1;
  model.acceleration_disturbance = c_per_m;
  model.state_names = {"relative_position", "experiment_velocity"};
  model.description =
      "Hampton et al. 1992 model 2 (eq. 4, reconstructed): single-mass isolator with states "
      "x - d and x', input i, disturbance the wall velocity d'; " +
      SingleMassText(p);
  return model;
}

// Model 3 (eqs. 5-8): the current is a state so that x'' is one (row a of eq. 5).
HamptonLqModel SdofAccel(const LqParams& p) {
  const double m = p.mass, k = p.stiffness, c = p.damping, a = p.alpha;
  HamptonLqModel model;
  model.A.resize(3, 3);
  model.A << 0, 1, 0, -k / m, -c / m, -a / m, 0, 0, 0;
  model.B.resize(3, 1);
  model.B << 0, 0, 1;
  model.E.resize(3, 1);
  model.E << 0, -1, 0;
  model.disturbance_name = "wall acceleration d''";
  model.disturbance_unit = "m/s^2";
  model.wall_polynomial << 0, 0, 1;
  model.position_row.resize(3);
  model.position_row << 1, 0, 0;
  model.position_wall = 1;
  model.acceleration_row.resize(3);
  model.acceleration_row << -k / m, -c / m, -a / m;
  model.acceleration_input = 0;
  model.acceleration_disturbance = 0;
  model.current_row.resize(3);
  model.current_row << 0, 0, 1;
  model.current_input = 0;
  model.state_names = {"relative_position", "relative_velocity", "actuator_current"};
  model.state_units = {"m", "m/s", "A"};
  model.input_name = "di/dt";
  model.input_unit = "A/s";
  model.description =
      "Hampton et al. 1992 model 3 (eqs. 5-8): single-mass isolator with states x - d, x' - d' "
      "and the current i, input the slew rate di/dt, disturbance the wall acceleration d''; "
      "x'' = [-k/m, -c/m, -alpha/m] x is weighted through W11 of eq. (5b); " +
      SingleMassText(p);
  return model;
}

// Models 4 and 5 share the chain wall -(k1, c1)- m1 -(k2, c2)- m2 with the actuator on m1 (eq. 10a
// for the accelerometer; the load cell swaps which body is the experiment). States (eq. 9):
// [x0,] x1 = x~1 - d, x2 = x~2 - x~1, x3 = x1', x4 = x2'.
HamptonLqModel TwoMassChain(double m1, double k1, double c1, double m2, double k2, double c2,
                            double a, bool integral_state) {
  Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> B = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix<double, 1, 5> acc1, acc2;  // x~1'', x~2'' over [x0..x4]
  acc1 << 0, -k1 / m1, k2 / m1, -c1 / m1, c2 / m1;
  acc2 << 0, 0, -k2 / m2, 0, -c2 / m2;
  A(0, 2) = 1;  // x0' = x2, the printed first row of (10a)
  A(1, 3) = 1;
  A(2, 4) = 1;
  A.row(3) = acc1;
  A.row(4) = acc2 - acc1;
  B(3) = -a / m1;
  B(4) = a / m1;
  const int first = integral_state ? 0 : 1;
  const int n = 5 - first;
  HamptonLqModel model;
  model.A = A.bottomRightCorner(n, n);
  model.B = B.bottomRows(n);
  model.E = Eigen::MatrixXd::Zero(n, 1);
  model.E(3 - first, 0) = -1;  // x3' = x~1'' - d''; d'' drops out of x4' = x~2'' - x~1''
  model.disturbance_name = "wall acceleration d''";
  model.disturbance_unit = "m/s^2";
  model.wall_polynomial << 0, 0, 1;
  model.acceleration_row = acc1.rightCols(n);  // the caller picks the experiment's row
  model.acceleration_input = -a / m1;
  model.acceleration_disturbance = 0;
  model.position_row = Eigen::RowVectorXd::Zero(n);
  model.position_row(1 - first) = 1;
  model.position_wall = 1;
  return model;
}

// The two-mass models' state units; with the integral state x0, its name and unit come first.
void SetTwoMassStateUnits(const LqParams& p, const char* integral_name, HamptonLqModel* model) {
  model->state_units = {"m", "m", "m/s", "m/s"};
  if (p.integral_state == 1) {
    model->state_names.insert(model->state_names.begin(), integral_name);
    model->state_units.insert(model->state_units.begin(), "m s");
  }
}

std::string IntegralStateNote(const LqParams& p) {
  return p.integral_state == 1 ? " Includes the paper's integral state x0 (x0' = x2), an "
                                 "uncontrollable mode at s = 0."
                               : "";
}

HamptonLqModel TwoMassAccel(const LqParams& p) {
  const double m1 = p.mass, k1 = p.stiffness, c1 = p.damping, a = p.alpha, m2 = p.accel_mass;
  const double wa = 2 * M_PI * p.accel_frequency;
  const double k2 = m2 * wa * wa, c2 = 2 * p.accel_damping * std::sqrt(k2 * m2);
  HamptonLqModel model = TwoMassChain(m1, k1, c1, m2, k2, c2, a, p.integral_state == 1);
  model.state_names = {"relative_position", "accelerometer_deflection", "relative_velocity",
                       "accelerometer_deflection_rate"};
  SetTwoMassStateUnits(p, "accelerometer_deflection_integral", &model);
  model.description =
      "Hampton et al. 1992 model 4 (eqs. 9-10): experiment m1 (" + LqUmbilicalText(m1, k1, c1) +
      ") with an accelerometer proof mass m2 = " + ShortNumber(m2) +
      " kg on k2 = " + ShortNumber(k2) + " N/m, c2 = " + ShortNumber(c2) +
      " N s/m; relative states, input i, disturbance the wall acceleration d''; alpha = " +
      ShortNumber(a) + " N/A." + IntegralStateNote(p);
  return model;
}

HamptonLqModel TwoMassLoadCell(const LqParams& p) {
  const double m1 = p.plate_mass, k1 = p.stiffness, c1 = p.damping, a = p.alpha, m2 = p.mass;
  const double k2 = p.cell_stiffness;
  const double c2 = 2 * p.cell_damping * std::sqrt(k2 * m1 * m2 / (m1 + m2));
  HamptonLqModel model = TwoMassChain(m1, k1, c1, m2, k2, c2, a, p.integral_state == 1);
  const int first = p.integral_state == 1 ? 0 : 1;
  const int n = 5 - first;
  // The experiment is m2: its position is x~2 = x1 + x2 + d, its only support the load cell.
  model.position_row = Eigen::RowVectorXd::Zero(n);
  model.position_row(1 - first) = 1;
  model.position_row(2 - first) = 1;
  model.acceleration_row = Eigen::RowVectorXd::Zero(n);
  model.acceleration_row(2 - first) = -k2 / m2;
  model.acceleration_row(4 - first) = -c2 / m2;
  model.acceleration_input = 0;
  model.state_names = {"plate_relative_position", "cell_deflection", "plate_relative_velocity",
                       "cell_deflection_rate"};
  SetTwoMassStateUnits(p, "cell_deflection_integral", &model);
  model.description =
      "Hampton et al. 1992 model 5 (eq. 11, reconstructed): a plate m1 = " + ShortNumber(m1) +
      " kg on the actuator, tied to the wall by the umbilicals (k = " + ShortNumber(k1) +
      " N/m, c = " + ShortNumber(c1) + " N s/m), carries the experiment m2 = " + ShortNumber(m2) +
      " kg on a load cell k2 = " + ShortNumber(k2) + " N/m, c2 = " + ShortNumber(c2) +
      " N s/m; experiment acceleration -(k2 x2 + c2 x4)/m2; input i, disturbance the wall "
      "acceleration d''; alpha = " +
      ShortNumber(a) + " N/A." + IntegralStateNote(p);
  return model;
}

struct ModelEntry {
  const char* name;
  const LqFields& (*fields)();
  HamptonLqModel (*make)(const LqParams&);
};

const std::vector<ModelEntry>& LqModelRegistry() {
  static const std::vector<ModelEntry> entries = {
      {"sdof", &SingleMassFields, &Sdof},
      {"sdof-relative", &SingleMassFields, &SdofRelative},
      {"sdof-accel", &SingleMassFields, &SdofAccel},
      {"two-mass-accel", &AccelerometerFields, &TwoMassAccel},
      {"two-mass-loadcell", &LoadCellFields, &TwoMassLoadCell},
  };
  return entries;
}

bool IsTwoMass(const HamptonLqModel& m) { return m.name.rfind("two-mass", 0) == 0; }

// k2 / m2 of the sensor body m2 (proof mass or experiment), from the model's parameters.
double SensorStiffnessPerMass(const HamptonLqModel& m) {
  if (m.name == "two-mass-loadcell") {
    return m.parameters.at("cell_stiffness") / m.parameters.at("mass");
  }
  const double wa = 2 * M_PI * m.parameters.at("accel_frequency");
  return wa * wa;
}

void CheckWeight(const std::string& model, const std::string& what, double v, bool positive) {
  const bool ok = std::isfinite(v) && (positive ? v > 0 : v >= 0);
  if (!ok) {
    throw UsageError("LQ weights for model '" + model + "': " + what + " = " + ShortNumber(v) +
                     (positive ? " must be finite and > 0" : " must be finite and >= 0"));
  }
}

void CheckDiagonalSize(const HamptonLqModel& model, const HamptonLqWeights& w) {
  if (!w.diagonal.empty() && w.diagonal.size() != static_cast<size_t>(model.A.rows())) {
    throw UsageError("LQ weights for model '" + model.name + "': diagonal has " +
                     std::to_string(w.diagonal.size()) + " entries; expected " +
                     std::to_string(model.A.rows()) + " (one per state)");
  }
}

}  // namespace

std::vector<std::string> HamptonLqModelNames() {
  std::vector<std::string> names;
  for (const auto& e : LqModelRegistry()) names.push_back(e.name);
  return names;
}

HamptonLqModel MakeHamptonLqModel(const std::string& name, const ParamMap& overrides) {
  const ModelEntry* entry = nullptr;
  for (const auto& e : LqModelRegistry()) {
    if (name == e.name) entry = &e;
  }
  if (entry == nullptr) {
    std::string valid;
    for (const auto& n : HamptonLqModelNames()) valid += (valid.empty() ? "" : ", ") + n;
    throw UsageError("unknown Hampton LQ model '" + name + "'; valid models: " + valid);
  }
  const LqFields& fields = entry->fields();
  const LqParams p = plant_internal::ApplyOverrides(name, fields, LqParams{}, overrides);
  plant_internal::ValidateParams(name, fields, p);
  HamptonLqModel model = entry->make(p);
  model.name = name;
  const Eigen::Index n = model.A.rows();
  if (model.current_row.size() == 0) {
    model.current_row = Eigen::RowVectorXd::Zero(n);
    model.current_input = 1;
  }
  if (model.input_name.empty()) {
    model.input_name = "i";
    model.input_unit = "A";
  }
  for (const auto& [key, value] : plant_internal::ParamsToMap(fields, p)) {
    model.parameters[key] = value;
  }
  assert(model.B.rows() == n && model.E.rows() == n && model.position_row.size() == n &&
         model.acceleration_row.size() == n && model.current_row.size() == n &&
         model.state_names.size() == static_cast<size_t>(n));
  return model;
}

Eigen::MatrixXd HamptonLqStateWeight(const HamptonLqModel& model, const HamptonLqWeights& w) {
  const Eigen::Index n = model.A.rows();
  CheckWeight(model.name, "w11", w.w11, false);
  CheckWeight(model.name, "w22", w.w22, false);
  CheckWeight(model.name, "rho", w.rho, false);
  CheckWeight(model.name, "w3", w.w3, true);
  CheckDiagonalSize(model, w);
  for (size_t i = 0; i < w.diagonal.size(); ++i) {
    CheckWeight(model.name, "diagonal[" + std::to_string(i) + "]", w.diagonal[i], false);
  }

  Eigen::MatrixXd W1 = Eigen::MatrixXd::Zero(n, n);
  if (!w.diagonal.empty()) {
    for (Eigen::Index i = 0; i < n; ++i) W1(i, i) = w.diagonal[static_cast<size_t>(i)];
  } else if (IsTwoMass(model)) {
    // States [x0,] x1, x2, x3, x4: x1 and x3 are the last four's first and third.
    W1(n - 4, n - 4) = w.w11;
    W1(n - 2, n - 2) = w.w22;
  } else {
    W1(0, 0) = w.w11;
    W1(1, 1) = w.w22;
  }

  if (w.rho > 0) {
    if (model.name == "sdof-accel") {
      // W11 of eq. (5b): x' (a a') x = (a x)^2 = x''^2.
      const Eigen::VectorXd a = model.acceleration_row.transpose();
      W1 += w.rho * a * a.transpose();
    } else if (IsTwoMass(model)) {
      // The sensor body m2 hangs on k2 alone (plus c2): its calibrated reading is -(k2/m2) x2.
      const double g = SensorStiffnessPerMass(model);
      W1(n - 3, n - 3) += w.rho * g * g;
    } else {
      throw UsageError("LQ weights for model '" + model.name + "': rho = " + ShortNumber(w.rho) +
                       " needs an acceleration state; model '" + model.name +
                       "' has none (use sdof-accel or a two-mass model, or rho = 0)");
    }
  }
  return W1;
}

HamptonLqWeights HamptonLqWeightsFromPaperUnits(const HamptonLqModel& model,
                                                const HamptonLqWeights& w) {
  CheckDiagonalSize(model, w);
  constexpr double kLengthWeight = 1.0 / (kFoot * kFoot);
  HamptonLqWeights si = w;
  si.w11 *= kLengthWeight;
  si.w22 *= kLengthWeight;
  si.rho *= kLengthWeight;
  for (size_t i = 0; i < si.diagonal.size(); ++i) {
    if (model.state_units[i] != "A") si.diagonal[i] *= kLengthWeight;
  }
  return si;
}

}  // namespace vibiso
