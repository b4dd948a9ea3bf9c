// Multiple-error LMS (filtered-x LMS) feedforward controller (Agrawal & Chen 2004, sec. 3.1,
// eqs. 1-7; Elliott, Stothers & Nelson 1987).
//
// M actuators, L sensors (the errors), r references x_rho. The controller is an I-tap FIR per
// (actuator, reference) pair,
//   u_m(k) = sum_{rho} sum_{i=0..I-1} w_{m,rho,i} x_rho(k - i),
// and the plant model is a J-tap FIR C (control/plant_fir.h), c_{lmj} = G_j(l, m). The filtered
// references are
//   r_{lm,rho}(k) = sum_{j=0..J-1} c_{lmj} x_rho(k - j),                              (4)-(5)
// the sensors are the errors, eps_l(k) = y_l(k) = d_l(k) + (plant response to u)_l(k)  (1), and
// the coefficients follow the instantaneous gradient of T = E{sum_l eps_l^2}               (2)-(3)
//   w_{m,rho,i}(k+1) = (1 - 2 mu gamma) w_{m,rho,i}(k)
//                      - 2 mu sum_{l=1..L} eps_l(k) r_{lm,rho}(k - i).                  (6)
// gamma >= 0 is leakage (gamma = 0 is eq. 6 exactly): the update then descends
// T + gamma |w|^2, whose minimiser is w_gamma = -(R + gamma I)^{-1} p with R below and
// p = E{sum_l d_l(k) r_l(k)}; it bounds w when R is singular (a tone reference excites only a
// two-dimensional subspace) and trades residual error for robustness to model error.
// Normalized (NLMS): 2 mu is replaced by mu_n / (delta + gamma + P(k)), P(k) = sum_l |r_l(k)|^2,
// stable in the mean for 0 < mu_n < 2 whatever the reference level.
//
// Step-size bound, eq. (7): 0 < mu < 1 / lambda_max. Write r_l(k) for the M r I vector of
// r_{lm,rho}(k - i) (the regressor of sensor l). With w slowly varying, eps_l(k) = d_l(k) +
// r_l(k)^T w, so the mean of update (6) is
//   E{w(k+1)} = (I - 2 mu R) E{w(k)} - 2 mu p,   R = E{sum_l r_l(k) r_l(k)^T},
// which converges iff every eigenvalue of 2 mu R lies in (0, 2): mu < 1 / lambda_max(R). The paper
// calls R "the correlation matrix of the reference signal"; that is the single-channel LMS case
// (C = identity, r = x). For filtered-x the regressor that multiplies the error is the filtered
// reference, so the matrix in the recursion, and therefore in the bound, is R of the filtered
// references, including the plant gain (a plant 10 times stronger lowers the bound 100 times).
// The alternative bound mu < 1 / trace(R) (trace >= lambda_max) is more restrictive and is close
// to the mean-square stability limit; trace(R) = I sum_{l,m,rho} E{r_{lm,rho}^2}. Both assume the
// model is exact and ignore the plant delay: with a delay of D samples in the loop the usable mu
// is lower still (for a pure delay D and a tone, by about sin(pi / (2 (2 D + 1))), Elliott 2001),
// and a lightly damped plant behaves like a long delay, which is why the default mu_fraction is
// small (see MeLmsOptions::mu_fraction).
//
// Timing: Command(x(k)) pushes x(k), forms r(k) and outputs u(k) from w(k); Observe(y(k)) applies
// (6) with eps(k) = y(k) and r(k - i), giving w(k+1). The command actually applied by the replay
// (after actuator limits) is not used: the model-based gradient (4) assumes the commanded signal
// reaches the plant, which is what the replay's saturated_fraction lets the user check.
//
// Cost per sample: L M J r (filtered references) + M r I (output) + L M r I (update)
// multiply-adds, as three dense matrix-vector products on contiguous windows of circular
// buffers; no allocation after construction.
// Details and test figures: docs/algorithms.md, "Multiple-error LMS".
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/control/adaptive/band_filter.h"
#include "vibiso/control/controller.h"
#include "vibiso/core/fields.h"
#include "vibiso/dsp/fir.h"

