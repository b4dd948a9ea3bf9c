// Tone refinement: nonlinear least-squares fit of periodic disturbances (Ceres).
//
// Why tone_fit.cc is long (about 650 lines): the Ceres cost with its analytic Jacobian, which
// streams the residual Gram matrix through a QR compression instead of holding the N q x P
// Jacobian, the start from the modal estimate and the figures derived at the optimum are one
// fit; no piece is used without the others.
//
// The paper's clear box (Agrawal & Chen 2004, sec. 3.2) needs a "frequency / amplitude / phase
// estimate subroutine" when a disturbance is not synchronised with the sampling. Given a signal
// s (N x q, e.g. the disturbance effect eta(k) or a sensor record) and T starting frequencies
// (from the modal estimate), it fits
//
//   s_c(k) = b_c + sum_{t=1..T} A_{t,c} cos(2 pi f_t k / fs + phi_{t,c}) + e_c(k),
//            k = 0 .. N-1, c = 1 .. q
//
// with one frequency f_t per tone shared by every channel, and per channel an amplitude
// A_{t,c} >= 0 and phase phi_{t,c} in (-pi, pi] (both at sample k = 0) and, optionally, a bias
// b_c. The fit is parameterised internally as a_{t,c} cos + b_{t,c} sin about the record's
// middle sample (so frequency and phase errors are uncorrelated), started from a linear
// least-squares fit at the starting frequencies (each first moved to the signal's largest
// amplitude within +- start_scan_bins), and solved by Ceres' Levenberg-Marquardt with an
// analytic Jacobian.
//
// Standard errors: the covariance of the parameters is sigma^2 (J^T J)^-1 at the solution, with
// sigma^2 = SSR / (N q - P) (P = T + q (2 T + 1) parameters with bias, T + 2 T q without);
// amplitude and phase errors follow by the delta method, the phase at k = 0 including the
// frequency's contribution (phi_0 = phi_mid - 2 pi f k_mid / fs). They assume white residuals, so
// they are optimistic when e(k) is coloured. For one tone in white noise of variance sigma^2 they
// reach the Cramer-Rao bound (Kay 1993, sec. 3.7, with SNR A^2 / (2 sigma^2) per channel):
//   var f = 24 sigma^2 fs^2 / ((2 pi)^2 N^3 sum_c A_c^2),   var A_c = 2 sigma^2 / N,
//   var phi_mid = 2 sigma^2 / (A_c^2 N),   var b_c = sigma^2 / N.
// See docs/algorithms.md, "Tone refinement".
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

struct ToneFitOptions {
  bool fit_bias = true;      // fit b_c (else b_c = 0)
  int max_iterations = 100;  // Levenberg-Marquardt iterations, >= 1
  // Ceres' convergence tests (> 0): relative cost change |dC| / C, max-norm of the gradient
  // J^T e (absolute, so rarely the one that stops a fit) and relative step |dx| / (|x| + tol).
  // At the defaults a noise-free fit stops within ~1e-11 of the truth.
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
  // A fitted frequency that moves more than this many FFT bins (fs / N) from its start, or
  // ends within it of 0 or fs / 2, or closer than it to another tone, is reported as not
  // converged (the fit has wandered to a different feature). So is a tone whose residual still
  // holds, within this many bins of the fitted frequency, a sinusoid larger than the fitted tone
  // (nearby_residual_ratio >= 1): the fit has settled on a sidelobe of a tone it did not reach,
  // which happens when the start is more than about one bin off. > 0.
  double max_shift_bins = 2.0;
  // Before the fit, each start frequency is moved to the largest single-tone amplitude of the
  // signal on a grid of quarter-bin steps within +- this many bins (0 = use the starts as given).
  // A start about one bin off otherwise sits on the null of its tone's Dirichlet kernel, where
  // the frequency gradient vanishes. Keep it below half the smallest tone separation. >= 0.
  double start_scan_bins = 1.0;
};

struct ToneEstimate {
  double start_hz = 0.0;         // the starting frequency given
  double frequency_hz = 0.0;     // fitted f_t
  double frequency_se_hz = 0.0;  // its standard error
  Eigen::VectorXd amplitude;     // q: A_{t,c} >= 0, in the signal's units
  Eigen::VectorXd amplitude_se;  // q
  Eigen::VectorXd phase_rad;     // q: phi_{t,c} in (-pi, pi], at sample k = 0
  Eigen::VectorXd phase_se_rad;  // q
  // Largest root-sum-square (over channels) amplitude 2 |sum_k e_c(k) exp(-i 2 pi g k / fs)| / N
  // of the residual on a grid g = f_t +- j fs / (4 N) within max_shift_bins, divided by the
  // fitted root-sum-square amplitude. About 2 / sqrt(N) sigma / A for a tone found in white
  // noise; >= 1 when the fit sits on a sidelobe.
  double nearby_residual_ratio = 0.0;
  bool converged = false;  // per ToneFitOptions::max_shift_bins (see above)
};

struct ToneFitResult {
  std::vector<ToneEstimate> tones;  // in the order of the starting frequencies
  Eigen::VectorXd bias, bias_se;    // q (zeros when fit_bias is false)
  Eigen::VectorXd residual_rms;     // q: RMS of e_c(k)
  double fs = 0.0;
  int iterations = 0;       // Levenberg-Marquardt iterations used
  std::string termination;  // Ceres' termination type and message, one line
  bool converged = false;   // Ceres converged and every tone converged

  // A few lines for people: one row per tone with f +- se and per-channel amplitude/phase.
  std::string BriefReport() const;
};

// Fits the model above to s (N x q) sampled at fs > 0 Hz from start_hz (each in (0, fs/2)).
// Throws UsageError for bad options or start frequencies, InputError when N is too small for
// the parameter count (N q <= P) or s has a non-finite value. An unconverged fit is reported
// in the result, not thrown.
ToneFitResult FitTones(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                       const std::vector<double>& start_hz, const ToneFitOptions& options);

// The model's value for a result at samples k = 0 .. n-1 (n x q): the fitted tones plus bias.
Eigen::MatrixXd EvaluateTones(const ToneFitResult& fit, Eigen::Index n);

}  // namespace vibiso
