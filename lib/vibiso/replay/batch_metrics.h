// The batch repetitive methods' metrics of one replay (fdcb, adjoint: the controllers with
// RepetitionSamples() = R > 0): the per-repetition metrics and, for each predicted frequency, the
// measured decay along the predicted directions (replay/repetition_metrics.h; Hätönen et al.
// 2007, eq. 20 and Table 1).
//
// The decay fit stops at a noise floor: with the sensor noise n known (simulated logs), the floor
// is kNoiseFloorFactor times the largest mean (over repetitions) projection of n's own phasors
// onto the directions, so the points the noise dominates are left out; 0 without noise.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "vibiso/replay/repetition_metrics.h"

namespace vibiso {

// "A few" phasor spreads of the noise (repetition_metrics.h, MeasureDirectionDecay).
inline constexpr double kNoiseFloorFactor = 3.0;

struct BatchMetrics {
  std::optional<RepetitionMetrics> repetitions;  // unset for R <= 0 or fewer than R samples
  std::vector<DirectionDecay> directions;        // one per prediction, skipping repetition 0
};

// y, y0: N x q controlled and uncontrolled sensors at fs Hz; noise: N x q sensor noise inside y0,
// or empty (any other row count counts as none); R the repetition length in samples (<= 0: not a
// batch method, nothing is computed). The tones are the predictions' frequencies. Throws as
// ComputeRepetitionMetrics and MeasureDirectionDecay.
BatchMetrics ComputeBatchMetrics(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                 const Eigen::Ref<const Eigen::MatrixXd>& y0,
                                 const Eigen::Ref<const Eigen::MatrixXd>& noise, double fs,
                                 Eigen::Index repetition_samples,
                                 const std::vector<DirectionPrediction>& predictions);

}  // namespace vibiso
