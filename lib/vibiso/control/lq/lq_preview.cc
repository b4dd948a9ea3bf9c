#include "vibiso/control/lq/lq_preview.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr int kMaxDerivatives = 64;
// Below this reciprocal condition the eigenvector basis of the stable subspace is taken as
// degenerate: a defective (Jordan) eigenvalue gives ~sqrt(eps) = 1e-8 and P only to ~1e-8,
// while a pair split by 1e-6 relative still gives 5e-4 and P to 1e-13.
constexpr double kEigenbasisMinRcond = 1e-6;
// The imaginary part of P from complex eigenvectors is rounding when below this (relative).
constexpr double kEigenPImagTol = 1e-8;
// A complex frequency is taken as a pole of the transfer when (sI - M) is this close to singular.
constexpr double kPoleRcond = 1e-15;

// Shapes A n x n, B n x m, Q n x n, R m x m; every entry finite. `what` prefixes the message.
void CheckShapes(const std::string& what, const char* a_name, const char* b_name,
                 const char* q_name, const char* r_name, const Eigen::Ref<const Eigen::MatrixXd>& A,
                 const Eigen::Ref<const Eigen::MatrixXd>& B,
                 const Eigen::Ref<const Eigen::MatrixXd>& Q,
                 const Eigen::Ref<const Eigen::MatrixXd>& R) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) {
    throw UsageError(what + ": " + a_name + " must be square and non-empty, got " +
                     CompactShapeText(A));
  }
  if (B.rows() != n || B.cols() == 0) {
    throw UsageError(what + ": " + b_name + " must be " + std::to_string(n) +
                     " x m (m >= 1), got " + CompactShapeText(B));
  }
  const Eigen::Index m = B.cols();
  if (Q.rows() != n || Q.cols() != n) {
    throw UsageError(what + ": " + q_name + " must be " + std::to_string(n) + "x" +
                     std::to_string(n) + ", got " + CompactShapeText(Q));
  }
  if (R.rows() != m || R.cols() != m) {
    throw UsageError(what + ": " + r_name + " must be " + std::to_string(m) + "x" +
                     std::to_string(m) + ", got " + CompactShapeText(R));
  }
  const std::pair<const char*, const Eigen::Ref<const Eigen::MatrixXd>*> all[] = {
      {a_name, &A}, {b_name, &B}, {q_name, &Q}, {r_name, &R}};
  for (const auto& [name, M] : all) {
    if (!M->allFinite()) throw UsageError(what + ": " + name + " has a non-finite entry");
  }
}

void CheckOptions(const std::string& what, const LqPreviewOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(what + ": " + why);
}

// W3^-1 B' (m x n) by Cholesky; UsageError unless W3 is symmetric positive definite.
Eigen::MatrixXd SolveSpd(const std::string& what, const char* name,
                         const Eigen::Ref<const Eigen::MatrixXd>& W,
                         const Eigen::Ref<const Eigen::MatrixXd>& rhs) {
  const double scale = std::max(W.norm(), std::numeric_limits<double>::min());
  if ((W - W.transpose()).norm() > 1e-12 * scale) {
    throw UsageError(what + ": " + name + " must be symmetric");
  }
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (W + W.transpose()));
  if (llt.info() != Eigen::Success) {
    throw UsageError(what + ": " + name + " must be positive definite");
  }
  return llt.solve(rhs);
}

// (s I - M)^-1 rhs, NumericalError at a pole.
Eigen::MatrixXcd ResolventSolve(const Eigen::MatrixXd& M, std::complex<double> s,
                                const Eigen::MatrixXcd& rhs, const char* which) {
  Eigen::MatrixXcd shifted = -M.cast<std::complex<double>>();
  shifted.diagonal().array() += s;
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(shifted);
  if (!(lu.rcond() > kPoleRcond)) {
    throw NumericalError(std::string("lq-preview: s = (") + std::to_string(s.real()) + ", " +
                         std::to_string(s.imag()) + ") is a pole of the " + which +
                         " transfer (sI - A singular)");
  }
  return lu.solve(rhs);
}

