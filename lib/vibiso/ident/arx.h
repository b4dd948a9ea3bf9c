// MIMO ARX model and its least-squares fit (Agrawal & Chen 2004, sec. 3.2, eqs. 9-10).
//
//   y(k) = sum_{i=1..p} alpha_i y(k-i) + sum_{i=1..p} beta_i u(k-i) + e(k)          (9)
//
// y: q >= 1 outputs, u: m >= 0 inputs, alpha_i q x q, beta_i q x m. m = 0 is the output-only
// autoregressive (AR) model y(k) = sum alpha_i y(k-i) + e(k) (beta_i are then q x 0), e.g. for a
// record with no measured excitation, whose periodic components still show as AR poles on the
// unit circle. All outputs share one regressor
//   phi(k) = [y(k-1); ...; y(k-p); u(k-1); ...; u(k-p)]   (r = p (q + m) entries),
// so y(k)^T = phi(k)^T Theta with Theta (r x q) = [alpha_1 ... alpha_p beta_1 ... beta_p]^T.
// The fit uses the N - p equations k = p .. N-1 (samples 0 .. p-1 only feed the regressor).
// See docs/algorithms.md, "ARX least squares".
//
// The least-squares machinery (streamed Gram + Cholesky, QR fallback, excitation check) is
// exposed below as SolveLaggedLsq so that other lagged regressions (OKID, okid.h, which adds the
// current input u(k)) share it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

struct ArxModel {
  std::vector<Eigen::MatrixXd> alpha;  // p matrices, q x q; alpha[i] multiplies y(k-i-1)
  std::vector<Eigen::MatrixXd> beta;   // p matrices, q x m; beta[i] multiplies u(k-i-1)
  double dt = 0.0;                     // sample time, s (0 = unknown)

  int order() const { return static_cast<int>(alpha.size()); }
  Eigen::Index outputs() const { return alpha.empty() ? 0 : alpha[0].rows(); }
  Eigen::Index inputs() const { return beta.empty() ? 0 : beta[0].cols(); }
};

enum class ArxSolver {
  // Normal equations Phi^T Phi Theta = Phi^T Y by Cholesky (LLT) of the streamed Gram matrix:
  // memory independent of N, cost N r^2 / 2 flops, one factorisation for all q outputs. Squares
  // the regressor's condition number, so it is refused (NumericalError) when the Gram's
  // reciprocal condition falls below ArxOptions::min_rcond.
  kCholesky,
  // Column-pivoting Householder QR of the full (N - p) x r regressor: error proportional to
  // cond(Phi) rather than cond(Phi)^2, at the cost of storing Phi (8 (N - p) r bytes) and
  // about twice the flops. Use for poorly conditioned logs.
  kQr,
  // Cholesky, falling back to QR when the Gram's reciprocal condition is below min_rcond. Logs
  // sampled far above the plant's modes (lagged outputs nearly collinear) usually take the QR
  // branch; ArxFit::solver_used says which one ran.
  kAuto,
};

struct ArxOptions {
  // ARX order p >= 1; 0 = the smallest p satisfying eq. (10): p >= (n + 2 f + 1) / q.
  int order = 0;
  // Upper bound n on the plant's state dimension (used only when order == 0; must be >= 1 then).
  int plant_order_bound = 0;
  // Upper bound f on the number of distinct periodic disturbance frequencies (order == 0 only).
  int disturbance_frequency_bound = 0;
  // The input part, as Ljung's arx(na, nb, nk) with na = order: beta_i (i = 1-based lag) is
  // estimated for i = input_delay .. input_delay + input_order - 1 and fixed at 0 otherwise.
  // input_delay nk >= 1 (y(k) depends on u(k - nk) at the earliest; vibiso's ARX has no direct
  // feedthrough, so 1 is the undelayed plant); input_order nb >= 1, 0 = order. The model's order
  // p (the length of alpha and beta) is then max(order, nk + nb - 1), alpha_i = 0 for i > order.
  // Ignored for an AR model (m = 0).
  int input_order = 0;
  int input_delay = 1;
  ArxSolver solver = ArxSolver::kAuto;
  // Smallest accepted reciprocal condition of the Gram matrix Phi^T Phi (Cholesky path; about
  // 1 / cond(Phi)^2). Below it the fit is refused: the regressor is (nearly) rank deficient.
  double min_rcond = 1e-13;
  // Rows of the regressor formed per block when streaming the Gram matrix (>= 1).
  int block_rows = 512;
};

struct ArxFit {
  ArxModel model;
  Eigen::VectorXd residual_rms;  // q: RMS of e(k) over k = p .. N-1, units of each output
  // Estimated 2-norm condition number of the regressor Phi (Cholesky: sqrt(1 / rcond(Phi^T Phi));
  // QR: |R_11| / |R_rr| of the pivoted triangular factor).
  double condition = 0.0;
  Eigen::Index equations = 0;                    // N - p
  ArxSolver solver_used = ArxSolver::kCholesky;  // kCholesky or kQr
};

// Order chosen by eq. (10) from the bounds in `options` for q outputs. Throws UsageError when
// the bounds are missing (plant_order_bound < 1 or disturbance_frequency_bound < 0).
int DefaultArxOrder(const ArxOptions& options, Eigen::Index outputs);