namespace vibiso {

struct MeLmsOptions {
  // I, coefficients per (actuator, reference) FIR, >= 1. At fs = 2 kHz, 64 taps span 32 ms: long
  // enough for any phase and amplitude at tones above ~31 Hz, and for broadband references
  // correlated over that span.
  int taps = 64;
  // Adaptation rate mu of eq. (6), in 1 / (filtered-reference unit)^2, >= 0; 0 = mu_fraction times
  // the eigenvalue bound 1 / lambda_max of eq. (7), estimated from the reference and the plant
  // model (EstimateLmsStepBound). Ignored when normalized.
  double mu = 0.0;
  // Fraction of the bound 1 / lambda_max used when mu = 0, in (0, 1). The bound is for slow
  // adaptation; a plant whose response lasts long (lightly damped modes) acts like a long loop
  // delay and needs far less. Measured on the UQP (uqp-120hz, true plant, I = J = 64, 120 Hz
  // tone reference): 0.1 and 0.01 diverge, 0.003 converges (120 Hz -95 dB in 20 s), 0.001
  // converges more slowly (-69 dB); 0.001 keeps a margin of 10 for model error.
  double mu_fraction = 0.001;
  // Leakage gamma >= 0, in (filtered-reference unit)^2 (the unit of R's eigenvalues). With the
  // plain update 2 mu gamma must be < 1.
  double leakage = 0.0;
  // Normalized LMS: step mu_n / (delta + gamma + P(k)) instead of 2 mu (see above).
  bool normalized = false;
  double normalized_mu = 0.5;  // mu_n, in (0, 2)
  // delta > 0, regularises the normalized step when the filtered reference is (nearly) zero, in
  // (filtered-reference unit)^2: choose it small compared with I times the filtered-reference power
  // of one sensor.
  double delta = 1e-12;
  // Samples of the reference (from its start) used to estimate the step bound, >= 1.
  Eigen::Index bound_samples = 32768;
  // Error weighting (control/adaptive/band_filter.h): adapt on E{|F eps|^2} with F a band-pass of
  // error_band_sections second-order sections between error_band_low_hz and error_band_high_hz
  // (0 < low < high < fs / 2; both 0 = off, eq. 6 as written). The update then uses F(eps) and the
  // references filtered by F (the exact gradient of the weighted cost), and the step bound is
  // that of the weighted filtered references (WeightedReference). It keeps the plant's lightly
  // damped modes out of the adaptation loop (see the header comment).
  double error_band_low_hz = 0.0;
  double error_band_high_hz = 0.0;
  int error_band_sections = 2;
  bool weighted() const { return error_band_high_hz > 0.0; }

  // On failure sets *why to one line naming the option and what was expected.
  bool IsValid(std::string* why) const;
  void Validate() const;  // throws UsageError with the IsValid message

  // The field list (core/fields.h): vibiso.ff attributes (group /melms, where `mu` is stored as
  // mu_option beside the resolved step), JSON.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("taps", &taps, {"samples", "I, coefficients per FIR", AtLeast(1)});
    a->Visit("mu", &mu, {"1/(filtered-reference unit)^2", "eq. (6); 0 = from the bound",
                         AtLeast(0)});
    a->Visit("mu_fraction", &mu_fraction, {"", "fraction of 1 / lambda_max", Fraction()});
    a->Visit("leakage", &leakage, {"(filtered-reference unit)^2", "gamma", AtLeast(0)});
    a->Visit("normalized", &normalized, {"", "normalized LMS"});
    a->Visit("normalized_mu", &normalized_mu, {"", "mu_n", FieldRange{0, 2, true, true}});
    a->Visit("delta", &delta, {"(filtered-reference unit)^2", "NLMS regulariser", Above(0)});
    a->Visit("bound_samples", &bound_samples,
             {"samples", "reference samples for the bound", AtLeast(1)});
    a->Visit("error_band_low_hz", &error_band_low_hz, {"Hz", "error weighting; 0 = off",
                                                        AtLeast(0)});
    a->Visit("error_band_high_hz", &error_band_high_hz, {"Hz", "error weighting; 0 = off",
                                                          AtLeast(0)});
    a->Visit("error_band_sections", &error_band_sections,
             {"", "second-order sections of the band-pass", AtLeast(1)});
  }
};

