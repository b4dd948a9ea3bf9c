// Observer/Kalman filter identification (OKID) with the Eigensystem Realization Algorithm (ERA)
// (Juang, Phan, Horta & Longman 1993; Phan 1997, the clear-box paper's ref. [10]).
// docs/algorithms-okid.md derives every formula below.
//
// Plant x(k+1) = A x + B u, y = C x + D u (n states, m >= 1 inputs, q outputs). For any observer
// gain K (n x q) the predictor
//   xhat(k+1) = A xhat + B u + K (y - C xhat - D u) = (A - K C) xhat + (B - K D) u + K y
// gives, when A - K C is deadbeat ((A - K C)^p = 0), the exact finite regression
//   y(k) = D u(k) + sum_{i=1..p} [F_i, G_i] [u(k-i); y(k-i)] + e(k),
//   F_i = C (A - K C)^(i-1) (B - K D)   (q x m),   G_i = C (A - K C)^(i-1) K   (q x q).
// (Juang's papers write the same with M = -K: Ybar_i = [C Abar^(i-1) (B + M D), -C Abar^(i-1) M]
// and Abar = A + M C; Ybar^(2) there is -G_i here.)
//
// 1. Observer Markov parameters [F_i, G_i] (observer_markov[i-1], exactly the coefficients that
//    multiply [u(k-i); y(k-i)]) and D by least squares on the lagged regressor
//      phi(k) = [u(k); u(k-1); y(k-1); ...; u(k-p); y(k-p)]   (m + p (m + q) entries)
//    with the ARX fit's machinery (SolveLaggedLsq, arx.h), over k = p .. N-1.
// 2. System Markov parameters Y_0 = D, Y_k = C A^(k-1) B, and observer-gain Markov parameters
//    Y^K_k = C A^(k-1) K are the impulse responses of the identified regression:
//      Y_k   = F_k + sum_{i=1..k} G_i Y_{k-i}               (k >= 1),
//      Y^K_k = G_k + sum_{i=1..k-1} G_i Y^K_{k-i}           (k >= 1),   F_k = G_k = 0 for k > p.
// 3. ERA on the combined parameters P_k = [Y_k, Y^K_k] (q x (m + q)), with alpha block rows and
//    beta block columns:  H(s) block (i, j) = P_{i+j+1+s} (i < alpha, j < beta, s = 0, 1).
//    H(0) = U S V^T (SVD), truncated to the n largest singular values:
//      A = S_n^-1/2 U_n^T H(1) V_n S_n^-1/2,   [B, K] = first m + q columns of S_n^1/2 V_n^T,
//      C = first q rows of U_n S_n^1/2,         D = Y_0,
//    so xhat(k+1) = A xhat + B u + K (y - C xhat - D u) is the identified observer. When the
//    realisation is exact (n = rank H(0); noise-free data with p q = n) A - K C is deadbeat (its
//    eigenvalues are ~0). Truncating to n < rank H(0) keeps the plant part (A, B, C) accurate but
//    K only approximately: on measured data A - K C is usually stable but not deadbeat, and can be
//    unstable; its spectral radius is reported (observer_spectral_radius), not enforced.
// 4. Order: n = OkidOptions::order, or chosen from the singular values sigma_1 >= sigma_2 >= ... of
//    H(0): the i maximising the gap log10(sigma_i / sigma_{i+1}) over 1 <= i <= n_max with
//    sigma_i > sv_floor sigma_1, where n_max = min(plant_order_bound, #sigma - 1) (all when the
//    bound is 0). The rule and the gap are reported in order_rule.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/core/state_space.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// Rule 4 on descending singular values sigma: the n in 1 .. limit maximising
// log10(sigma_n / sigma_{n+1}), a successor at or below `floor` counting as the floor. *rule_text
// says which gap won, among how many, and whether --plant-order bounded the search (`bounded`).
// Shared with the subspace method (subspace.h).
int LargestGapOrder(const Eigen::VectorXd& sigma, double floor, Eigen::Index limit, bool bounded,
                    std::string* rule_text);

