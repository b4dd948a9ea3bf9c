// A feedforward design: everything a cancellation controller needs to run, independently of
// the model file it came from: the method, its resolved options, the controller's internal plant
// model (the FIR of filtered-x LMS, the disturbance-free ARX of the clear box), and the design
// figures (the step-size bound of eq. 7 of Agrawal & Chen 2004). Batch methods add their
// precomputed prediction. `vibiso synthesize` and `vibiso lqff` make one; files/feedforward_file.h
// stores it (schema vibiso.ff); `vibiso replay` runs the controller MakeController builds from it.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "vibiso/control/adaptive/adaptive_basis.h"
#include "vibiso/control/adaptive/me_lms.h"
#include "vibiso/control/adaptive/sine_cosine.h"
#include "vibiso/control/batch/adjoint_rc.h"
#include "vibiso/control/batch/frequency_domain_clear_box.h"
#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/control/batch/robust_convergence.h"
#include "vibiso/control/controller.h"
#include "vibiso/control/lq/lqff_controller.h"
#include "vibiso/core/log.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

enum class FeedforwardMethod {
  kMeLms,                    // "melms": multiple-error (filtered-x) LMS, Agrawal & Chen sec. 3.1
  kSineCosine,               // "sincos": clear box, sine/cosine basis, sec. 3.2.2
  kAdaptiveBasis,            // "basis": clear box, adaptive basis of delayed eta, sec. 3.2.3
  kFrequencyDomainClearBox,  // "fdcb": batch frequency-domain clear box, sec. 3.3 (eqs. 24-40)
  kAdjoint,                  // "adjoint": adjoint MIMO repetitive control, Hätönen et al. 2007
  kLqff,                     // "lqff": LQR + preview feedforward, Hampton et al. 1992
};
std::string ToString(FeedforwardMethod method);
// UsageError listing the names for an unknown one; `what` names the option ("--method").
FeedforwardMethod FeedforwardMethodFromString(const std::string& name, const std::string& what);

// The predicted repetition-to-repetition convergence at one frequency of a batch method
// (control/batch/learning_gain.h): the error iteration T = I - G L of the controller's model.
struct ConvergencePrediction {
  double frequency_hz = 0.0;
  IterationAnalysis iteration;
  Eigen::VectorXd plant_eigenvalues;  // adjoint: lambda_i(G G^H), the paper's Table 1; else empty
};

// lqff: the continuous (or discrete) design of `vibiso lqff` and its digital implementation.
struct LqffDesign {
  std::string model, model_description;      // plant/hampton_lq.h name and paragraph
  std::map<std::string, double> parameters;  // SI
  std::vector<std::string> state_names, state_units;
  std::string input_name, input_unit, disturbance_name, disturbance_unit;
  Eigen::MatrixXd A, B, E, W1, W3;  // the design model and weights
  bool discrete_design = false;     // DARE on the ZOH model instead of the CARE of eq. (33)
  Eigen::MatrixXd P, K;             // Riccati solution and feedback gain (u = -K x)
  std::vector<Eigen::MatrixXd> feedforward;  // Kf_r, r = 0..R (eq. 35)
  Eigen::VectorXcd poles;  // closed-loop eigenvalues of the design (s, or z if discrete)
  double relative_residual = 0.0, schur_relative_residual = 0.0;
  int newton_steps = 0;
  double dc_gain_reduction = 0.0;  // Table I's factor for this design (NaN when undefined)
  // Transmissibility |x_e / d| from wall to experiment (= acceleration ratio): open loop, LQR,
  // LQR + feedforward.
  Eigen::VectorXd bode_frequency_hz, bode_open_loop, bode_lqr, bode_lqr_ff;
  double process_noise = 0.0, input_noise = 0.0;  // the predictor's noise model
  Eigen::VectorXd sensor_noise;
  LqffControllerData controller;
};

// melms: the controller's plant model C (J taps, q x m) after any deliberate model error, the
// resolved step and, when a design log was given, eq. (7)'s bound on its reference.
struct MeLmsDesign {
  FirModel plant_fir;
  std::string plant_fir_source;  // which model it was made from, for people
  double model_scale = 1.0;      // deliberate model error applied (control/plant_fir.h)
  int model_delay = 0;           // samples
  MeLmsOptions options;
  double mu = 0.0;                                            // resolved (ResolveLmsStepSize)
  std::optional<LmsStepBound> bound;                          // unset: no design log was given
  std::string bound_log;                                      // that log's path
  std::vector<std::string> reference_names, reference_units;  // r
};

// sincos: the disturbance-free ARX (eq. 15) the controller computes eta with, and its options.
struct SineCosineDesign {
  ArxModel disturbance_free;
  SineCosineOptions options;
};

// basis: the disturbance-free ARX (eq. 15) and the adaptive basis of eq. (19).
struct AdaptiveBasisDesign {
  ArxModel disturbance_free;
  AdaptiveBasisOptions options;
};

// fdcb: the model's response G_i at the controlled frequencies (f, q x m) and the options.
struct FrequencyDomainClearBoxDesign {
  std::vector<Eigen::MatrixXcd> plant_response;  // after any deliberate model error
  std::string plant_response_source;
  // The deliberate model error applied to plant_response (for the summary; not in the file).
  double model_scale = 1.0;
  int model_delay = 0;  // samples
  FrequencyDomainClearBoxOptions options;
};

// adjoint: the controller's G (J taps) after any deliberate model error, the options, eq. (8).
struct AdjointRcDesign {
  FirModel plant_fir;
  std::string plant_fir_source;
  double model_scale = 1.0;
  int model_delay = 0;  // samples
  AdjointRcOptions options;
  std::optional<Proposition1Check> proposition1;  // unset when the file holds none
};

// One method's part of a design; the alternatives are in FeedforwardMethod's order.
using FeedforwardMethodDesign =
    std::variant<MeLmsDesign, SineCosineDesign, AdaptiveBasisDesign, FrequencyDomainClearBoxDesign,
                 AdjointRcDesign, LqffDesign>;

struct FeedforwardDesign {
  double fs = 0.0;                                          // Hz
  std::vector<std::string> actuator_names, actuator_units;  // m
  std::vector<std::string> sensor_names, sensor_units;      // q
  std::string model_method;  // the model file's method ("clearbox", "okid", "frf", "hampton")
  FeedforwardMethodDesign method_design;
  // fdcb / adjoint: the predicted convergence at each controlled (fdcb) or disturbance (adjoint)
  // frequency; empty for the others.
  std::vector<ConvergencePrediction> predictions;
  // fdcb / adjoint: robust convergence of the chosen gain under the measured model error, at each
  // frequency where the model file holds a measured response (control/batch/robust_convergence.h);
  // empty otherwise. robust_source says what the measurement is, for people.
  std::vector<RobustFrequency> robust;
  std::string robust_source;
  Provenance provenance;

  // The method method_design holds.
  FeedforwardMethod method() const { return static_cast<FeedforwardMethod>(method_design.index()); }
};

// The controller a design describes, ready to run from rest. Throws as the controllers'
// constructors.
std::unique_ptr<FeedforwardController> MakeController(const FeedforwardDesign& design);

}  // namespace vibiso