// The step-size bounds of eq. (7) for a reference and a plant model (see the header comment).
struct LmsStepBound {
  double lambda_max = 0.0;        // largest eigenvalue of R, (filtered-reference unit)^2
  double trace = 0.0;             // trace(R)
  double mu_max_eigen = 0.0;      // 1 / lambda_max
  double mu_max_trace = 0.0;      // 1 / trace, <= mu_max_eigen
  Eigen::Index samples_used = 0;  // samples averaged into the correlations

  // The field list (core/fields.h): vibiso.ff group /melms/step_bound.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("lambda_max", &lambda_max, {"(filtered-reference unit)^2", "of R", AtLeast(0)});
    a->Visit("trace", &trace, {"(filtered-reference unit)^2", "of R", AtLeast(0)});
    a->Visit("mu_max_eigen", &mu_max_eigen,
             {"1/(filtered-reference unit)^2", "1 / lambda_max", AtLeastOrInfinite(0)});
    a->Visit("mu_max_trace", &mu_max_trace,
             {"1/(filtered-reference unit)^2", "1 / trace", AtLeastOrInfinite(0)});
    a->Visit("samples_used", &samples_used, {"samples", "averaged into R", AtLeast(0)});
  }
};

// R = E{sum_l r_l(k) r_l(k)^T} (M r I square) from the reference (N x r, r >= 1) filtered through
// plant_model (J taps, L x M) and `taps` = I lags. Uses the first min(N, max_samples) samples of
// the reference; the plant FIR starts from rest there, so its first J - 1 outputs are skipped and
// samples_used = min(N, max_samples) - (J - 1). R is block Toeplitz in the lag,
//   R_{i,i'} = Phi(i' - i),  Phi(tau) = (1/S) sum_k sum_l v_l(k) v_l(k - tau)^T,  Phi(-tau) =
//   Phi(tau)^T,
// with v_l(k) the M r vector of r_{lm,rho}(k), so it is built from the cross-correlations of the
// filtered references at lags 0 .. I-1 (biased estimate: sums over the S used samples with the
// signal taken as zero outside them, which keeps R positive semidefinite), then the eigenvalues by
// SelfAdjointEigenSolver. Cost: S L M J r + S L (M r)^2 I multiply-adds (matrix products) plus
// (M r I)^3 for the eigenvalues. Throws UsageError for taps < 1 or max_samples < 1, InputError for
// a model without taps or with ragged/non-finite taps, a reference without columns, non-finite
// values, fewer than I samples after the skip, or a filtered reference that is identically zero
// (no bound exists: the reference does not reach the sensors through the model).
LmsStepBound EstimateLmsStepBound(const FirModel& plant_model,
                                  const Eigen::Ref<const Eigen::MatrixXd>& reference, int taps,
                                  Eigen::Index max_samples = 32768);

// The reference the step bound is computed from: F(x) with the error weighting on (fs Hz), else
// x itself. Throws UsageError for a band outside (0, fs / 2).
Eigen::MatrixXd WeightedReference(const MeLmsOptions& options, double fs,
                                  const Eigen::Ref<const Eigen::MatrixXd>& reference);

// The step the controller runs with: options.normalized_mu when normalized, else options.mu if it
// is > 0, else options.mu_fraction * bound.mu_max_eigen.
double ResolveLmsStepSize(const MeLmsOptions& options, const LmsStepBound& bound);

