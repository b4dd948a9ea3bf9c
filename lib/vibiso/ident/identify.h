// The identify stage: one options struct in, one result struct out (DESIGN.md, "Shape of a
// stage"). Composes the free functions of ident/ and dsp/ into the three methods of
// `vibiso identify`:
//
//   clearbox  disturbance-corrupted ARX (eqs. 9-10) -> observable canonical form (11-12) -> modes
//             (13-14) -> disturbance modes by damping -> disturbance-free ARX (15) -> eta (16);
//             tone refinement (Ceres) of each disturbance on eta; validation of the corrupted
//             ARX. Works output-only (m = 0): the ARX is then an AR model and the disturbances
//             are its undamped modes.
//   okid      OKID/ERA state space with observer gain; validation of the observer and free run.
//   n4sid     subspace identification (PO-MOESP A, C; output-error B, D; Kalman gain K), MIMO;
//             validation of the Kalman predictor and free run (ident/subspace.h).
//   frf       Welch H1 FRF with multiple coherence, and a J-tap FIR model from it; validation
//             of the FIR free run.
//
// See docs/algorithms.md for the maths and docs/cli.md for `vibiso identify`.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/fields.h"
#include "vibiso/core/log.h"
#include "vibiso/core/signals.h"
#include "vibiso/core/state_space.h"
#include "vibiso/dsp/channel_stats.h"
#include "vibiso/dsp/detrend.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/dsp/frf.h"
#include "vibiso/dsp/known_tones.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/disturbance_free.h"
#include "vibiso/ident/frequency_points.h"
#include "vibiso/ident/model_evidence.h"
#include "vibiso/ident/modes.h"
#include "vibiso/ident/okid.h"
#include "vibiso/ident/order_selection.h"
#include "vibiso/ident/subspace.h"
#include "vibiso/ident/tone_fit.h"
#include "vibiso/ident/validation.h"

namespace vibiso {

enum class IdentifyMethod { kClearBox, kOkid, kFrf, kN4sid };

// "clearbox", "okid", "frf", "n4sid".
std::string ToString(IdentifyMethod method);
// Inverse of ToString; UsageError naming `option` and the accepted names otherwise.
IdentifyMethod IdentifyMethodFromString(const std::string& name, const std::string& option);
std::string ToString(ArxSolver solver);  // "cholesky", "qr", "auto"
ArxSolver ArxSolverFromString(const std::string& name, const std::string& option);
template <>
struct EnumCount<IdentifyMethod> : std::integral_constant<int, 4> {};
template <>
struct EnumCount<ArxSolver> : std::integral_constant<int, 3> {};

struct IdentifyOptions {
  IdentifyMethod method = IdentifyMethod::kClearBox;

  // Preprocessing (dsp/detrend.h): the trend is fitted on the estimation part of u and y and
  // removed from the whole record before any method runs; the model file records it.
  DetrendKind detrend = DetrendKind::kMean;
  // Estimation and validation parts, "T0:T1" in s from the record's start (a side may be empty:
  // the record's start / end). estimate "" = the whole record (the first 2/3 with --order auto);
  // validate_on "" = the estimation part (the rest of the record with --order auto).
  std::string estimate, validate_on;
  // Zero-phase high-pass cut-off applied to every u and y channel after detrending
  // (dsp/highpass.h), Hz, in (0, fs/2); 0 = off.
  double highpass_hz = 0.0;
  // okid, n4sid, frf: the frequencies of a periodic disturbance (Hz, each in (0, fs/2)), fitted as
  // tones on the estimation part of u and y after detrending and removed from the whole record
  // (dsp/known_tones.h) before the method runs. A method without a disturbance model takes an
  // unmodelled periodic disturbance for part of the plant: OKID's observer regression predicts
  // it from past outputs, which puts nearly cancelling pole-zero pairs on the unit circle at its
  // frequencies and leaves the plant's response there, where a cancellation controller needs
  // it, undetermined (docs/algorithms-okid.md, "Periodic disturbances"). The clear box models
  // the disturbance itself and refuses this option. Empty = none.
  std::vector<double> disturbance_frequencies_hz;
  // Write a model whose plant part is unstable (spectral radius >= 1) instead of failing.
  bool allow_unstable = false;

