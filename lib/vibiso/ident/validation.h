// Validation of identified models: fit percentages and residual whiteness.
//
//   fit_c = 100 (1 - ||y_c - yhat_c||_2 / ||y_c - mean(y_c)||_2)   %, per output c
//
// (100 = perfect, 0 = no better than the mean, negative = worse), computed over the samples a
// prediction exists for. Two predictions, always labelled as which:
//   one-step   yhat(k) = prediction of y(k) from measured y and u up to k-1 (the ARX residual,
//              or the observer/Kalman predictor of a state-space model)
//   free-run   yhat(k) from u alone, the model's own past outputs fed back; its initial
//              condition is stated in the result (for ARX: the first p measured samples).
// Whiteness: the normalised autocorrelation of each residual channel
//   r_c(tau) = sum_k e_c(k) e_c(k + tau) / sum_k e_c(k)^2,   tau = 1 .. lags,
// against the 99 % band +- 2.576 / sqrt(N) of white noise, and the Ljung-Box portmanteau
//   Q_c = N (N + 2) sum_tau r_c(tau)^2 / (N - tau)   (chi-squared with `lags` d.o.f. if white)
// against its 99 % point. A channel is called white when at most ceil(0.01 lags) + 1 lags fall
// outside the band (one in a hundred is expected by chance) AND Q_c is below the 99 % point. The
// lag count alone passes a residual correlated strongly at only one or two lags (an MA(2) with
// r(1) = -0.67 has two lags outside); Q catches that. A white channel is flagged with
// probability about 1.2 % (0.2 % from the count, 1 % from Q).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/core/state_space.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// fit_c above for y and yhat of the same shape (n x q). A constant channel (zero variance) gets
// NaN. Throws InputError on a shape mismatch or n == 0.
Eigen::VectorXd FitPercent(const Eigen::Ref<const Eigen::MatrixXd>& y,
                           const Eigen::Ref<const Eigen::MatrixXd>& yhat);

struct Whiteness {
  int lags = 0;                     // tau = 1 .. lags
  double band = 0.0;                // 2.576 / sqrt(N)
  Eigen::VectorXd max_abs;          // q: max_tau |r_c(tau)|
  Eigen::VectorXi outside;          // q: lags with |r_c(tau)| > band
  Eigen::VectorXd ljung_box;        // q: Q_c
  double ljung_box_limit = 0.0;     // 99 % point of chi-squared(lags) (Wilson-Hilferty)
  std::vector<bool> white;          // q: outside <= ceil(0.01 lags) + 1 and Q_c <= limit
  Eigen::MatrixXd autocorrelation;  // lags x q: row tau - 1 is r_c(tau) (0 for a zero channel)
};

// lags >= 1 and < N (UsageError otherwise); residual N x q. The residual is not mean-removed (a
// bias left by the model shows as correlation at every lag). An identically zero channel has no
// measurable correlation and is reported white with max_abs 0.
Whiteness ResidualWhiteness(const Eigen::Ref<const Eigen::MatrixXd>& residual, int lags);

struct Validation {
  Eigen::VectorXd one_step_fit_pct;  // q
  Eigen::VectorXd free_run_fit_pct;  // q
  std::string one_step_note;         // how the one-step prediction was made, one line
  std::string free_run_note;         // the free-run initial condition, one line
  Eigen::Index first_sample = 0;     // fits cover samples first_sample .. N-1
  Whiteness whiteness;               // of the one-step residual
  // The sample (of the y given) at which the free run left the data's scale: a value not finite
  // or above kDivergedFactor times the largest measured |y|. The model is then unstable (or
  // marginally so with a growing input), the free run stopped there and free_run_fit_pct is NaN.
  // -1 = the free run stayed bounded.
  Eigen::Index free_run_diverged_at = -1;
  // The same for the one-step prediction of a state-space model whose observer A - K C is
  // unstable (its one-step fits are then NaN); an ARX one-step prediction cannot diverge.
  Eigen::Index one_step_diverged_at = -1;
  // The free-run prediction the fits were computed from: row j is yhat of sample first_sample + j
  // of the y given (before an identify stage shifts first_sample to record samples), so it has
  // N - first_sample rows; rows from free_run_diverged_at on are NaN.
  Eigen::MatrixXd free_run;
};

// A free-run output this many times the largest measured |y| has diverged: no stable model of the
// data gets within orders of magnitude of it.
inline constexpr double kDivergedFactor = 1e6;

// ARX model on y (N x q), u (N x m): one-step from ArxResidual; free-run from the recursion
// with y(k) = measured y(k) for k < p, then its own outputs. Both over k = p .. N-1
// (first_sample = p); whiteness of the (N - p) x q ARX residual. m may be 0 (an AR model, beta
// empty or p matrices q x 0; the free run is then the model's free response from the first p
// samples). Throws InputError when the model's shapes do not match y and u, N <= p or a value is
// not finite, UsageError when whiteness_lags is not in [1, N - p).
Validation ValidateArx(const ArxModel& model, const Eigen::Ref<const Eigen::MatrixXd>& y,
                       const Eigen::Ref<const Eigen::MatrixXd>& u, int whiteness_lags = 25);

// Discrete state-space model with observer gain K (n x q; xhat(k+1) = A xhat + B u +
// K (y - C xhat - D u)): one-step from the observer started at xhat(0) = 0; free-run from the
// initial state that best fits the first min(N, 10 n) samples in least squares (stated in the
// note). Both over k = first_sample .. N-1 with first_sample = 0. K may be empty (n x 0 or
// 0 x 0): the one-step prediction is then the free run (same x(0)). x(0) is the minimum-norm
// least-squares solution, so unobservable directions are set to 0. Throws UsageError for a
// continuous model or whiteness_lags outside [1, N), InputError for shapes that do not fit, an
// invalid model or a non-finite sample.
Validation ValidateStateSpace(const StateSpace& model, const Eigen::Ref<const Eigen::MatrixXd>& K,
                              const Eigen::Ref<const Eigen::MatrixXd>& y,
                              const Eigen::Ref<const Eigen::MatrixXd>& u, int whiteness_lags = 25);

}  // namespace vibiso