struct OkidOptions {
  // Observer order p >= 1 (number of observer Markov parameters); 0 = automatic: the smallest p
  // with p q >= 4 plant_order_bound (the observer must be deadbeat within p steps, with margin for
  // noise). On noise-free data p must not exceed what the data support (p q about n): a larger p
  // makes the regressor singular, exactly as for an over-parameterised ARX fit.
  int observer_order = 0;
  // Upper bound on the plant's state dimension, >= 1 when observer_order, hankel_rows or
  // hankel_cols is automatic; also the largest order the automatic rule considers (0 = no bound).
  int plant_order_bound = 0;
  // Model order n >= 1; 0 = chosen from the Hankel singular values (rule 4 above). A given order
  // must satisfy n <= alpha q, n <= beta (m + q) (else UsageError) and sigma_n > sv_floor sigma_1
  // (else NumericalError: the Hankel matrix does not have that rank).
  int order = 0;
  // Relative singular-value floor in (0, 1): singular values at or below sv_floor * sigma_1 are
  // treated as zero (never signal).
  double sv_floor = 1e-8;
  // Hankel block rows alpha and block columns beta (>= 1 each); 0 = automatic:
  // alpha = beta = max(p, ceil(2 plant_order_bound / q)) + 1. Markov parameters Y_0 .. Y_L with
  // L = alpha + beta are formed.
  int hankel_rows = 0;
  int hankel_cols = 0;
  // Estimate the direct feedthrough D (regressor term u(k)); false fixes D = 0 (strictly proper
  // plant, e.g. a sensor that samples before the actuator updates).
  bool estimate_feedthrough = true;
  // Least-squares solver and conditioning guard, as for the ARX fit (ArxOptions).
  ArxSolver solver = ArxSolver::kAuto;
  double min_rcond = 1e-13;
};

struct OkidResult {
  StateSpace model;                              // A, B, C, D; dt as given
  Eigen::MatrixXd observer_gain;                 // K, n x q, as in step 3 (A - K C deadbeat)
  Eigen::MatrixXd feedthrough;                   // D = Y_0, q x m (also model.D)
  std::vector<Eigen::MatrixXd> observer_markov;  // p matrices q x (m + q): [F_i, G_i], i = 1..p
  std::vector<Eigen::MatrixXd> markov;           // Y_0 .. Y_L, q x m (L = alpha + beta)
  std::vector<Eigen::MatrixXd> gain_markov;      // Y^K_1 .. Y^K_L, q x q (gain_markov[k-1])
  Eigen::VectorXd singular_values;               // of H(0), descending
  int order = 0;                                 // n
  std::string order_rule;                        // "given" or how it was chosen, one line
  double observer_spectral_radius = 0.0;         // max |eig(A - K C)|: ~0 deadbeat, < 1 stable
  int observer_order = 0;                        // p used
  int hankel_rows = 0, hankel_cols = 0;          // alpha, beta used
  Eigen::VectorXd residual_rms;                  // q: RMS of e(k) of step 1, units of y
  double condition = 0.0;                        // of the regressor, as ArxFit::condition
  Eigen::Index equations = 0;                    // N - p
  ArxSolver solver_used = ArxSolver::kCholesky;  // kCholesky or kQr
};

// OKID/ERA on y (N x q, q >= 1), u (N x m, m >= 1) sampled every dt > 0 s. Throws UsageError for
// bad options (naming the field), InputError for shapes, m == 0 ("OKID needs input channels"),
// too few samples (N - p < m + p (m + q)) or non-finite values, and NumericalError for a singular
// regressor or an order the Hankel matrix's rank does not support.
OkidResult IdentifyOkid(const Eigen::Ref<const Eigen::MatrixXd>& y,
                        const Eigen::Ref<const Eigen::MatrixXd>& u, double dt,
                        const OkidOptions& options);

// ERA alone (step 3 with its order rule), for callers that have impulse responses: markov[0] = D,
// markov[k] = C A^(k-1) B (k = 1 .. block_rows + block_cols needed; more are ignored), all q x m.
// Realises (A, B, C, D) of order n (0 = automatic, rule 4 with no bound) from the
// block_rows x block_cols block Hankel matrices. Throws UsageError for too few or inconsistent
// parameters, bad block counts, sv_floor outside (0, 1) or order > the Hankel size, and
// NumericalError when sigma_order <= sv_floor sigma_1 (or the Hankel matrix is zero).
struct EraResult {
  StateSpace model;
  Eigen::VectorXd singular_values;  // of H(0), descending
  int order = 0;
  std::string order_rule;
};
EraResult Era(const std::vector<Eigen::MatrixXd>& markov, int block_rows, int block_cols, int order,
              double sv_floor, double dt);

}  // namespace vibiso