// I + B sum_r Kf_r s^r (n x n).
Eigen::MatrixXcd FeedforwardInput(const LqPreviewDesign& design, std::complex<double> s) {
  const Eigen::Index n = design.A.rows();
  Eigen::MatrixXcd sum = Eigen::MatrixXcd::Zero(design.B.cols(), n);
  std::complex<double> power = 1.0;
  for (const Eigen::MatrixXd& kf : design.feedforward) {
    sum += power * kf.cast<std::complex<double>>();
    power *= s;
  }
  Eigen::MatrixXcd input = design.B.cast<std::complex<double>>() * sum;
  input.diagonal().array() += 1.0;
  return input;
}

LqPreviewDesign CommonDesign(const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& B,
                             const Eigen::Ref<const Eigen::MatrixXd>& W1,
                             const Eigen::Ref<const Eigen::MatrixXd>& W3, RiccatiResult lqr) {
  if (!lqr.X.allFinite() || !lqr.K.allFinite()) {
    throw NumericalError(
        "lq-preview: the Riccati solution is not finite: (A, B) not stabilisable "
        "or the weights not detectable");
  }
  LqPreviewDesign d;
  d.A = A;
  d.B = B;
  d.W1 = W1;
  d.W3 = W3;
  d.lqr = std::move(lqr);
  d.closed_loop = d.A - d.B * d.lqr.K;
  return d;
}

// The preview gains need Abar stable (the anticausal g integral / the fixed point of g_k).
void CheckStable(const LqPreviewDesign& d) {
  const Eigen::VectorXcd poles =
      Eigen::EigenSolver<Eigen::MatrixXd>(d.closed_loop, false).eigenvalues();
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const bool stable = d.discrete ? std::abs(poles(i)) < 1.0 : poles(i).real() < 0.0;
    if (!stable) {
      throw NumericalError(std::string("lq-preview: the LQR closed loop is not stable (pole ") +
                           std::to_string(poles(i).real()) + (poles(i).imag() < 0 ? " - " : " + ") +
                           std::to_string(std::abs(poles(i).imag())) +
                           "i): (A, B) not stabilisable or the weights not detectable");
    }
  }
}