  // clearbox: ARX order p >= 1; 0 = the smallest p of eq. (10), p >= (n + 2 f + 1) / q, from
  // plant_order_bound (n) and tone_bound (f). eq. (10) is a lower bound: close, low-frequency
  // tones in oversampled, noisy data need a much higher p (the paper: "the accuracy of the
  // identified frequency improves as p increases"; docs/algorithms.md shows uqp-five-tones).
  // okid: the observer order p (0 = automatic from plant_order_bound).
  int order = 0;
  int plant_order_bound = 0;  // n >= 1, needed when order == 0
  // --order auto (ident/order_selection.h): clearbox chooses the ARX order p, okid the ERA model
  // order n (its observer order then follows from the largest candidate), each from 1 to
  // max_order (0 = automatic: clearbox 2 x the eq. (10) order when plant_order_bound is given,
  // else 20; okid plant_order_bound, else 10), fewer when the estimation part cannot support
  // them. The estimation part defaults to the first 2/3 of the record, the validation part to
  // the rest.
  bool automatic_order = false;
  int max_order = 0;
  // clearbox: the input part of the ARX (ArxOptions::input_order, input_delay; arx.h): nb
  // (0 = the order) and the input delay nk >= 1; automatic_delay chooses nk in 1 .. 10 by the
  // lowest one-step residual on the estimation part (every nk has the same parameter count).
  int input_order = 0;
  int input_delay = 1;
  bool automatic_delay = false;
  int tone_bound = 0;  // f >= 0
  // Modes with damping ratio below this are disturbances, (0, 1]. Default 1 %.
  double damping_threshold = 0.01;
  // Use the largest-gap suggestion (modes.h) instead of damping_threshold when there is one.
  bool automatic_threshold = false;
  ArxSolver solver = ArxSolver::kAuto;
  // Refine each detected tone (frequency, per-channel amplitude and phase, bias) on eta.
  bool refine_tones = true;
  ToneFitOptions tone_fit;

  // okid: ERA model order n (0 = from the Hankel singular values); n4sid: the state order n
  // (0 = from the subspace singular values, at most plant_order_bound when that is given).
  int model_order = 0;
  // n4sid: block rows s >= 2 (past and future horizon, samples).
  int block_rows = 15;

  // frf: Welch options, and the FIR length J (0 = segment_length / 2).
  WelchOptions welch;
  int fir_taps = 0;

  int whiteness_lags = 25;  // residual autocorrelation lags checked, >= 1

  // Checks ranges; on failure sets *why naming the option (CLI spelling) and returns false.
  bool IsValid(std::string* why) const;

  // The field list (core/fields.h): the keys of a study file's [identify] table, the provenance
  // written into model files and the options of `vibiso identify --json`.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("method", &method, {"", "clearbox, okid, frf or n4sid"});
    a->Visit("detrend", &detrend, {"", "none, mean or linear, fitted on the estimation part"});
    a->Visit("estimate", &estimate, {"s", "estimation part T0:T1; empty = whole record"});
    a->Visit("validate_on", &validate_on, {"s", "validation part T0:T1; empty = estimation part"});
    a->Visit("highpass_hz", &highpass_hz,
             {"Hz", "zero-phase high-pass cut-off after detrending; 0 = off", AtLeast(0)});
    a->Visit("disturbance_frequencies_hz", &disturbance_frequencies_hz,
             {"Hz", "okid, n4sid, frf: disturbance tones removed from u and y first", Above(0)});
    a->Visit("allow_unstable", &allow_unstable, {"", "write an unstable plant model anyway"});
    a->Visit(
        "order", IntegerOrAuto{&order, &automatic_order},
        {"", "clear box ARX order p / OKID observer order; 0 = from eq. (10); auto = by validation",
         AtLeast(0)});
    a->Visit("input_order", &input_order,
             {"", "clearbox: ARX input order nb; 0 = the ARX order", AtLeast(0)});
    a->Visit("input_delay", IntegerOrAuto{&input_delay, &automatic_delay},
             {"samples", "clearbox: ARX input delay nk, or auto", AtLeast(1)});
    a->Visit("max_order", &max_order,
             {"", "largest order --order auto tries; 0 = automatic", AtLeast(0)});
    a->Visit("plant_order", &plant_order_bound,
             {"", "upper bound n on the plant order, for eq. (10)", AtLeast(0)});
    a->Visit("tones", &tone_bound, {"", "upper bound f on the number of tones", AtLeast(0)});
    a->Visit("damping_threshold", NumberOrAuto{&damping_threshold, &automatic_threshold},
             {"", "modes below this damping ratio are disturbances, or auto (largest gap)",
              FieldRange{0.0, 1.0, true, false}});
    a->Visit("solver", &solver, {"", "ARX least squares: auto, cholesky or qr"});
    a->Visit("refine_tones", &refine_tones, {"", "refine each tone on eta (Ceres)"});
    a->Visit("tone_max_iterations", &tone_fit.max_iterations,
             {"", "tone refinement iterations", AtLeast(1)});
    a->Visit("model_order", &model_order,
             {"", "OKID / n4sid: state order n; 0 = from the singular-value gap", AtLeast(0)});
    a->Visit("block_rows", &block_rows,
             {"samples", "n4sid: block rows s (past and future horizon)", AtLeast(2)});
    a->Visit("segment_length", &welch.segment_length,
             {"samples", "frf: Welch segment; 0 = automatic", AtLeast(0)});
    a->Visit("overlap", &welch.overlap,
             {"", "frf: Welch segment overlap", FieldRange{0.0, 1.0, false, true}});
    a->Visit("window", &welch.window, {"", "frf: Welch window"});
    a->Visit("remove_mean", &welch.remove_mean, {"", "frf: remove each segment's mean"});
    a->Visit("fir_taps", &fir_taps, {"samples", "frf: FIR length J; 0 = segment / 2", AtLeast(0)});
    a->Visit("whiteness_lags", &whiteness_lags,
             {"", "residual autocorrelation lags checked", AtLeast(1)});
  }
};

