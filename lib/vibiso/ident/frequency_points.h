// Frequency-domain identification at a few frequencies (Agrawal & Chen 2004, ref. [15]: the
// plant's response at the controlled frequencies from the log's spectra), with the standard error
// of every entry.
//
// The record is cut into B blocks of L samples (Hann window w, overlap r). For block b, starting
// at record sample k_b, and a frequency w_i = 2 pi f_i / fs, the windowed phasor of a channel x is
// referred to absolute time (sample 0 of the record):
//   X_b = (2 / sum_n w(n)) sum_n w(n) x(k_b + n) e^{-i w_i (k_b + n)}
// so that a stationary tone at f_i (the disturbance the controller is there to cancel) has the
// same phasor D in every block, while the excitation's phasors U_b (m) vary from block to block.
// Per frequency, the q outputs' phasors are fitted by complex least squares over the blocks
//   Y_b = G U_b + D + E_b,   b = 1..B                                       (FP1)
// with the regressor x_b = [U_b; 1] (m + 1), Theta = (X^H X)^-1 X^H Y (X: B x (m + 1)), so G
// (q x m) and the disturbance phasor D (q) come out together and D does not bias G. The residual
// variance of output r, s_r^2 = |E_r|^2 / (B - m - 1), gives the covariance of row r of G,
// s_r^2 (X^H X)^-1 for independent blocks. Overlapped blocks are correlated: adjacent blocks'
// phasors of any white signal by rho = sum w(n) w(n + hop) / sum w^2 (Welch's overlap
// correlation; only adjacent blocks overlap for r <= 0.5). The LS error sum_b x_b^* e_b then has
// adjacent terms correlated by rho for the excitation times rho for the noise, which inflates its
// variance by 1 + 2 rho^2 (1.06 for Hann at 50 %):
//   se(G_rj) = sqrt((1 + 2 rho^2) s_r^2 [(X^H X)^-1]_jj)                     (FP2)
// the root-mean-square error |G_hat_rj - G_rj| (complex: both parts together). FP1 holds to the
// extent the plant's response is flat over the window's main lobe (+- 2 fs / L for Hann); the
// transient at a block's edges and noise are part of E_b. The excitation must vary the inputs'
// phasors independently at f_i (white noise, PRBS, a chirp; a periodic multisine repeats its
// phasors every period, so its blocks are collinear): an input without power at f_i, or inputs
// that move together, make X^H X singular (NumericalError naming the frequency).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vibiso {

struct FrequencyPointOptions {
  // Block length L in samples, >= 16; 0 = automatic: 2 N / (B + 1) for B = max(32, 8 (m + 1))
  // blocks at 50 % overlap, i.e. enough blocks for the residual variance to be estimated with
  // at least 8 degrees of freedom per unknown.
  Eigen::Index block = 0;
  double overlap = 0.5;  // [0, 0.5]
};

struct FrequencyPointEstimate {
  std::vector<double> frequency_hz;             // F
  std::vector<Eigen::MatrixXcd> response;       // F, q x m: y = G u at f
  std::vector<Eigen::MatrixXd> standard_error;  // F, q x m: (FP2), same unit as G
  std::vector<Eigen::VectorXcd> disturbance;    // F, q: D of (FP1), output unit (amplitude)
  Eigen::Index block_length = 0, blocks = 0;
  double overlap_correlation = 0.0;  // rho of (FP2)
  double fs = 0.0;
};

// y (N x q), u (N x m) at fs > 0 Hz; frequencies in (0, fs / 2). Throws UsageError for bad
// options or frequencies, InputError for disagreeing shapes, m == 0, non-finite values or fewer
// than m + 3 blocks, NumericalError when the inputs' phasors at a frequency are (nearly)
// collinear (the reciprocal condition number of X^H X below 1e-10).
FrequencyPointEstimate EstimateFrequencyPoints(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                               const Eigen::Ref<const Eigen::MatrixXd>& u,
                                               double fs, const std::vector<double>& frequencies_hz,
                                               const FrequencyPointOptions& options = {});

}  // namespace vibiso