// No eigenvector cross-check (a discrete design, or the eigenvector method failed): an empty
// eigenvector_P and a NaN difference, as LqPreviewDesign documents.
void SetNoEigenvectorCheck(LqPreviewDesign* d) {
  d->eigenvector_P.resize(0, 0);
  d->eigenvector_relative_difference = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

bool LqPreviewOptions::IsValid(std::string* why) const {
  if (derivatives < 0 || derivatives > kMaxDerivatives) {
    if (why) {
      *why = "derivatives: expected 0 <= R <= " + std::to_string(kMaxDerivatives) + ", got " +
             std::to_string(derivatives);
    }
    return false;
  }
  std::string sub;
  if (!riccati.IsValid(&sub)) {
    if (why) *why = "riccati." + sub;
    return false;
  }
  return true;
}

LqPreviewDesign DesignLqPreview(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B,
                                const Eigen::Ref<const Eigen::MatrixXd>& W1,
                                const Eigen::Ref<const Eigen::MatrixXd>& W3,
                                const LqPreviewOptions& options) {
  const std::string what = "lq-preview";
  CheckOptions(what, options);
  CheckShapes(what, "A", "B", "W1", "W3", A, B, W1, W3);
  const Eigen::MatrixXd gain_input = SolveSpd(what, "W3", W3, B.transpose());  // W3^-1 B'

  LqPreviewDesign d =
      CommonDesign(A, B, W1, W3, SolveCare(A, B, W1, W3, Eigen::MatrixXd(), options.riccati));
  CheckStable(d);
  const Eigen::MatrixXd& P = d.lqr.X;

  // Kf_r = -W3^-1 B' M^(r+1) P with M = (-Abar')^-1; Abar is stable, so -Abar' is invertible.
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(-d.closed_loop.transpose());
  Eigen::MatrixXd power_times_p = lu.solve(P);  // M P
  for (int r = 0; r <= options.derivatives; ++r) {
    if (r > 0) power_times_p = lu.solve(power_times_p);
    d.feedforward.push_back(-gain_input * power_times_p);
    if (!d.feedforward.back().allFinite()) {
      throw NumericalError("lq-preview: the feedforward gain on f^(" + std::to_string(r) +
                           ") overflows (closed-loop poles too slow for derivatives = " +
                           std::to_string(options.derivatives) + ")");
    }
  }

  try {
    d.eigenvector_P = RiccatiByEigenvectors(A, B, W1, W3);
    d.eigenvector_relative_difference =
        (d.eigenvector_P - P).norm() / std::max(P.norm(), std::numeric_limits<double>::min());
  } catch (const Error&) {
    // The paper's method needs distinct eigenvalues; the design does not depend on it.
    SetNoEigenvectorCheck(&d);
  }
  return d;
}

LqPreviewDesign DesignDiscreteLqPreview(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Bd,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                        const Eigen::Ref<const Eigen::MatrixXd>& R, double dt,
                                        const LqPreviewOptions& options) {
  const std::string what = "lq-preview (discrete)";
  CheckOptions(what, options);
  if (options.derivatives != 0) {
    throw UsageError(what + ": derivatives must be 0 for a discrete design (got " +
                     std::to_string(options.derivatives) + ")");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw UsageError(what + ": dt must be a positive finite number of seconds, got " +
                     std::to_string(dt));
  }
  CheckShapes(what, "Ad", "Bd", "Q", "R", Ad, Bd, Q, R);
  SolveSpd(what, "R", R, Eigen::MatrixXd::Identity(R.rows(), R.rows()));

  LqPreviewDesign d =
      CommonDesign(Ad, Bd, Q, R, SolveDare(Ad, Bd, Q, R, Eigen::MatrixXd(), options.riccati));
  d.discrete = true;
  d.dt = dt;
  CheckStable(d);
  const Eigen::MatrixXd& P = d.lqr.X;
  const Eigen::Index n = Ad.rows();

  // Kf_0 = -(R + B'PB)^-1 B' (I - Abar')^-1 P; Abar is Schur stable, so I - Abar' is invertible.
  const Eigen::MatrixXd i_minus = Eigen::MatrixXd::Identity(n, n) - d.closed_loop.transpose();
  const Eigen::MatrixXd g = i_minus.partialPivLu().solve(P);
  const Eigen::MatrixXd gram = R + Bd.transpose() * P * Bd;
  d.feedforward.push_back(-SolveSpd(what, "R + B'PB", gram, Bd.transpose() * g));

  SetNoEigenvectorCheck(&d);
  return d;
}

HamiltonianEigenbasis ComputeHamiltonianEigenbasis(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& W1,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& W3) {
  const std::string what = "lq-preview eigenvectors";
  CheckShapes(what, "A", "B", "W1", "W3", A, B, W1, W3);
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd gain_input = SolveSpd(what, "W3", W3, B.transpose());

  // Eq. (17b), with the paper's costate sign (u = W3^-1 B' lambda, lambda = -P x for f = 0).
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, B * gain_input, W1, -A.transpose();
  Eigen::EigenSolver<Eigen::MatrixXd> es(H, true);
  if (es.info() != Eigen::Success) {
    throw NumericalError(what + ": the Hamiltonian eigenvalue iteration did not converge");
  }
  const Eigen::VectorXcd lambda = es.eigenvalues();
  const Eigen::MatrixXcd vectors = es.eigenvectors();

  const double scale = std::max(H.norm(), std::numeric_limits<double>::min());
  std::vector<Eigen::Index> stable, unstable;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const double re = lambda(i).real();
    if (std::abs(re) <= 1e-13 * scale) {
      throw NumericalError(what +
                           ": the Hamiltonian has an eigenvalue on the imaginary axis "
                           "(not stabilisable/detectable)");
    }
    (re < 0 ? stable : unstable).push_back(i);
  }
  if (static_cast<Eigen::Index>(stable.size()) != n) {
    throw NumericalError(what +
                         ": the Hamiltonian's eigenvalues do not split n / n about the "
                         "imaginary axis");
  }
  std::sort(stable.begin(), stable.end(), [&](Eigen::Index a, Eigen::Index b) {
    if (lambda(a).real() != lambda(b).real()) return lambda(a).real() < lambda(b).real();
    return lambda(a).imag() < lambda(b).imag();
  });
  // Pair each stable mu with the unused eigenvalue nearest -mu (eq. 21: diag(Lambda, -Lambda)).
  std::vector<bool> used(unstable.size(), false);
  std::vector<Eigen::Index> paired;
  for (Eigen::Index s : stable) {
    std::size_t best = unstable.size();
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < unstable.size(); ++j) {
      if (used[j]) continue;
      const double distance = std::abs(lambda(unstable[j]) + lambda(s));
      if (distance < best_distance) {
        best_distance = distance;
        best = j;
      }
    }
    used[best] = true;
    paired.push_back(unstable[best]);
  }

  HamiltonianEigenbasis basis;
  basis.eigenvalues.resize(2 * n);
  basis.X.resize(2 * n, 2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    basis.eigenvalues(i) = lambda(stable[i]);
    basis.eigenvalues(n + i) = lambda(paired[i]);
    basis.X.col(i) = vectors.col(stable[i]).normalized();
    basis.X.col(n + i) = vectors.col(paired[i]).normalized();
  }
  return basis;
}

