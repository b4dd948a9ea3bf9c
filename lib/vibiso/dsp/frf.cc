#include "vibiso/dsp/frf.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using Eigen::Index;

void CheckFiniteFrf(const Eigen::Ref<const Eigen::MatrixXd>& x, const char* name) {
  if (const auto e = FirstNonFinite(x)) {
    throw InputError(std::string("EstimateFrf: ") + name + " column " + std::to_string(e->col) +
                     " has a non-finite value at sample " + std::to_string(e->row));
  }
}

}  // namespace

FrfEstimate EstimateFrf(const Eigen::Ref<const Eigen::MatrixXd>& y,
                        const Eigen::Ref<const Eigen::MatrixXd>& u, double fs,
                        const WelchOptions& options) {
  const Index m = u.cols();
  const Index q = y.cols();
  if (m == 0) throw InputError("EstimateFrf: needs at least one input channel (u has 0 columns)");
  if (q == 0) throw InputError("EstimateFrf: needs at least one output channel (y has 0 columns)");
  if (y.rows() != u.rows()) {
    throw InputError("EstimateFrf: y has " + std::to_string(y.rows()) + " samples but u has " +
                     std::to_string(u.rows()));
  }
  const Index K = options.SegmentsFor(u.rows());
  if (K < m) {
    // S_uu is a sum of K rank-1 terms, so it is singular at every frequency.
    throw InputError("EstimateFrf: " + std::to_string(K) + " Welch segment(s) for " +
                     std::to_string(m) + " inputs; S_uu needs at least as many segments as " +
                     "inputs (use a shorter segment_length or a longer record)");
  }
  CheckFiniteFrf(u, "u");
  CheckFiniteFrf(y, "y");

  const CrossSpectra s = WelchCrossSpectra(u, y, fs, options, "u", "y");
  const Index F = s.frequency_hz.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // An input counts as unexcited at f when its auto-spectrum there is below this fraction of its
  // strongest bin above 0 Hz: rounding-level power (e.g. the 0 Hz bin of mean-removed
  // rectangular segments, ~1e-30 relative) says nothing about H, while real but weak excitation,
  // up to 120 dB below the strongest bin, stays above it. 0 Hz is left out of the reference so
  // that a large offset with remove_mean = false does not mask a small excitation.
  constexpr double kUnexcited = 1e-12;
  // Below this rcond of the input coherence matrix the inputs are treated as fully correlated.
  constexpr double kMinRcond = 1e-12;

  Eigen::VectorXd peak = Eigen::VectorXd::Zero(m);
  for (Index j = 1; j < F; ++j) {
    for (Index a = 0; a < m; ++a) peak(a) = std::max(peak(a), s.matrix[j](a, a).real());
  }

  FrfEstimate est;
  est.frequency_hz = s.frequency_hz;
  est.segment_length = s.segment_length;
  est.segments = s.segments;
  est.fs = s.fs;
  est.response.assign(static_cast<std::size_t>(F), Eigen::MatrixXcd(q, m));
  est.coherence.resize(F, q);
  est.input_rcond.resize(F);

  Eigen::LLT<Eigen::MatrixXcd> llt(m);
  Eigen::MatrixXcd C(m, m), Ht(m, q);
  Eigen::VectorXd d(m);
  for (Index j = 0; j < F; ++j) {
    const Eigen::MatrixXcd& S = s.matrix[static_cast<std::size_t>(j)];
    bool singular = false;
    for (Index a = 0; a < m; ++a) {
      const double saa = S(a, a).real();
      if (!(saa > kUnexcited * peak(a))) singular = true;
      d(a) = singular ? 0.0 : 1.0 / std::sqrt(saa);
    }
    double rcond = 0.0;
    if (!singular) {
      // Equilibrate to the input coherence matrix C = D S_uu D (unit diagonal) so that rcond
      // measures how correlated the inputs are, not their units.
      C = d.asDiagonal() * S.topLeftCorner(m, m) * d.asDiagonal();
      llt.compute(C);
      if (llt.info() == Eigen::Success) rcond = llt.rcond();
      if (!(rcond >= kMinRcond)) singular = true;
    }
    Eigen::MatrixXcd& H = est.response[static_cast<std::size_t>(j)];
    if (singular) {
      est.input_rcond(j) = 0.0;
      H.setConstant(std::complex<double>(nan, nan));
      est.coherence.row(j).setConstant(nan);
      continue;
    }
    est.input_rcond(j) = rcond;
    // H^T = S_uu^-1 S_uy = D C^-1 D S_uy.
    Ht = d.asDiagonal() * S.topRightCorner(m, q);
    llt.solveInPlace(Ht);
    Ht = d.asDiagonal() * Ht;
    H = Ht.transpose();
    for (Index i = 0; i < q; ++i) {
      const double syy = S(m + i, m + i).real();
      // S_uy(:, i)^H S_uu^-1 S_uy(:, i): the output power the inputs explain. The Welch matrix
      // is positive semidefinite, so this never exceeds S_yy (Schur complement) but by rounding.
      const double explained = S.block(0, m + i, m, 1).col(0).dot(Ht.col(i)).real();
      double g2 = syy > 0.0 ? explained / syy : nan;
      if (g2 > 1.0) g2 = 1.0;
      if (g2 < 0.0) g2 = 0.0;
      est.coherence(j, i) = g2;
    }
  }
  return est;
}

}  // namespace vibiso
