#include "vibiso/plant/hampton.h"

#include <cmath>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/plant/hampton_fields.h"
#include "vibiso/plant/param_table.h"

namespace vibiso {
namespace {

using plant_internal::kInf;
using S = HamptonSdofParams;
using T = HamptonTwoMassParams;

const std::vector<plant_internal::ParamField<S>>& SdofFields() {
  static const std::vector<plant_internal::ParamField<S>> fields = [] {
    auto f = plant_internal::HamptonSingleMassFields<S>();
    f.push_back({"fs", &S::fs, 0, kInf, true, "Hz"});
    return f;
  }();
  return fields;
}

const std::vector<plant_internal::ParamField<T>>& TwoMassFields() {
  static const std::vector<plant_internal::ParamField<T>> fields = [] {
    auto f = plant_internal::HamptonSingleMassFields<T>();
    f.push_back({"accel_mass", &T::accel_mass, 0, kInf, true, "kg"});
    f.push_back({"accel_frequency", &T::accel_frequency, 0, kInf, true, "Hz"});
    f.push_back({"accel_damping", &T::accel_damping, 0, kInf, true, "1"});
    f.push_back({"fs", &T::fs, 0, kInf, true, "Hz"});
    return f;
  }();
  return fields;
}

std::string UmbilicalText(double m, double k, double c) {
  return "m = " + ShortNumber(m) + " kg, k = " + ShortNumber(k) + " N/m, c = " + ShortNumber(c) +
         " N s/m (f_n = " + ShortNumber(std::sqrt(k / m) / (2 * M_PI)) +
         " Hz, zeta = " + ShortNumber(c / (2 * std::sqrt(k * m))) + ")";
}

// The channels both Hampton plants share: the actuator current in, the wall acceleration as the
// disturbance, and two outputs, an acceleration reading named `acceleration_output` (m/s^2) and
// the relative position (m).
void SetHamptonChannels(const std::string& acceleration_output, PlantModel* model) {
  StateSpace& ss = model->plant;
  ss.input_names = {"actuator_current"};
  ss.input_units = {"A"};
  ss.output_names = {acceleration_output, "relative_position"};
  ss.output_units = {"m/s^2", "m"};
  model->disturbance_names = {"wall_acceleration"};
  model->disturbance_units = {"m/s^2"};
}

}  // namespace

HamptonSdofParams HamptonSdofParamsWithOverrides(const ParamMap& overrides) {
  return plant_internal::ApplyOverrides("sdof", SdofFields(), S{}, overrides);
}

HamptonTwoMassParams HamptonTwoMassParamsWithOverrides(const ParamMap& overrides) {
  return plant_internal::ApplyOverrides("two-mass", TwoMassFields(), T{}, overrides);
}

PlantModel MakeHamptonSdof(const S& p) {
  plant_internal::ValidateParams("sdof", SdofFields(), p);
  const double m = p.mass, k = p.stiffness, c = p.damping, a = p.alpha;
  PlantModel model;
  StateSpace& ss = model.plant;
  ss.A.resize(2, 2);
  ss.A << 0, 1, -k / m, -c / m;
  ss.B.resize(2, 1);
  ss.B << 0, -a / m;
  ss.C.resize(2, 2);
  ss.C << -k / m, -c / m, 1, 0;
  ss.D.resize(2, 1);
  ss.D << -a / m, 0;
  model.Bw.resize(2, 1);
  model.Bw << 0, -1;
  model.Dw = Eigen::MatrixXd::Zero(2, 1);
  ss.state_names = {"relative_position", "relative_velocity"};
  SetHamptonChannels("experiment_acceleration", &model);
  model.name = "sdof";
  model.description =
      "Hampton et al. 1992 single-mass microgravity isolator (relative-state model, wall "
      "acceleration disturbance): " +
      UmbilicalText(m, k, c) + ", magnetic actuator alpha = " + ShortNumber(a) +
      " N/A. Outputs: experiment absolute acceleration (m/s^2) and relative "
      "position (m). SI units; see docs/plants.md for the paper's 0.1 % damping discrepancy.";
  model.default_fs = p.fs;
  model.actuator_limit = 0.0;  // the paper states no current limit
  model.parameters = plant_internal::ParamsToMap(SdofFields(), p);
  return model;
}

PlantModel MakeHamptonTwoMass(const T& p) {
  plant_internal::ValidateParams("two-mass", TwoMassFields(), p);
  const double m1 = p.mass, k1 = p.stiffness, c1 = p.damping, a = p.alpha, m2 = p.accel_mass;
  const double wa = 2 * M_PI * p.accel_frequency;
  const double k2 = m2 * wa * wa, c2 = 2 * p.accel_damping * std::sqrt(k2 * m2);
  // Rows of x1'' and x2'' over s = [s1, s2, s3, s4], and x1'' per unit current.
  Eigen::RowVector4d acc1, acc2;
  acc1 << -k1 / m1, k2 / m1, -c1 / m1, c2 / m1;
  acc2 << 0, -k2 / m2, 0, -c2 / m2;
  const double acc1_u = -a / m1;

  PlantModel model;
  StateSpace& ss = model.plant;
  ss.A = Eigen::MatrixXd::Zero(4, 4);
  ss.A(0, 2) = 1;
  ss.A(1, 3) = 1;
  ss.A.row(2) = acc1;
  ss.A.row(3) = acc2 - acc1;
  ss.B.resize(4, 1);
  ss.B << 0, 0, acc1_u, -acc1_u;
  ss.C = Eigen::MatrixXd::Zero(2, 4);
  ss.C(0, 1) = -k2 / m2;
  ss.C(1, 0) = 1;
  ss.D = Eigen::MatrixXd::Zero(2, 1);
  model.Bw.resize(4, 1);
  model.Bw << 0, 0, -1, 0;  // the wall acceleration drops out of x2'' - x1''
  model.Dw = Eigen::MatrixXd::Zero(2, 1);
  ss.state_names = {"relative_position", "accelerometer_deflection", "relative_velocity",
                    "accelerometer_deflection_rate"};
  SetHamptonChannels("accelerometer", &model);
  model.name = "two-mass";
  model.description =
      "Hampton et al. 1992 two-mass model: experiment (" + UmbilicalText(m1, k1, c1) +
      ") with an attached accelerometer (proof mass " + ShortNumber(m2) + " kg, resonance " +
      ShortNumber(p.accel_frequency) + " Hz, damping " + ShortNumber(p.accel_damping) +
      "), magnetic actuator alpha = " + ShortNumber(a) +
      " N/A. Outputs: calibrated accelerometer reading (m/s^2) and relative position (m); "
      "disturbance: wall acceleration (m/s^2). SI units; see docs/plants.md.";
  model.default_fs = p.fs;
  model.actuator_limit = 0.0;
  model.parameters = plant_internal::ParamsToMap(TwoMassFields(), p);
  return model;
}

}  // namespace vibiso
