#include "vibiso/plant/frequency_response.h"

#include <Eigen/LU>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso {

Eigen::MatrixXcd FrequencyResponse(const StateSpace& sys, double f_hz) {
  if (!std::isfinite(f_hz)) throw UsageError("FrequencyResponse: frequency must be finite");
  const Eigen::Index n = sys.states();
  const double w = 2.0 * M_PI * f_hz;
  const std::complex<double> s = sys.continuous() ? std::complex<double>(0.0, w)
                                                  : std::exp(std::complex<double>(0.0, w * sys.dt));
  Eigen::MatrixXcd result = sys.D.cast<std::complex<double>>();
  if (n == 0) return result;

  Eigen::MatrixXcd resolvent = -sys.A.cast<std::complex<double>>();
  resolvent.diagonal().array() += s;
  // Equilibrate rows then columns (physical models mix entries from 1 to 1e7 and more), so that
  // rcond measures closeness to a pole rather than bad scaling; then a partial-pivot LU solve
  // (no explicit inverse).
  Eigen::VectorXd row_scale = resolvent.cwiseAbs().rowwise().maxCoeff();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (row_scale(i) == 0.0) row_scale(i) = 1.0;  // a zero row: singular, caught below
  }
  resolvent = row_scale.cwiseInverse().asDiagonal() * resolvent;
  Eigen::VectorXd col_scale = resolvent.cwiseAbs().colwise().maxCoeff().transpose();
  for (Eigen::Index j = 0; j < n; ++j) {
    if (col_scale(j) == 0.0) col_scale(j) = 1.0;
  }
  resolvent = resolvent * col_scale.cwiseInverse().asDiagonal();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(resolvent);
  const double rcond = lu.rcond();
  const Eigen::MatrixXcd x =
      col_scale.cwiseInverse().asDiagonal() *
      lu.solve(row_scale.cwiseInverse().asDiagonal() * sys.B.cast<std::complex<double>>());
  if (!(rcond > 64.0 * std::numeric_limits<double>::epsilon()) || !x.allFinite()) {
    throw NumericalError("FrequencyResponse: sI - A is singular at f = " + std::to_string(f_hz) +
                         " Hz (a pole on the " +
                         (sys.continuous() ? std::string("imaginary axis") : "unit circle") +
                         ", rcond " + std::to_string(rcond) + ")");
  }
  result.noalias() += sys.C.cast<std::complex<double>>() * x;
  return result;
}

}  // namespace vibiso