// Least-squares fit of eq. (9) to y (N x q, q >= 1) and u (N x m, m >= 0) sampled at dt seconds
// (0 = unknown). For m = 0 (AR model) u may be N x 0 or 0 x 0. Throws UsageError for bad
// options, InputError when N - p < r (too few samples for the order), shapes disagree, q is
// zero, or a value is not finite, and NumericalError when the regressor is rank deficient
// (naming the input or output channel without excitation, if one).
ArxFit FitArx(const Eigen::Ref<const Eigen::MatrixXd>& y,
              const Eigen::Ref<const Eigen::MatrixXd>& u, double dt, const ArxOptions& options);

// One-step ARX residual e(k) = y(k) - sum alpha_i y(k-i) - sum beta_i u(k-i), for k = p .. N-1
// ((N - p) x q). For an AR model (m = 0) u may be N x 0 or 0 x 0. Throws InputError for shapes
// that do not fit the model.
Eigen::MatrixXd ArxResidual(const ArxModel& model, const Eigen::Ref<const Eigen::MatrixXd>& y,
                            const Eigen::Ref<const Eigen::MatrixXd>& u);

// Output of the ARX recursion driven by u (N x m) from zero initial conditions (y(k) = 0 and
// u(k) = 0 for k < 0), N x q. For an AR model (m = 0) pass u as N x 0: N is taken from its rows,
// and from zero initial conditions the output is zero (use the residual or the canonical form to
// study an AR model).
Eigen::MatrixXd SimulateArx(const ArxModel& model, const Eigen::Ref<const Eigen::MatrixXd>& u);

// ---------------------------------------------------------------------------------------------
// Lagged least squares: the solver behind FitArx, shared with IdentifyOkid (okid.h).
//
//   y(k)^T = phi(k)^T Theta + e(k)^T,   k = first .. N-1,   first = max lag over the terms,
//   phi(k) = [w_1(k - l_1); w_2(k - l_2); ...]   (term j: w_j = y or u, lag l_j >= 0)
//
// Theta (r x q, r = sum of the terms' widths) stacks one block of rows per term, in the order of
// the terms; its columns are the q outputs. Solved as described at ArxSolver: streamed Gram of
// the equilibrated regressor + Cholesky with a reciprocal-condition guard, or pivoted QR, or
// Cholesky falling back to QR. An all-zero regressor column is reported by channel name.

struct LagTerm {
  enum class Source { kOutput, kInput };
  Source source = Source::kOutput;  // y (named y1, y2, ...) or u (u1, u2, ...)
  int lag = 1;                      // >= 0; 0 (current sample) is allowed for inputs only
};

struct LaggedLsqOptions {
  ArxSolver solver = ArxSolver::kAuto;
  double min_rcond = 1e-13;  // as ArxOptions::min_rcond, [0, 1)
  int block_rows = 512;      // >= 1, rows per streamed block
  // Message context: caller prefix ("FitArx") and the model described in a singular-regressor
  // message ("ARX order 4").
  std::string caller = "FitArx";
  std::string model = "ARX";
};

struct LaggedLsqFit {
  Eigen::MatrixXd theta;       // r x q
  double condition = 0.0;      // as ArxFit::condition
  Eigen::Index equations = 0;  // N - first
  ArxSolver solver_used = ArxSolver::kCholesky;
};

// Number of regressor columns of `terms` for q outputs and m inputs.
Eigen::Index LaggedRegressorColumns(const std::vector<LagTerm>& terms, Eigen::Index q,
                                    Eigen::Index m);

// Solves the lagged regression above for y (N x q) and u (N x m; m may be 0, then u may also be
// 0 x 0). The caller validates shapes and the sample count (N - first >= r, with its own
// message; asserted here). Throws UsageError for block_rows < 1 or min_rcond outside [0, 1),
// InputError naming the channel and sample of a non-finite value, and NumericalError for a
// singular regressor (naming a dead channel when there is one).
LaggedLsqFit SolveLaggedLsq(const Eigen::Ref<const Eigen::MatrixXd>& y,
                            const Eigen::Ref<const Eigen::MatrixXd>& u,
                            const std::vector<LagTerm>& terms, const LaggedLsqOptions& options);

// One-step residual y(k) - phi(k)^T Theta of the lagged regression for k = first .. N-1
// ((N - first) x q).
Eigen::MatrixXd LaggedResidual(const Eigen::Ref<const Eigen::MatrixXd>& y,
                               const Eigen::Ref<const Eigen::MatrixXd>& u,
                               const std::vector<LagTerm>& terms,
                               const Eigen::Ref<const Eigen::MatrixXd>& theta);

// Frequency response of the ARX model from u to y at f Hz (q x m complex):
//   G(z) = (I - sum_i alpha_i z^-i)^-1 sum_i beta_i z^-i,   z = e^{i 2 pi f dt}.
// InputError for a model without inputs or with dt <= 0; NumericalError when I - sum alpha_i
// z^-i is singular at f (a pole on the unit circle there).
Eigen::MatrixXcd ArxFrequencyResponse(const ArxModel& model, double f_hz);

}  // namespace vibiso
