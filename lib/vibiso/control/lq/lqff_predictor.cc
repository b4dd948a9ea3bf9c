#include "vibiso/control/lq/lqff_predictor.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {

LqffPredictor DesignLqffPredictor(const SampledLqffModel& model,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Cy,
                                  const LqffPredictorOptions& options) {
  const Eigen::MatrixXd& Ad = model.Ad;
  const Eigen::MatrixXd& Bd = model.Bd;
  const Eigen::MatrixXd& Ed = model.Ed;
  const Eigen::Index n = Ad.rows();
  if (n < 1 || Ad.cols() != n || Bd.rows() != n || Bd.cols() != 1 || Ed.rows() != n ||
      Ed.cols() != 1) {
    throw UsageError("DesignLqffPredictor: expected Ad n x n, Bd and Ed n x 1");
  }
  if (Cy.cols() != n || Cy.rows() < 1) {
    throw UsageError("DesignLqffPredictor: Cy must be q x " + std::to_string(n));
  }
  for (const auto& [v, name] :
       {std::pair<double, const char*>{options.process_noise, "process_noise"},
        {options.input_noise, "input_noise"}}) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw UsageError(std::string("DesignLqffPredictor: ") + name +
                       ": expected a positive number, got " + ShortNumber(v));
    }
  }
  if (options.sensor_noise.size() != Cy.rows() || !options.sensor_noise.allFinite() ||
      !(options.sensor_noise.array() > 0).all()) {
    throw UsageError("DesignLqffPredictor: sensor_noise: expected " + std::to_string(Cy.rows()) +
                     " positive entries (one per sensor)");
  }
  if (options.known_state < -1 || options.known_state >= n) {
    throw UsageError("DesignLqffPredictor: known_state: expected -1 or 0 to " +
                     std::to_string(n - 1) + ", got " + std::to_string(options.known_state));
  }

  const double sw = options.process_noise;
  const double su = options.input_noise;
  const Eigen::MatrixXd Qn = sw * sw * Ed * Ed.transpose() + su * su * Bd * Bd.transpose();
  const Eigen::MatrixXd Rn = options.sensor_noise.cwiseAbs2().asDiagonal();
  LqffPredictor p;
  p.filter = SolveDare(Ad.transpose(), Cy.transpose(), Qn, Rn);
  p.L = p.filter.K.transpose();
  const Eigen::Index known = options.known_state;
  if (known >= 0) p.L.row(known).setZero();
  p.error_dynamics = Ad - p.L * Cy;
  if (known >= 0) {
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (i != known) keep.push_back(i);
    }
    p.error_dynamics = Eigen::MatrixXd(p.error_dynamics(keep, keep));
  }
  p.spectral_radius = p.error_dynamics.size() == 0
                          ? 0.0
                          : Eigen::EigenSolver<Eigen::MatrixXd>(p.error_dynamics)
                                .eigenvalues()
                                .cwiseAbs()
                                .maxCoeff();
  return p;
}

void CheckPredictor(const LqffPredictor& predictor) {
  if (!(predictor.spectral_radius < 1.0)) {
    throw NumericalError("the state predictor is not stable (spectral radius " +
                         ShortNumber(predictor.spectral_radius) + ")");
  }
}

Eigen::Index KnownCurrentState(const Eigen::Ref<const Eigen::RowVectorXd>& current_row,
                               double current_input) {
  if (current_input != 0.0 || current_row.size() == 0) return -1;
  Eigen::Index j = -1;
  const double peak = current_row.cwiseAbs().maxCoeff(&j);
  return peak == 1.0 && current_row.cwiseAbs().sum() == 1.0 ? j : -1;
}

}  // namespace vibiso
