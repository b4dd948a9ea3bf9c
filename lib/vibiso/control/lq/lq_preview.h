// LQR feedback with optimal preview (feedforward) of a known disturbance: Hampton, Knospe,
// Grodsinsky, Allaire & Lewis, "Microgravity Vibration Isolation: Optimal Preview and Feedback
// Control", NASA TM-105673, 1992, eqs. (16)-(52). docs/algorithms.md, "LQR + optimal preview".
//
// Continuous problem (eqs. 12-14): x' = A x + B u + f(t), f known in advance and dwindling
// (f -> 0), minimise J = 1/2 int_0^inf (x' W1 x + u' W3 u) dt. With P the stabilising CARE
// solution (eq. 33) and Abar = A - B W3^-1 B' P (eq. 40) the optimal control is
//   u = -W3^-1 B' (P x + g),   g(t) = int_t^inf e^{Abar' (tau - t)} P f(tau) dtau,
// and expanding f(tau) in its Taylor series about t gives the series of eq. (35):
//   u = -K x + sum_{r >= 0} Kf_r f^(r)(t),   K = W3^-1 B' P,
//   Kf_r = -W3^-1 B' (-Abar')^-(r+1) P        (r = 0: Kf_0 = W3^-1 B' Abar^-T P, eq. 41).
// The series converges for f = e^{sigma t} f0 when |sigma| < min |eig(Abar)|, to the exact
// -W3^-1 B' (-(Abar' + sigma I))^-1 P f0.
// Closed loop with the terms up to R (eq. 45): X(s) = (sI - Abar)^-1 (I + B sum_r Kf_r s^r) F(s).
//
// Discrete problem (digital implementation at a sample time dt): x(k+1) = A x + B u + f_k,
// J = sum_k (x' Q x + u' R u). With P the DARE solution, K = (R + B'PB)^-1 B'PA, Abar = A - B K,
// the optimal control is u_k = -K x_k - (R + B'PB)^-1 B' (P f_k + g_{k+1}) with
// g_k = Abar' (P f_k + g_{k+1}); for a constant f_k the proportional preview gain is
//   Kf_0 = -(R + B'PB)^-1 B' (I - Abar')^-1 P,
// applied to the per-sample forcing f_k (state units per sample; f_k = Bwd w_k for the ZOH
// model of x' = A x + B u + Bw w). With Q = W1 dt, R = W3 dt it tends to the continuous Kf_0
// times f_k / dt as dt -> 0.
//
// Units: whatever A, B carry (state unit, input unit, s); gains are input unit per state unit.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "vibiso/control/lq/riccati.h"

