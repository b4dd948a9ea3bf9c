// Subspace identification: N4SID in the PO-MOESP weighting, with the state sequence (Van Overschee
// & De Moor, "Subspace Identification for Linear Systems", Kluwer 1996, ch. 4, the combined
// deterministic-stochastic "Algorithm 2"; weights W1 = I, W2 = Pi_{Uf-perp}, i.e. the PO-MOESP
// choice of Verhaegen 1994). docs/algorithms.md ("Subspace identification") has the derivation.
//
// Model (innovation form, n states, m >= 1 inputs, q >= 1 outputs):
//   x(k+1) = A x + B u + K e,   y = C x + D u + e,   e white.
// Data: z(t) = [u(t); y(t)] and the block Hankel matrix of 2 s block rows and Nc = N - 2 s + 1
// columns, block row i, column c = z(c + i). Past W_p = [U_p; Y_p] are lags 0 .. s-1, future
// U_f, Y_f lags s .. 2 s-1. Only the Gram G = H H^T (2 s (m + q) square) is formed, from the
// lag products sum_c z(c) z(c + j)^T and the exact shift recursion
//   G_{i+1, j+1} = G_{i, j} - z(i) z(j)^T + z(i + Nc) z(j + Nc)^T,
// so the cost is O(N s (m + q)^2) and memory O(s^2 (m + q)^2); H and its LQ factor Q (Nc x Nc)
// are never formed. Every projection below is a regression on rows of H, written with partial
// covariances Sigma_{ab|f} = Sigma_ab - Sigma_af Sigma_ff^-1 Sigma_fb (f = U_f).
// 1. Oblique projection O = Y_f /_{U_f} W_p = L_p W_p, L_p = Sigma_{Yf Wp|f} Sigma_{Wp Wp|f}^+.
//    (The pseudo-inverse drops eigen-directions below rank_tol x the largest: noise-free data
//    make W_p exactly rank deficient, rank s m + n.)
// 2. Weighted SVD: M = L_p Sigma_{Wp Wp|f}^{1/2} / sqrt(Nc) (so M M^T = O Pi_{Uf-perp} O^T / Nc)
//    = U S V^T. singular_values = diag(S) (output units); n from the largest gap (rule below).
//    Gamma_s = U_n S_n^{1/2} (extended observability, s q x n).
// 3. States X_s = Gamma_s^+ L_p W_p, and X_{s+1} = Gamma_{s-1}^+ L_p^+ W_p^+ from the same
//    projection one block row later (W_p^+ = lags 0 .. s, Y_f^- and U_f^- lags s+1 .. 2 s-1,
//    Gamma_{s-1} = Gamma_s without its last block row), so both share one state basis.
// 4. Least squares [X_{s+1}; Y_s] = [A B; C D] [X_s; U_s] + [w; v] (D = 0 when the feedthrough is
//    not estimated), on the Gram of these rows (T G T^T with T the linear maps above).
// 5. Residual covariance [Q S; S^T R] = [w; v][w; v]^T / Nc, and K the steady Kalman predictor
//    gain for it (Riccati equation; = S R^-1 when the step-3 states are exact Kalman states).
// On noise-free data with persistently exciting inputs the model is exact (any s with
// (s - 1) q >= n); with noise and white inputs it is consistent as N grows; with coloured inputs
// or closed-loop data it carries the finite-s bias of Algorithm 2 (the book, sec. 4.3.3).
#pragma once

#include <Eigen/Core>
#include <string>

#include "vibiso/core/state_space.h"

namespace vibiso {

struct SubspaceOptions {
  // Block rows s >= 2 (past and future horizon, samples). The data must have
  // N >= 2 s + 2 s (m + q) samples (more columns than Gram rows). `--block-rows` on the CLI.
  int block_rows = 15;
  // Model order n in [1, (s - 1) q]; 0 = chosen from the singular values: the i maximising
  // log10(sigma_i / sigma_{i+1}) over 1 <= i <= n_max with sigma_i > sv_floor sigma_1, where
  // n_max = min(plant_order_bound, (s - 1) q), or min((s - 1) q, s q / 2) when the bound is 0
  // (the tail of the spectrum falls off at the dimension limit); the same rule as OKID's
  // (okid.h, rule 4). `--model-order` on the CLI.
  int order = 0;
  int plant_order_bound = 0;  // >= 0; `--plant-order` on the CLI
  // Relative singular-value floor in (0, 1): sigma_i <= sv_floor sigma_1 counts as zero.
  double sv_floor = 1e-8;
  // Relative eigenvalue floor in (0, 1) for the pseudo-inverses of step 1 (on covariances, i.e.
  // squared singular values of the data: 1e-13 drops data directions below ~3e-7 of the largest).
  double rank_tol = 1e-13;
  // Estimate the direct feedthrough D; false fixes D = 0.
  bool estimate_feedthrough = true;
};

struct SubspaceResult {
  StateSpace model;                       // A, B, C, D; dt as given
  Eigen::MatrixXd observer_gain;          // K, n x q (step 5)
  Eigen::VectorXd initial_state;          // x(0) of the output-error fit (step 4), n
  Eigen::MatrixXd noise_covariance;       // R = cov(e), q x q, output units^2
  Eigen::VectorXd singular_values;        // diag(S) of step 2, descending, output units
  int order = 0;                          // n
  std::string order_rule;                 // "given" or how it was chosen, one line
  int block_rows = 0;                     // s used
  Eigen::Index columns = 0;               // Nc = N - 2 s + 1
  int past_rank = 0;                      // eigen-directions of Sigma_{Wp Wp|f} kept (<= s (m + q))
  double input_condition = 0.0;           // cond(Sigma_{Uf Uf}): input excitation over 2 s lags
  double regressor_condition = 0.0;       // cond of the Gram of [X_s; U_s] in step 4
  double observer_spectral_radius = 0.0;  // max |eig(A - K C)|, < 1: a stable predictor
  // "riccati" (step 5), "prewhitened" (the Hannan-Rissanen gain, kept when its one-step error
  // is smaller: see subspace.cc) or "none (no innovation)" (noise-free data, K = 0).
  std::string gain_method;
  int riccati_iterations = 0;  // steps of the Riccati recursion of step 5 (0: no noise)
};

// Subspace identification on u (N x m, m >= 1) and y (N x q, q >= 1) sampled every dt > 0 s.
// Throws UsageError for bad options (naming --block-rows, --model-order or --plant-order),
// InputError for shapes, non-finite samples, too short a record for s, a constant input or
// output channel (named by column index), or inputs not persistently exciting over 2 s lags;
// NumericalError when the data do not support the requested order.
SubspaceResult IdentifySubspace(const Eigen::Ref<const Eigen::MatrixXd>& u,
                                const Eigen::Ref<const Eigen::MatrixXd>& y, double dt,
                                const SubspaceOptions& options);

}  // namespace vibiso
