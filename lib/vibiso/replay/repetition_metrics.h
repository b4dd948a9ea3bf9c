// Per-repetition metrics of a batch controller's replay (frequency-domain clear box, adjoint
// repetitive control): the error norm repetition by repetition (the paper's "cancelled by
// repetition 10", Agrawal & Chen 2004 Fig. 10), the residual of each controlled tone, and the
// measured decay of the error along the predicted convergence directions beside the prediction
// (Hätönen et al. 2007, eq. 20 and Table 1).
//
// Repetition r covers samples [r R, (r + 1) R) of the record (R = RepetitionSamples(), the
// controller's repetitions start at k = 0); only whole repetitions are used. Tone phasors come
// from dsp/tone_phasor.h over each whole repetition (so R should hold whole periods of the
// tones; otherwise the joint fit at the exact frequencies is used).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vibiso {

struct RepetitionMetrics {
  double fs = 0.0;
  int repetition_samples = 0;        // R
  int repetitions = 0;               // whole repetitions in the record
  Eigen::VectorXd time_s;            // repetitions: start time of each
  Eigen::VectorXd error_rms;         // repetitions: sqrt(mean over samples of sum over sensors y^2)
  Eigen::VectorXd uncontrolled_rms;  // repetitions: the same of y0
  std::vector<double> frequencies_hz;  // f controlled tones (may be empty)
  // repetitions x f: |Y_i|_2 over sensors of the phasor at f_i (sensor unit, amplitude)
  Eigen::MatrixXd tone_residual;
  Eigen::MatrixXd tone_uncontrolled;  // repetitions x f, the same of y0
  // f: 20 log10(tone_uncontrolled / tone_residual) over the last repetition, dB (+inf for a
  // residual of exactly 0)
  Eigen::VectorXd final_tone_attenuation_db;
  // The first repetition (0-based) from which error_rms stays at or below 0.1 x (-20 dB) the
  // first repetition's uncontrolled RMS to the end of the record; -1 if never.
  int repetitions_to_20db = -1;

  // Every field under its own name; vectors as arrays, matrices as one array per repetition;
  // non-finite numbers (an infinite attenuation, a NaN) as null.
  nlohmann::json ToJson() const;
};

// y, y0: N x q controlled and uncontrolled sensors at fs Hz. UsageError for fs <= 0, R < 1,
// fewer than one whole repetition or a tone the estimator cannot take (f outside (0, fs / 2),
// R < 2 f + 1); InputError for shapes that disagree or non-finite samples. Cost: two tone
// fits per repetition (FFT bins for synchronous R).
RepetitionMetrics ComputeRepetitionMetrics(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                           const Eigen::Ref<const Eigen::MatrixXd>& y0, double fs,
                                           int repetition_samples,
                                           const std::vector<double>& frequencies_hz);

// The predicted decay of one controlled frequency: the iteration's directions and contraction
// (control/learning_gain.h IterationAnalysis: directions W q x q, coordinates W^-1, contraction
// per direction) and, for the adjoint law, the eigenvalues of G G^H (Table 1).
struct DirectionPrediction {
  double frequency_hz = 0.0;
  Eigen::MatrixXcd coordinates;       // q x q: c = coordinates * E
  Eigen::VectorXd contraction;        // q, per repetition
  Eigen::VectorXd plant_eigenvalues;  // q, lambda_i(G G^H) (empty when not applicable)
};

struct DirectionDecay {
  double frequency_hz = 0.0;
  Eigen::MatrixXd magnitude;              // repetitions x q: |c_i| of the controlled error phasor
  Eigen::VectorXd predicted_contraction;  // q
  // q: the measured per-repetition factor, exp of the least-squares slope of ln |c_i| over
  // repetitions skip .. the last one before |c_i| first falls to `floor` or below (the noise);
  // NaN with fewer than 3 such repetitions.
  Eigen::VectorXd measured_contraction;
  // q: RepetitionsToReach(-20 dB) of the predicted and of the measured contraction.
  Eigen::VectorXd predicted_repetitions_to_20db, measured_repetitions_to_20db;
  // q: the first repetition r (0-based) with |c_i(r)| <= 0.1 |c_i(0)| in the record; NaN if
  // none.
  Eigen::VectorXd observed_repetitions_to_20db;
  Eigen::VectorXd plant_eigenvalues;  // q, as given
  nlohmann::json ToJson() const;
};

// Projects each repetition's error phasor at prediction.frequency_hz onto the predicted
// directions and fits the decay. y: N x q. `skip` repetitions are left out of the fit (the first
// one is uncontrolled); floor >= 0 in the sensor unit (e.g. the noise's phasor spread). Throws as
// ComputeRepetitionMetrics, and InputError when the prediction's sizes do not fit q, UsageError
// for skip < 0 or a negative / non-finite floor. Noise-free, a decay c_i(r) = mu_i^r c_i(0) is
// measured as |mu_i| to rounding (the fit is exact for a geometric sequence). With noise of
// phasor spread s along a direction, each point's ln |c_i| is off by about s / |c_i|, so set
// floor to a few s: the points near it dominate the error of the fitted factor.
DirectionDecay MeasureDirectionDecay(const Eigen::Ref<const Eigen::MatrixXd>& y, double fs,
                                     int repetition_samples, const DirectionPrediction& prediction,
                                     int skip = 1, double floor = 0.0);

}  // namespace vibiso