// Disturbance tones at the sensors, from the tone fit on eta: eta = Abar(q) d with
// Abar(z) = I - sum alpha_bar_i z^-i, so a tone's complex amplitude vector at the sensors is
// d_t = Abar(e^{i w_t})^-1 eta_t (w_t = 2 pi f_t / fs).
struct SensorTone {
  double frequency_hz = 0.0;
  Eigen::VectorXd amplitude;  // q, output units
  Eigen::VectorXd phase_rad;  // q, at log sample 0
};

// What was done to the log before identification, and what the raw record looked like.
struct IdentifyPreprocessing {
  DetrendKind detrend = DetrendKind::kNone;
  Trend u_trend, y_trend;    // removed from the whole record (time origin at its sample 0)
  double highpass_hz = 0.0;  // the zero-phase high-pass applied after it (0 = none)
  // The disturbance tones removed after that (options.disturbance_frequencies_hz; none = empty),
  // fitted on the estimation part, phasors referred to record sample 0.
  KnownTones u_tones, y_tones;
  // Estimation and validation parts, record samples [first, first + count).
  Eigen::Index estimate_first = 0, estimate_count = 0;
  Eigen::Index validate_first = 0, validate_count = 0;
  std::vector<ChannelStats> u_stats, y_stats;  // of the raw record
};

struct ClearBoxResult {
  ArxFit corrupted;                       // alpha, beta of eq. (9), residual, condition, solver
  int order_from_eq10 = 0;                // the eq. (10) bound (0 when it could not be computed)
  ModalDecomposition modes;               // every mode of A_p, disturbance flag applied
  DisturbanceFreeModel disturbance_free;  // alpha_bar, beta_bar (eq. 15), reduced model
  Signals eta;                            // eq. (16), (N - p) x q on the estimation part
  Eigen::Index eta_first_sample = 0;      // eta row j is record sample eta_first_sample + j
  std::optional<ToneFitResult> tones;     // refine_tones and at least one disturbance
  std::vector<SensorTone> sensor_tones;   // the fitted tones referred to the sensors
  Validation validation;                  // of the corrupted ARX on the validation part
  double plant_spectral_radius = 0.0;     // largest |z| of the modes kept (PlantSpectralRadius)
};

struct OkidStageResult {
  OkidResult okid;
  ModalDecomposition modes;  // of the ERA model's A (frequencies and damping for the summary)
  Validation validation;
};

struct SubspaceStageResult {
  SubspaceResult subspace;
  ModalDecomposition modes;  // of the model's A (frequencies and damping for the summary)
  Validation validation;     // Kalman predictor (one-step) and free run
};

struct FrfStageResult {
  FrfEstimate frf;
  FirModel fir;
  // The FIR model's free run from rest on the log. An FIR model has no output feedback, so its
  // one-step prediction is its free run: one_step_fit_pct repeats free_run_fit_pct.
  Validation validation;
};

// A time-domain model's response against the frequency-domain estimate at the controlled
// frequencies (ident/frequency_points.h), one entry per frequency.
struct FrequencyPointComparison {
  std::string model;                     // "disturbance-free ARX", "state space", "FIR"
  std::vector<double> relative_error;    // ||G_model - G_fd||_F / ||G_fd||_F
  std::vector<double> normalised_error;  // max over entries of |G_model - G_fd| / se
};