namespace vibiso {

struct LqPreviewOptions {
  // R, the number of disturbance derivatives fed forward (eq. 35): terms on f, f', ..., f^(R).
  // 0 <= R <= 64 for continuous designs; discrete designs: 0 only.
  int derivatives = 0;
  RiccatiOptions riccati;
  bool IsValid(std::string* why) const;  // messages name the option ("derivatives", "riccati.")
};

struct LqPreviewDesign {
  bool discrete = false;
  double dt = 0.0;                           // s, discrete designs (0 for continuous)
  Eigen::MatrixXd A, B, W1, W3;              // as given (discrete: Ad, Bd, Q, R)
  RiccatiResult lqr;                         // P = lqr.X, K = lqr.K, closed-loop poles, residual
  Eigen::MatrixXd closed_loop;               // Abar = A - B K, eq. 40
  std::vector<Eigen::MatrixXd> feedforward;  // Kf_r, m x n each, r = 0..R
  // Cross-check of the paper's eigenvector method (eqs. 21-32, 42): P from the eigenvectors of
  // the Hamiltonian, and its relative difference ||P_eig - P||_F / ||P||_F from lqr.X
  // (continuous designs only; empty and NaN for discrete designs, or when the eigenvector
  // method fails: ill-conditioned eigenvector matrix, repeated eigenvalues).
  Eigen::MatrixXd eigenvector_P;
  double eigenvector_relative_difference = 0.0;
};

// Continuous design: A n x n, B n x m, W1 n x n symmetric positive semidefinite, W3 m x m
// symmetric positive definite. UsageError for shapes that disagree, non-finite entries or bad
// options (naming the matrix or option); NumericalError from the CARE (not stabilisable, ...).
LqPreviewDesign DesignLqPreview(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B,
                                const Eigen::Ref<const Eigen::MatrixXd>& W1,
                                const Eigen::Ref<const Eigen::MatrixXd>& W3,
                                const LqPreviewOptions& options = {});

// Discrete design with sample time dt > 0 s (Ad, Bd the sampled model, Q, R the per-sample
// weights). options.derivatives must be 0 (UsageError naming "derivatives" otherwise).
LqPreviewDesign DesignDiscreteLqPreview(const Eigen::Ref<const Eigen::MatrixXd>& Ad,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Bd,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                        const Eigen::Ref<const Eigen::MatrixXd>& R, double dt,
                                        const LqPreviewOptions& options = {});

// The eigen-decomposition of the paper's Hamiltonian (eq. 17b, costate lambda = -(P x + g)):
//   Ahat = [A, B W3^-1 B'; W1, -A'],   X^-1 Ahat X = diag(Lambda, -Lambda)   (eq. 21)
// columns 0..n-1 the eigenvectors of the n stable eigenvalues (Lambda, in increasing real part),
// column n + i that of -Lambda_i (the Hamiltonian's eigenvalues come in pairs mu, -mu). Each
// column has unit 2-norm. NumericalError when the eigenvalues do not split n / n about the
// imaginary axis.
struct HamiltonianEigenbasis {
  Eigen::VectorXcd eigenvalues;  // 2n: Lambda then -Lambda (as computed)
  Eigen::MatrixXcd X;            // 2n x 2n eigenvectors, partitioned X11 X12; X21 X22 (n x n)
};
HamiltonianEigenbasis ComputeHamiltonianEigenbasis(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& W1,
                                                   const Eigen::Ref<const Eigen::MatrixXd>& W3);

// Eqs. 21-32: P = -X21 X11^-1 from the stable eigenvectors (real part; NumericalError if the
// imaginary part does not vanish to 1e-8 relative, or X11 is numerically singular: repeated
// eigenvalues / defective Hamiltonian). Kept as the paper's method and a cross-check; the
// Schur solver (riccati.h) is the one used.
Eigen::MatrixXd RiccatiByEigenvectors(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                                      const Eigen::Ref<const Eigen::MatrixXd>& W1,
                                      const Eigen::Ref<const Eigen::MatrixXd>& W3);

// The n x n closed-loop transfer matrix from f to x at the complex frequency s (continuous:
// s-plane, rad/s; discrete: z), eq. (45):
//   with_feedforward:  (sI - Abar)^-1 (I + B sum_r Kf_r s^r)   (discrete: (zI - Abar)^-1 (I + B
//   Kf_0)) without:           (sI - Abar)^-1
// NumericalError if s is a closed-loop pole.
Eigen::MatrixXcd ClosedLoopTransfer(const LqPreviewDesign& design, std::complex<double> s,
                                    bool with_feedforward);

// Transmissibility from the wall position D to an experiment output, through the model's
// disturbance path f = E w, w(s) = (c0 + c1 s + c2 s^2) D(s), output = row x + wall * D:
//   T(s) = row X(s) E (c0 + c1 s + c2 s^2) + wall,   s = i 2 pi f
// with X(s) the open loop (sI - A)^-1, LQR alone and LQR + preview (ClosedLoopTransfer).
// Discrete designs: X at z = e^{i 2 pi f dt}, E the sampled disturbance input (Bwd), and w's
// polynomial still evaluated at s = i 2 pi f (w held over each sample).
struct TransmissibilityCurve {
  Eigen::VectorXd frequency_hz, open_loop, lqr, lqr_ff;  // magnitudes |T| (output unit / D unit)
};
// E n x 1, row 1 x n; 0 < f_lo_hz < f_hi_hz (discrete: f_hi_hz <= 1 / (2 dt)), points >= 2,
// log-spaced. UsageError naming the argument otherwise.
TransmissibilityCurve ComputeTransmissibility(const LqPreviewDesign& design,
                                              const Eigen::Ref<const Eigen::VectorXd>& E,
                                              const Eigen::Vector3d& wall_polynomial,
                                              const Eigen::Ref<const Eigen::RowVectorXd>& row,
                                              double wall, double f_lo_hz, double f_hi_hz,
                                              int points);

// The factor by which the DC closed-loop gain falls when the proportional feedforward term is
// added to LQR feedback (Table I): (row T_ff(0) e) / (row T_lqr(0) e) for disturbance direction
// e (n), output row (1 x n); T at s = 0 (discrete z = 1), with Kf_0 only. NaN when the LQR DC
// gain row T_lqr(0) e is zero.
double DcGainReduction(const LqPreviewDesign& design, const Eigen::Ref<const Eigen::VectorXd>& e,
                       const Eigen::Ref<const Eigen::RowVectorXd>& row);

}  // namespace vibiso
