// Model order chosen by validation (`vibiso identify --order auto`).
//
// Each candidate order is fitted on the estimation part of the record and run on the validation
// part. The choice:
//   score_c   the mean over outputs of the free-run fit % on the validation part (for an
//             output-only record, whose AR free run is only a free response decaying to zero,
//             the one-step fit % instead)
//   eligible  the plant part of the model is stable (spectral radius < 1), its free run did not
//             diverge and its score is finite: an unstable model is never chosen
//   AIC       Akaike's information criterion on the estimation part,
//               AIC = N_e sum_c ln(sigma_c^2) + 2 d
//             with sigma_c^2 the variance of output c's one-step residual there, d the number of
//             estimated parameters and N_e the equations (Ljung, System Identification, 2nd ed.,
//             eq. 16.33 with ln det Sigma replaced by the sum of the residual variances' logs:
//             exact when the residuals are uncorrelated across outputs)
// Among the eligible candidates whose score is within kOrderTiePct of the best, the one with the
// lowest AIC wins: the simplest model that validates as well as the best one. One-step fits of
// 94-100 % are common for bad models (the measured outputs do most of the predicting), which is
// why the free run, not the one-step fit, decides.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/ident/validation.h"

namespace vibiso {

// Validation scores this close (percentage points) to the best are ties, decided by AIC: fit
// differences below a point are within what the validation part's own noise moves them.
inline constexpr double kOrderTiePct = 1.0;

struct OrderCandidate {
  int order = 0;                     // ARX order p, or state-space order n
  int parameters = 0;                // d
  Eigen::VectorXd free_run_fit_pct;  // per output, validation part (NaN when diverged)
  Eigen::VectorXd one_step_fit_pct;  // per output, validation part
  double score_pct = 0.0;            // as above
  double aic = 0.0;                  // as above
  double spectral_radius = 0.0;      // of the plant part
  bool diverged = false;             // the validation free run diverged
  bool eligible = false;
  bool chosen = false;
  std::string failure;  // why the fit failed ("" = it did not), e.g. singular
};

struct OrderSelection {
  std::string what;             // "ARX order p" / "state-space order n"
  std::string criterion;        // one line, for people
  bool one_step_score = false;  // output-only: scored by the one-step fit
  std::vector<OrderCandidate> candidates;
  int chosen = 0;  // the chosen order
};

// AIC above from the one-step residual RMS of each output over `equations` samples (NaN when a
// residual is exactly zero: a perfect fit has no finite AIC).
double Aic(const Eigen::VectorXd& residual_rms, Eigen::Index equations, int parameters);

// The residual RMS of each output implied by one-step fits % over y (N x q, the samples they
// were computed over): |e_c| = (1 - fit_c / 100) |y_c - mean y_c|.
Eigen::VectorXd ResidualRmsFromFit(const Eigen::VectorXd& fit_pct,
                                   const Eigen::Ref<const Eigen::MatrixXd>& y);

// Fills score_pct and eligible of every candidate and marks the chosen one. Throws
// NumericalError, listing why, when no candidate is eligible.
void ChooseOrder(OrderSelection* selection);

}  // namespace vibiso
