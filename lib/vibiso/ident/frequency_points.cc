#include "vibiso/ident/frequency_points.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/window.h"

namespace vibiso {
namespace {

constexpr Eigen::Index kMinFrequencyPointBlock = 16;
// Below this reciprocal condition number of the unit-diagonal X^H X the inputs' phasors are
// taken as collinear: the split of the response between inputs is then noise.
constexpr double kFrequencyPointMinRcond = 1e-10;

}  // namespace

FrequencyPointEstimate EstimateFrequencyPoints(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                               const Eigen::Ref<const Eigen::MatrixXd>& u,
                                               double fs, const std::vector<double>& frequencies_hz,
                                               const FrequencyPointOptions& options) {
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw UsageError("frequency points: expected a sample rate > 0, got " + ShortNumber(fs));
  }
  if (!(options.overlap >= 0 && options.overlap <= 0.5)) {
    throw UsageError("frequency points: overlap must be in [0, 0.5], got " +
                     ShortNumber(options.overlap));
  }
  if (options.block != 0 && options.block < kMinFrequencyPointBlock) {
    throw UsageError("frequency points: block length must be 0 (automatic) or >= " +
                     std::to_string(kMinFrequencyPointBlock) + ", got " +
                     std::to_string(options.block));
  }
  if (frequencies_hz.empty()) throw UsageError("frequency points: no frequencies given");
  for (double f : frequencies_hz) {
    if (!(f > 0 && f < fs / 2)) {
      throw UsageError("frequency points: " + ShortNumber(f) +
                       " Hz is outside (0, fs/2 = " + ShortNumber(fs / 2) + " Hz)");
    }
  }
  const Eigen::Index n = y.rows(), q = y.cols(), m = u.cols();
  if (u.rows() != n) {
    throw InputError("frequency points: y has " + std::to_string(n) + " samples, u " +
                     std::to_string(u.rows()));
  }
  if (m == 0 || q == 0) {
    throw InputError("frequency points: the record needs inputs and outputs (m = " +
                     std::to_string(m) + ", q = " + std::to_string(q) + ")");
  }
  if (!y.allFinite() || !u.allFinite()) {
    throw InputError("frequency points: the record has non-finite samples");
  }
  const Eigen::Index unknowns = m + 1;
  Eigen::Index block = options.block;
  if (block == 0) {
    const Eigen::Index target = std::max<Eigen::Index>(32, 8 * unknowns);
    block = 2 * n / (target + 1);
  }
  const Eigen::Index hop =
      std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::llround(static_cast<double>(block) *
                                                                       (1.0 - options.overlap))));
  const Eigen::Index blocks =
      block >= kMinFrequencyPointBlock && n >= block ? (n - block) / hop + 1 : 0;
  if (blocks < unknowns + 2) {
    throw InputError("frequency points: " + std::to_string(n) + " samples give " +
                     std::to_string(blocks) + " blocks of " + std::to_string(block) +
                     ", fewer than m + 3 = " + std::to_string(unknowns + 2) +
                     " (a longer record or a shorter block)");
  }
  const Eigen::VectorXd w = MakeWindow(WindowKind::kHann, block);
  const double scale = 2.0 / w.sum();
  double rho = 0.0;
  if (hop < block) {
    rho = w.head(block - hop).dot(w.tail(block - hop)) / w.squaredNorm();
  }

  FrequencyPointEstimate out;
  out.block_length = block;
  out.blocks = blocks;
  out.overlap_correlation = rho;
  out.fs = fs;
  Eigen::MatrixXcd X(blocks, unknowns), Y(blocks, q);
  Eigen::VectorXcd base(block);
  for (double f : frequencies_hz) {
    const double omega = 2 * M_PI * f / fs;
    for (Eigen::Index k = 0; k < block; ++k) {
      base(k) = scale * w(k) * std::polar(1.0, -omega * static_cast<double>(k));
    }
    for (Eigen::Index b = 0; b < blocks; ++b) {
      const Eigen::Index k0 = b * hop;
      // omega k0 reduced mod 2 pi first: k0 may be large.
      const std::complex<double> start =
          std::polar(1.0, -std::fmod(omega * static_cast<double>(k0), 2 * M_PI));
      X.row(b).head(m) =
          start * (base.transpose() * u.middleRows(k0, block).cast<std::complex<double>>());
      X(b, m) = 1.0;
      Y.row(b) = start * (base.transpose() * y.middleRows(k0, block).cast<std::complex<double>>());
    }
    const Eigen::MatrixXcd gram = X.adjoint() * X;
    const Eigen::VectorXd d = gram.diagonal().real().cwiseMax(0.0).cwiseSqrt();
    if ((d.array() <= 0).any()) {
      throw NumericalError("frequency points: an input has no power at " + ShortNumber(f) +
                           " Hz; excite every input there");
    }
    const Eigen::MatrixXcd unit =
        d.cwiseInverse().asDiagonal() * gram * d.cwiseInverse().asDiagonal();
    const Eigen::LLT<Eigen::MatrixXcd> llt(unit);
    if (llt.info() != Eigen::Success || llt.rcond() < kFrequencyPointMinRcond) {
      throw NumericalError("frequency points: the inputs' phasors at " + ShortNumber(f) +
                           " Hz are (nearly) collinear over the blocks (a periodic excitation, "
                           "or inputs that move together); use white noise, PRBS or a chirp");
    }
    // (X^H X)^-1 = D^-1 unit^-1 D^-1.
    const Eigen::MatrixXcd inv = d.cwiseInverse().asDiagonal() *
                                 llt.solve(Eigen::MatrixXcd::Identity(unknowns, unknowns)) *
                                 d.cwiseInverse().asDiagonal();
    const Eigen::MatrixXcd theta = inv * (X.adjoint() * Y);  // (m + 1) x q
    const Eigen::MatrixXcd residual = Y - X * theta;
    const double dof = static_cast<double>(blocks - unknowns);
    Eigen::MatrixXd se(q, m);
    for (Eigen::Index r = 0; r < q; ++r) {
      const double s2 = residual.col(r).squaredNorm() / dof;
      for (Eigen::Index j = 0; j < m; ++j) {
        se(r, j) = std::sqrt((1 + 2 * rho * rho) * s2 * std::max(0.0, inv(j, j).real()));
      }
    }
    out.frequency_hz.push_back(f);
    out.response.push_back(theta.topRows(m).transpose());
    out.disturbance.push_back(theta.row(m).transpose());
    out.standard_error.push_back(std::move(se));
  }
  return out;
}

}  // namespace vibiso