// The identified model checked on a second log (--validate).
struct CrossValidation {
  std::string path;
  Validation validation;
};

struct IdentifyResult {
  IdentifyMethod method = IdentifyMethod::kClearBox;
  IdentifyOptions options;  // as used (automatic choices resolved where they are options)
  double fs = 0.0;
  Eigen::Index samples = 0;
  std::vector<std::string> input_names, input_units, output_names, output_units;
  std::optional<ClearBoxResult> clearbox;
  std::optional<OkidStageResult> okid;
  std::optional<FrfStageResult> frf;
  std::optional<SubspaceStageResult> subspace;
  std::optional<CrossValidation> cross_validation;
  IdentifyPreprocessing preprocessing;
  std::optional<OrderSelection> order_selection;  // --order auto
  // Measured FRF vs the model's, free run vs measurement on the validation part, residual
  // autocorrelation (ident/model_evidence.h); set by Identify.
  std::optional<ModelEvidence> evidence;
  // The plant's response at the controlled frequencies from the log's spectra (Agrawal & Chen
  // ref. [15]; ident/frequency_points.h) and each model's distance from it: set by
  // AddFrequencyPoints (the identify stage), absent otherwise.
  std::optional<FrequencyPointEstimate> frequency_points;
  std::vector<FrequencyPointComparison> frequency_point_comparison;
  // Spectral radius of the identified plant model (disturbance modes excluded; 0 for an FIR), and
  // whether it is >= 1. An unstable plant fails Identify unless options.allow_unstable.
  double plant_spectral_radius = 0.0;
  bool unstable = false;
  std::vector<std::string> notes;  // warnings for people, one line each

  // The console summary: the mode table (like the paper's Fig. 5), tones, fit figures.
  std::string BriefReport() const;
  // The documented --json summary (docs/cli.md, "identify").
  nlohmann::json ToJson() const;
};

// Runs options.method on the log's u and y: detrends (options.detrend, fitted on the estimation
// part), fits on the estimation part and validates on the validation part. Notes warn of
// offsets, drift, clipping and constant channels in the raw record. Throws UsageError for invalid
// options or a part outside the record, InputError for data the method cannot use (no inputs
// for okid/frf, too few samples for the order), NumericalError for a singular regressor, a
// failed decomposition, or an unstable plant model without options.allow_unstable. `progress`: draw
// stage progress on stderr (only if it is a terminal).
IdentifyResult Identify(const Log& log, const IdentifyOptions& options, bool progress = false);

// The largest working arrays Identify would allocate for a log of n samples with m inputs and q
// outputs, in bytes, and the option that sets them (for the up-front check of core/resources.h):
// clearbox the ARX Gram (r x r, r = na q + nb m) and its factor, plus the (N - p) x r regressor
// when the solver may take QR; okid the observer regression's Gram (r = p (m + q) + m); n4sid the
// Gram of the 2 s (m + q) stacked lags; frf the Welch cross-spectra ((m + q)^2 x (L / 2 + 1)
// complex). An estimate of the dominant terms, not of every allocation. 0 bytes when the record
// is too short for the orders: the method refuses that itself, with the more precise message.
struct IdentifyMemoryEstimate {
  double bytes = 0.0;
  std::string what;    // "--order 5000 (ARX, r = 50000 regressors, 40000 samples)"
  std::string advice;  // "lower --order"
};
IdentifyMemoryEstimate EstimateIdentifyMemory(const IdentifyOptions& options, Eigen::Index m,
                                              Eigen::Index q, Eigen::Index n);

// Estimates the plant's response at `frequencies_hz` (empty: the clear box's fitted tones; none:
// nothing is done) on the estimation part of `log` (EstimateFrequencyPoints) and compares every
// model the result holds with it. With `given` false (the tones), an estimate the record cannot
// support (no inputs, too short, an input without power there) is a note in result->notes;
// with `given` true it throws what EstimateFrequencyPoints throws.
void AddFrequencyPoints(const Log& log, const std::vector<double>& frequencies_hz, bool given,
                        IdentifyResult* result);

// Validates result's model on another log with the same channels (InputError otherwise) and
// stores it in result->cross_validation under `path`.
void CrossValidate(const Log& other, const std::string& path, IdentifyResult* result);

}  // namespace vibiso
