// `vibiso synthesize` as one library entry point: read the model file (and, for multiple-error
// LMS, the log whose reference sets the step size), set the controller up and write the
// feedforward file atomically with provenance.
//
//   melms   the plant FIR C of J taps from the model (okid state space, else the clear box's
//           disturbance-free ARX, else the frf FIR), optionally with a deliberate model error
//           (scale, delay); mu given, or a fraction of 1 / lambda_max of eq. (7) estimated on
//           --log's reference. A given mu at or above 1 / lambda_max is refused (UsageError)
//           unless force_mu; above the (more restrictive) trace bound it is noted.
//   sincos  the disturbance-free ARX; start frequencies from the model's fitted tones unless
//           given.
//   basis   the disturbance-free ARX; delays given or generated (eq. 20 guidelines checked).
//   fdcb    the model's frequency response at the controlled frequencies (given, else the
//           model's fitted tones), the learning law and the allocation (stages/batch_design.h).
//   adjoint the plant FIR (frf FIR by preference), the period N and the gain b with eq. (8)
//           checked and the per-direction convergence predicted (stages/batch_design.h).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/files/feedforward_file.h"
#include "vibiso/stages/model_plant.h"

namespace vibiso {

// adjoint: b as this fraction of eq. (8)'s bound 1 / sup sigma_max(G)^2 when neither --adjoint-gain
// nor --gain-fraction is given.
inline constexpr double kDefaultAdjointGainFraction = 0.5;
// melms: plant FIR taps J when --plant-taps is not given.
inline constexpr int kDefaultMeLmsPlantTaps = 64;

struct SynthesizeRequest {
  std::string model;                                     // MODEL.h5
  FeedforwardMethod method = FeedforwardMethod::kMeLms;  // --method (lqff is refused)
  std::string log;     // --log LOG.h5 ("" = none): the reference record for the LMS step bound
  std::string output;  // -o FF.h5
  // melms (unset = the option's default)
  std::optional<int> taps, plant_taps;
  std::optional<double> mu, mu_fraction, leakage, normalized_mu;
  bool normalized = false;
  std::optional<std::pair<double, double>> error_band;  // --error-band LO:HI, Hz
  std::optional<int> error_band_sections;
  bool force_mu = false;  // accept mu >= 1 / lambda_max (to study divergence)
  PlantModelChoice plant = PlantModelChoice::kAuto;  // which model C comes from
  double model_scale = 1.0;  // deliberate model error (control/plant_fir.h PerturbFir)
  int model_delay = 0;
  // sincos / basis
  std::vector<double> frequencies_hz;  // sincos start frequencies ("" = the model's tones)
  std::optional<double> forgetting, initial_covariance, update_interval_s;
  bool no_tracking = false;                   // sincos: keep the start frequencies
  std::optional<FrequencyEstimator> tracker;  // sincos: unset = periodogram (+ tone fit)
  std::vector<int> delays;                    // basis (empty = generated)
  std::optional<int> basis_count;             // basis N (unset = 2 f + 1)
  // fdcb (frequencies_hz above: the controlled frequencies; "" = the model's tones)
  std::optional<int> batch, settle;                      // samples
  std::optional<LearningLaw> law;                        // unset = phase; eq32: gamma, g0 = 1
  std::optional<double> learning_gain;                   // gamma
  std::optional<double> magnitude_floor;                 // g0 of eq. (32)
  std::optional<double> regularization;                  // eps of reginv
  std::optional<CancellationAllocationRule> allocation;  // unset = none
  std::optional<std::string> u_max;  // one value or m comma-separated, actuator unit
  // adjoint (frequencies_hz: the disturbance frequencies for the prediction; plant_taps: J)
  std::optional<int> period;            // N samples
  std::optional<double> adjoint_gain;   // b
  std::optional<double> gain_fraction;  // b as this fraction of eq. (8)'s bound (default 0.5)
  std::optional<AdjointForm> form;      // unset = causal
  bool force_gain = false;              // accept a b the prediction says diverges

  std::string command_line;
  bool progress = true;
};

struct SynthesizeSummary {
  FeedforwardDesign design;
  std::string output;
  std::string description;         // the controller's Describe()
  std::vector<std::string> notes;  // warnings for people, one line each
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

// Resolves the request into a design without writing anything. Throws vibiso::Error.
FeedforwardDesign DesignFeedforward(const SynthesizeRequest& request,
                                    std::vector<std::string>* notes);
// Runs the stage: design, then write the file. Throws vibiso::Error; writes nothing on failure.
SynthesizeSummary RunSynthesize(const SynthesizeRequest& request);

}  // namespace vibiso