Eigen::MatrixXd RiccatiByEigenvectors(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                                      const Eigen::Ref<const Eigen::MatrixXd>& W1,
                                      const Eigen::Ref<const Eigen::MatrixXd>& W3) {
  const HamiltonianEigenbasis basis = ComputeHamiltonianEigenbasis(A, B, W1, W3);
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd stable = basis.X.leftCols(n);  // [X11; X21]
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd_stable(stable);
  const Eigen::MatrixXcd X11 = stable.topRows(n);
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd_x11(X11);
  const auto rcond = [](const Eigen::JacobiSVD<Eigen::MatrixXcd>& svd) {
    const Eigen::VectorXd& s = svd.singularValues();
    return s(0) > 0 ? s(s.size() - 1) / s(0) : 0.0;
  };
  if (!(rcond(svd_stable) > kEigenbasisMinRcond)) {
    throw NumericalError(
        "lq-preview eigenvectors: the stable eigenvectors are (nearly) dependent: repeated "
        "eigenvalues");
  }
  if (!(rcond(svd_x11) > kEigenbasisMinRcond)) {
    throw NumericalError("lq-preview eigenvectors: X11 is numerically singular");
  }
  // P = -X21 X11^-1 (eq. 32), as P' = -X11^-T X21'.
  const Eigen::MatrixXcd Pc =
      -X11.transpose().fullPivLu().solve(stable.bottomRows(n).transpose()).transpose();
  const double norm = Pc.norm();
  if (!(Pc.imag().norm() <= kEigenPImagTol * std::max(norm, std::numeric_limits<double>::min()))) {
    throw NumericalError(
        "lq-preview eigenvectors: P = -X21 X11^-1 is not real (relative "
        "imaginary part " +
        std::to_string(Pc.imag().norm() / norm) + ")");
  }
  return Pc.real();
}

Eigen::MatrixXcd ClosedLoopTransfer(const LqPreviewDesign& design, std::complex<double> s,
                                    bool with_feedforward) {
  const Eigen::Index n = design.closed_loop.rows();
  if (!with_feedforward) {
    return ResolventSolve(design.closed_loop, s, Eigen::MatrixXcd::Identity(n, n), "closed-loop");
  }
  return ResolventSolve(design.closed_loop, s, FeedforwardInput(design, s), "closed-loop");
}

