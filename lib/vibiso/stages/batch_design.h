// The design half of `vibiso synthesize` for the batch methods (stages/synthesize_stage.h):
// resolves a request and a model file into the feedforward design of the frequency-domain clear
// box (fdcb) or of adjoint repetitive control (adjoint), with the predicted convergence.
//
//   fdcb     frequencies: --frequencies, else the model's fitted tones (the clear box's
//            identified disturbance frequencies, Ceres-refined). G_i from the model's okid state
//            space, else the clear box's disturbance-free ARX, else the frf FIR (--plant picks);
//            deliberate model error G_i x scale e^{-i w_i delay}. Batch and settle resolved by
//            the controller (whole periods where possible) and recorded. Prediction:
//            AnalyseIteration(G_i, L_i) per frequency.
//   adjoint  the plant FIR of J taps (default N) from okid, else the clear box's disturbance-free
//            ARX, else the frf FIR (whose taps hold the disturbance's own ringing: H1 at a bin
//            the tone dominates is unreliable);
//            the period N from --period, else fs / f0 with f0 the lowest disturbance frequency
//            (every frequency a harmonic of it, N whole); b from --adjoint-gain, else
//            gain_fraction (0.5) / sup_w sigma_max(G)^2 (eq. 8's bound). Prediction per
//            disturbance frequency: eigenvalues of G G^H (Table 1) and |1 - b lambda_i| per
//            period. A b that the prediction says diverges (|1 - b lambda_i| >= 1) is refused
//            unless force_gain.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vibiso/files/feedforward_file.h"
#include "vibiso/files/model_file.h"
#include "vibiso/stages/synthesize_stage.h"

namespace vibiso {

// Throw UsageError for bad options, InputError for what the model file lacks.
void DesignFrequencyDomainClearBox(const SynthesizeRequest& request, const ModelFile& model,
                                   FeedforwardDesign* design, std::vector<std::string>* notes);
void DesignAdjointRc(const SynthesizeRequest& request, const ModelFile& model,
                     FeedforwardDesign* design, std::vector<std::string>* notes);

// The predicted convergence for people: one block per frequency, one line per direction
// (lambda_i(G G^H) for the adjoint law, contraction per repetition, repetitions to -20 / -40 dB).
std::string PredictionTable(const FeedforwardDesign& design);
// The same as JSON (an array, one object per frequency; infinities as null).
nlohmann::json PredictionJson(const FeedforwardDesign& design);
// The robust-convergence verdict for people (design.robust; "" when empty): per frequency one
// line "robust at <f> Hz: <verdict>; ..." and one per direction (DescribeRobustDirection).
std::string RobustTable(const FeedforwardDesign& design);
// The same as JSON (an array, one object per frequency, keys robust_verdict, directions, ...).
nlohmann::json RobustJson(const FeedforwardDesign& design);
// The batch method's resolved options as JSON (fdcb or adjoint; empty for the others).
nlohmann::json BatchDesignJson(const FeedforwardDesign& design);

// "v" (every one of m entries) or "v1,...,vm", each > 0: the actuator limits. UsageError naming
// `what` otherwise.
Eigen::VectorXd ParseActuatorValues(const std::string& text, Eigen::Index m,
                                    const std::string& what);

}  // namespace vibiso