class MultipleErrorLms : public FeedforwardController {
 public:
  // plant_model: J >= 1 taps, each L x M (L = sensors() = q, M = actuators() = m); references: r
  // >= 1; mu: the resolved step (ResolveLmsStepSize): the LMS mu > 0 of eq. (6), or mu_n in
  // (0, 2) when options.normalized. w starts at zero. Throws UsageError for bad options, mu or
  // references, InputError for a model without taps or with ragged or non-finite taps.
  MultipleErrorLms(FirModel plant_model, Eigen::Index references, const MeLmsOptions& options,
                   double mu);

  // For Describe() only: the bound the step was chosen from.
  void SetStepBound(const LmsStepBound& bound) { bound_ = bound; }

  std::string method() const override { return "melms"; }
  Eigen::Index actuators() const override { return m_; }
  Eigen::Index sensors() const override { return l_; }
  Eigen::Index references() const override { return r_; }

  void Command(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override;
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied) override;
  void Freeze(bool frozen) override { frozen_ = frozen; }

  // M r I coefficients, w[m][rho][i] with i fastest: index (m r + rho) I + i, so each
  // (actuator, reference) FIR is contiguous, taps in order of delay.
  Eigen::Index CoefficientCount() const override { return m_ * r_ * i_; }
  void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const override;

  bool Healthy(std::string* why) const override;
  std::string Describe() const override;

  int taps() const { return static_cast<int>(i_); }
  int model_taps() const { return static_cast<int>(j_); }
  double mu() const { return mu_; }
  const MeLmsOptions& options() const { return options_; }

 private:
  Eigen::Index m_, l_, r_, i_, j_;
  MeLmsOptions options_;
  double mu_;
  bool frozen_ = false;
  std::optional<LmsStepBound> bound_;

  // Plant model as (L M) x J: column j is G_j flattened column-major (l fastest).
  Eigen::MatrixXd model_;
  // Coefficients, index m + M (rho + r i): as an M x (r I) matrix it multiplies the reference
  // window (rho fastest, then delay i).
  Eigen::VectorXd w_;
  // Reference history, r x 2 cap_x, column c = x at some time; the newest sample sits at column
  // x_pos_ and is written twice (x_pos_ and x_pos_ + cap_x), so columns x_pos_ .. x_pos_ + cap_x -
  // 1 are x(k), x(k-1), ... contiguous in memory.
  Eigen::MatrixXd x_hist_;
  Eigen::Index cap_x_, x_pos_;
  // Filtered-reference history, (L M r) x 2 I, entry (l + L m + L M rho) of column = r_{lm,rho}
  // at that time, doubled the same way: the I-column window from v_pos_ is, read as an L x (M r I)
  // matrix, the regressors r_l(k) as rows in the coefficient order.
  Eigen::MatrixXd v_hist_;
  Eigen::Index v_pos_;
  Eigen::VectorXd v_now_;  // L M r, r(k) before it is copied into the history
  // Error weighting (options_.weighted()): F on the references, r x 2 J doubled history of F(x)
  // the filtered references are formed from, and F on the errors.
  std::unique_ptr<BandPassFilter> x_weight_, e_weight_;
  Eigen::MatrixXd xf_hist_;
  Eigen::Index xf_pos_ = 0;
  Eigen::VectorXd xf_now_, e_now_;
};

// Builds the controller for a reference (N x r): validates the options, estimates the bound from
// the first options.bound_samples samples (always, so Describe() can show it, even when the step is
// given by options.mu > 0 or normalized), resolves the step (ResolveLmsStepSize) and sets the
// bound. Throws as EstimateLmsStepBound and the constructor.
std::unique_ptr<MultipleErrorLms> MakeMultipleErrorLms(
    const FirModel& plant_model, const Eigen::Ref<const Eigen::MatrixXd>& reference,
    const MeLmsOptions& options);

}  // namespace vibiso
