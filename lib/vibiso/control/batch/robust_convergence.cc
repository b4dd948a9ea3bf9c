#include "vibiso/control/batch/robust_convergence.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

// Directions of G L with |lambda| at or below this fraction of the largest are outside its range.
constexpr double kRobustNullLoopGain = 1e-12;
// An eigenvector matrix of G L with a condition number above this has no usable basis.
constexpr double kRobustMaxEigenvectorCondition = 1e12;
// G L within this of a multiple of I (relative, Frobenius) is scalar; within this of its adjoint,
// Hermitian: rounding in forming L, far below any model error that matters.
constexpr double kRobustScalarTol = 1e-9;

// "+3.14" / "-0.02": two decimals, so that rounding-level errors read as +0.00.
std::string Signed(double v) {
  const std::string s = fmt::format("{:+.2f}", v);
  return s == "-0.00" ? "+0.00" : s;
}

}  // namespace

std::string ToString(RobustVerdict v) {
  switch (v) {
    case RobustVerdict::kRobust:
      return "robust";
    case RobustVerdict::kUncertain:
      return "uncertain";
    case RobustVerdict::kNotRobust:
      return "not robust";
  }
  return "uncertain";
}

RobustFrequency CheckRobustConvergence(double frequency_hz,
                                       const Eigen::Ref<const Eigen::MatrixXcd>& G,
                                       const Eigen::Ref<const Eigen::MatrixXcd>& L,
                                       const Eigen::Ref<const Eigen::MatrixXcd>& G_measured,
                                       const Eigen::Ref<const Eigen::MatrixXd>& standard_error,
                                       double confidence) {
  const Eigen::Index q = G.rows(), m = G.cols();
  if (q == 0 || m == 0 || L.rows() != m || L.cols() != q || G_measured.rows() != q ||
      G_measured.cols() != m || standard_error.rows() != q || standard_error.cols() != m) {
    throw UsageError("robust convergence at " + ShortNumber(frequency_hz) +
                     " Hz: G, L, the measured G and its standard error disagree in shape");
  }
  if (!G.allFinite() || !L.allFinite() || !G_measured.allFinite() || !standard_error.allFinite()) {
    throw NumericalError("robust convergence at " + ShortNumber(frequency_hz) +
                         " Hz: non-finite model, learning matrix or measured response");
  }
  if (!(confidence >= 0)) throw UsageError("robust convergence: confidence factor must be >= 0");
  RobustFrequency out;
  out.frequency_hz = frequency_hz;
  const Eigen::MatrixXcd GL = G * L;
  // The frame: G L = V Lambda V^-1. A scalar G L (the phase law's gamma I with an exact inverse)
  // leaves V free: take the model's principal output directions (left singular vectors of G,
  // strongest first), so that direction k means the same as in the plant. A Hermitian one (svd,
  // reginv, adjoint) gets orthonormal eigenvectors; any other its eigenvectors.
  const double gl_norm = GL.norm();
  const std::complex<double> mean = GL.trace() / static_cast<double>(q);
  Eigen::MatrixXcd V;
  Eigen::VectorXcd lambda;
  if ((GL - mean * Eigen::MatrixXcd::Identity(q, q)).norm() <= kRobustScalarTol * gl_norm) {
    V = Eigen::JacobiSVD<Eigen::MatrixXcd>(G, Eigen::ComputeFullU).matrixU();
    lambda = Eigen::VectorXcd::Constant(q, mean);
  } else if ((GL - GL.adjoint()).norm() <= kRobustScalarTol * gl_norm) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es((GL + GL.adjoint()) / 2.0);
    V = es.eigenvectors();
    lambda = es.eigenvalues().cast<std::complex<double>>();
  } else {
    const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(GL);
    if (es.info() != Eigen::Success) {
      throw NumericalError("robust convergence at " + ShortNumber(frequency_hz) +
                           " Hz: the eigenvalues of G L did not converge");
    }
    V = es.eigenvectors();
    lambda = es.eigenvalues();
  }
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
  const Eigen::MatrixXcd Vinv = lu.inverse();
  const double cond = V.norm() * Vinv.norm();
  if (!std::isfinite(cond) || cond > kRobustMaxEigenvectorCondition) {
    throw NumericalError("robust convergence at " + ShortNumber(frequency_hz) +
                         " Hz: G L has no eigenvector basis (condition number " +
                         ShortNumber(cond) + ")");
  }
  std::vector<Eigen::Index> order(static_cast<size_t>(q));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(lambda(a)) > std::abs(lambda(b));
  });
  const double largest = std::abs(lambda(order[0]));
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i : order) {
    if (std::abs(lambda(i)) > kRobustNullLoopGain * largest) kept.push_back(i);
  }
  // (R1) on the kept directions: Utilde = V^-1 G_t L V Lambda^-1.
  const Eigen::MatrixXcd true_loop = Vinv * G_measured * L * V;
  const Eigen::MatrixXcd LV = L * V;
  const Eigen::Index k = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXcd U(k, k);
  for (Eigen::Index a = 0; a < k; ++a) {
    for (Eigen::Index b = 0; b < k; ++b) U(a, b) = true_loop(kept[a], kept[b]) / lambda(kept[b]);
  }
  out.hermitian_part_min = k > 0 ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(
                                       (U + U.adjoint()) / 2.0, Eigen::EigenvaluesOnly)
                                       .eigenvalues()
                                       .minCoeff()
                                 : 0.0;
  const Eigen::MatrixXcd T = Eigen::MatrixXcd::Identity(q, q) - G_measured * L;
  out.measured_spectral_radius = T.eigenvalues().cwiseAbs().maxCoeff();
  out.verdict = RobustVerdict::kRobust;
  for (Eigen::Index a = 0; a < k; ++a) {
    const Eigen::Index i = kept[a];
    RobustDirection d;
    d.loop_gain = lambda(i);
    d.measured_error = U(a, a);
    const double mag = std::abs(d.loop_gain), arg = std::arg(d.loop_gain);
    double sum = 0.0;
    for (Eigen::Index r = 0; r < q; ++r) {
      for (Eigen::Index c = 0; c < m; ++c) {
        sum += std::abs(Vinv(i, r)) * standard_error(r, c) * std::abs(LV(c, i));
      }
    }
    d.error_radius = confidence * sum / mag;
    d.gain_margin_pct = 100.0 * (2.0 * std::cos(arg) / mag - 1.0);
    d.phase_margin_deg = (std::acos(std::min(1.0, mag / 2.0)) - std::abs(arg)) * 180.0 / M_PI;
    // (R3) scaled by |lambda|: the disk |u - 1/lambda| < 1/|lambda| is |lambda u - 1| < 1.
    const double distance = std::abs(d.loop_gain * d.measured_error - 1.0);
    const double radius = d.error_radius * mag;
    d.measured_contraction = distance;
    if (distance + radius < 1.0) {
      d.verdict = RobustVerdict::kRobust;
    } else if (distance - radius >= 1.0) {
      d.verdict = RobustVerdict::kNotRobust;
    } else {
      d.verdict = RobustVerdict::kUncertain;
    }
    if (static_cast<int>(d.verdict) > static_cast<int>(out.verdict)) out.verdict = d.verdict;
    out.directions.push_back(d);
  }
  return out;
}

std::string DescribeRobustDirection(const RobustDirection& d) {
  const double gain_pct = 100.0 * (std::abs(d.measured_error) - 1.0);
  const double phase_deg = std::arg(d.measured_error) * 180.0 / M_PI;
  return ToString(d.verdict) + " (measured model error " + Signed(gain_pct) + " % / " +
         Signed(phase_deg) + " deg +- " + ShortNumber(100.0 * d.error_radius, 2) +
         " %, contraction " + ShortNumber(d.measured_contraction, 3) + "; tolerates " +
         Signed(d.gain_margin_pct) + " % gain or +-" + ShortNumber(d.phase_margin_deg, 3) +
         " deg phase)";
}

}  // namespace vibiso
