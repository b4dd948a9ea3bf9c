#include "vibiso/plant/random_mimo.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <random>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/plant/param_table.h"

namespace vibiso {
namespace {

using plant_internal::kInf;
using RandomMimoField = plant_internal::ParamField<RandomMimoParams>;

const std::vector<RandomMimoField>& RandomMimoFields() {
  static const std::vector<RandomMimoField> fields = {
      {"states", &RandomMimoParams::states, 1, 200, false, "1"},
      {"inputs", &RandomMimoParams::inputs, 1, 50, false, "1"},
      {"outputs", &RandomMimoParams::outputs, 1, 50, false, "1"},
      {"disturbances", &RandomMimoParams::disturbances, 1, 50, false, "1"},
      {"seed", &RandomMimoParams::seed, 0, 9007199254740992.0, false, "1"},
      {"f_min", &RandomMimoParams::f_min, 0, kInf, true, "Hz"},
      {"f_max", &RandomMimoParams::f_max, 0, kInf, true, "Hz"},
      {"zeta_min", &RandomMimoParams::zeta_min, 0, 1, true, "1"},
      {"zeta_max", &RandomMimoParams::zeta_max, 0, 1, true, "1"},
      {"feedthrough", &RandomMimoParams::feedthrough, 0, kInf, false, "V/V"},
      {"fs", &RandomMimoParams::fs, 0, kInf, true, "Hz"},
  };
  return fields;
}

Eigen::MatrixXd Gaussian(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = n01(rng);
  }
  return m;
}

std::vector<std::string> Numbered(const std::string& prefix, int count) {
  std::vector<std::string> v;
  for (int i = 1; i <= count; ++i) v.push_back(prefix + std::to_string(i));
  return v;
}

}  // namespace

RandomMimoParams RandomMimoParamsWithOverrides(const ParamMap& overrides) {
  return plant_internal::ApplyOverrides("random-mimo", RandomMimoFields(), RandomMimoParams{}, overrides);
}

PlantModel MakeRandomMimo(const RandomMimoParams& p) {
  plant_internal::ValidateParams("random-mimo", RandomMimoFields(), p);
  if (p.f_max < p.f_min) {
    throw UsageError("plant 'random-mimo': parameter f_max = " + ShortNumber(p.f_max) +
                     " Hz must be >= f_min = " + ShortNumber(p.f_min) + " Hz");
  }
  if (p.zeta_max < p.zeta_min) {
    throw UsageError("plant 'random-mimo': parameter zeta_max = " + ShortNumber(p.zeta_max) +
                     " must be >= zeta_min = " + ShortNumber(p.zeta_min));
  }
  const int n = p.states, m = p.inputs, q = p.outputs, d = p.disturbances;
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int modes = (n + 1) / 2;  // a real pole counts as a mode
  const double gain_scale = 1.0 / std::sqrt(static_cast<double>(modes));

  Eigen::MatrixXd Am = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd Bm = Eigen::MatrixXd::Zero(n, m);
  Eigen::MatrixXd Bwm = Eigen::MatrixXd::Zero(n, d);
  const double log_lo = std::log(p.f_min), log_hi = std::log(p.f_max);
  for (int i = 0; i < n / 2; ++i) {
    const double w = 2.0 * M_PI * std::exp(log_lo + (log_hi - log_lo) * unit(rng));
    const double zeta = p.zeta_min + (p.zeta_max - p.zeta_min) * unit(rng);
    const int r = 2 * i;
    Am(r, r + 1) = w;
    Am(r + 1, r) = -w;
    Am(r + 1, r + 1) = -2.0 * zeta * w;
    Bm.row(r + 1) = w * Gaussian(1, m, rng);
    Bwm.row(r + 1) = w * gain_scale * Gaussian(1, d, rng);
  }
  if (n % 2 == 1) {
    const double w = 2.0 * M_PI * std::exp(log_lo + (log_hi - log_lo) * unit(rng));
    Am(n - 1, n - 1) = -w;
    Bm.row(n - 1) = w * Gaussian(1, m, rng);
    Bwm.row(n - 1) = w * gain_scale * Gaussian(1, d, rng);
  }
  const Eigen::MatrixXd Cm = gain_scale * Gaussian(q, n, rng);

  // Random orthogonal Q (QR of a Gaussian matrix, signs fixed so Q is Haar-distributed) times a
  // diagonal scaling in [0.5, 2]: a real similarity that mixes all states, cond(T) <= 4.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Gaussian(n, n, rng));
  Eigen::MatrixXd Q = qr.householderQ();
  const Eigen::MatrixXd R = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int j = 0; j < n; ++j) {
    if (R(j, j) < 0) Q.col(j) = -Q.col(j);
  }
  Eigen::VectorXd scales(n);
  for (int j = 0; j < n; ++j) scales(j) = std::exp2(-1.0 + 2.0 * unit(rng));
  const Eigen::MatrixXd T = Q * scales.asDiagonal();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(T);
  const Eigen::MatrixXd Tinv = lu.inverse();

  PlantModel model;
  model.name = "random-mimo";
  model.description = "Random stable continuous-time plant: " + std::to_string(n) + " states, " +
                      std::to_string(m) + " inputs, " + std::to_string(q) + " outputs, seed " +
                      std::to_string(p.seed) + "; modes log-uniform in [" + ShortNumber(p.f_min) +
                      ", " + ShortNumber(p.f_max) + "] Hz, damping in [" + ShortNumber(p.zeta_min) +
                      ", " + ShortNumber(p.zeta_max) + "], hidden by a random real similarity.";
  model.plant.A = T * Am * Tinv;
  model.plant.B = T * Bm;
  model.plant.C = Cm * Tinv;
  model.plant.D = p.feedthrough > 0 ? Eigen::MatrixXd(p.feedthrough * Gaussian(q, m, rng))
                                    : Eigen::MatrixXd::Zero(q, m);
  model.plant.input_names = Numbered("u", m);
  model.plant.input_units.assign(m, "V");
  model.plant.output_names = Numbered("y", q);
  model.plant.output_units.assign(q, "V");
  model.Bw = T * Bwm;
  model.Dw = Eigen::MatrixXd::Zero(q, d);
  model.disturbance_names = Numbered("w", d);
  model.disturbance_units.assign(d, "V");
  model.default_fs = p.fs;
  model.actuator_limit = 0.0;
  model.parameters = plant_internal::ParamsToMap(RandomMimoFields(), p);
  return model;
}

}  // namespace vibiso