TransmissibilityCurve ComputeTransmissibility(const LqPreviewDesign& design,
                                              const Eigen::Ref<const Eigen::VectorXd>& E,
                                              const Eigen::Vector3d& wall_polynomial,
                                              const Eigen::Ref<const Eigen::RowVectorXd>& row,
                                              double wall, double f_lo_hz, double f_hi_hz,
                                              int points) {
  const std::string what = "lq-preview transmissibility";
  const Eigen::Index n = design.closed_loop.rows();
  if (E.size() != n) {
    throw UsageError(what + ": E must have " + std::to_string(n) + " entries, got " +
                     std::to_string(E.size()));
  }
  if (row.size() != n) {
    throw UsageError(what + ": row must have " + std::to_string(n) + " entries, got " +
                     std::to_string(row.size()));
  }
  if (!E.allFinite() || !row.allFinite() || !wall_polynomial.allFinite() || !std::isfinite(wall)) {
    throw UsageError(what + ": E, row, the wall polynomial and wall must be finite");
  }
  if (!(f_lo_hz > 0) || !(f_hi_hz > f_lo_hz) || !std::isfinite(f_hi_hz)) {
    throw UsageError(what + ": frequencies: expected 0 < f_lo < f_hi Hz, got " +
                     std::to_string(f_lo_hz) + " .. " + std::to_string(f_hi_hz));
  }
  if (design.discrete && f_hi_hz > 0.5 / design.dt * (1 + 1e-12)) {
    throw UsageError(what + ": f_hi " + std::to_string(f_hi_hz) + " Hz is above the Nyquist " +
                     "frequency " + std::to_string(0.5 / design.dt) + " Hz of the discrete design");
  }
  if (points < 2) {
    throw UsageError(what + ": points must be >= 2, got " + std::to_string(points));
  }

  TransmissibilityCurve curve;
  curve.frequency_hz.resize(points);
  curve.open_loop.resize(points);
  curve.lqr.resize(points);
  curve.lqr_ff.resize(points);
  const Eigen::VectorXcd e = E.cast<std::complex<double>>();
  const Eigen::RowVectorXcd r = row.cast<std::complex<double>>();
  const double log_lo = std::log(f_lo_hz), log_hi = std::log(f_hi_hz);
  for (int i = 0; i < points; ++i) {
    const double f =
        (i == points - 1) ? f_hi_hz : std::exp(log_lo + (log_hi - log_lo) * i / (points - 1));
    curve.frequency_hz(i) = f;
    const std::complex<double> s(0.0, 2 * M_PI * f);
    const std::complex<double> x = design.discrete ? std::exp(s * design.dt) : s;
    const std::complex<double> w =
        wall_polynomial(0) + s * (wall_polynomial(1) + s * wall_polynomial(2));
    const auto magnitude = [&](const Eigen::MatrixXcd& response) {
      return std::abs((r * response)(0, 0) * w + wall);
    };
    curve.open_loop(i) = magnitude(ResolventSolve(design.A, x, e, "open-loop"));
    curve.lqr(i) = magnitude(ResolventSolve(design.closed_loop, x, e, "closed-loop"));
    curve.lqr_ff(i) = magnitude(
        ResolventSolve(design.closed_loop, x, FeedforwardInput(design, x) * e, "closed-loop"));
  }
  return curve;
}

double DcGainReduction(const LqPreviewDesign& design, const Eigen::Ref<const Eigen::VectorXd>& e,
                       const Eigen::Ref<const Eigen::RowVectorXd>& row) {
  const Eigen::Index n = design.closed_loop.rows();
  if (e.size() != n || row.size() != n) {
    throw UsageError("lq-preview DC gain: e and row must have " + std::to_string(n) +
                     " entries, got " + std::to_string(e.size()) + " and " +
                     std::to_string(row.size()));
  }
  const std::complex<double> dc = design.discrete ? 1.0 : 0.0;
  const Eigen::MatrixXcd t_lqr = ClosedLoopTransfer(design, dc, false);
  const Eigen::MatrixXcd t_ff = ClosedLoopTransfer(design, dc, true);
  const Eigen::VectorXcd ec = e.cast<std::complex<double>>();
  const Eigen::RowVectorXcd rc = row.cast<std::complex<double>>();
  const double lqr = (rc * t_lqr * ec)(0, 0).real();
  const double ff = (rc * t_ff * ec)(0, 0).real();
  const double scale = row.norm() * t_lqr.norm() * e.norm();
  if (!(std::abs(lqr) > 1e-14 * scale)) return std::numeric_limits<double>::quiet_NaN();
  return ff / lqr;
}

}  // namespace vibiso
