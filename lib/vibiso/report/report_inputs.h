// The inputs of `vibiso report`, read into plain structs: replay files (schema vibiso.replay),
// model files (vibiso.model) and feedforward files (vibiso.ff), docs/hdf5-schema.md sections 3-5.
//
// Only what the report shows is read: the metrics JSON, envelopes, repetitions and directions of
// a replay (small), and its time series (y, uncontrolled, u, u_command) only when asked, because
// per-run figures are drawn for the first few runs only (report_stage.h); the modes and tones of
// a model and its /evidence (a few MB at most), not its eta(k); the design summary of a feedforward
// file. Every file's SHA-256 and its own root provenance (command line, vibiso version, inputs) are
// recorded.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/ident/model_evidence.h"
#include "vibiso/ident/order_selection.h"

namespace vibiso {

enum class ReportInputKind { kReplay, kModel, kFeedforward };

// Who made an input and from what.
struct InputProvenance {
  std::string path;    // as given
  std::string sha256;  // of the file's bytes
  std::string schema;  // "vibiso.replay", ...
  int64_t schema_version = 0;
  std::string method;     // root attribute `method` ("" when absent)
  Provenance provenance;  // the file's own: vibiso_version, created_utc, command_line, inputs
};

// One mode of the identified A_p (one entry per conjugate pair: the member with z_imag >= 0).
struct ModeRow {
  double frequency_hz = 0.0;
  double damping_ratio = 0.0;     // may be <= 0 for a marginal or unstable disturbance mode
  double magnitude = 0.0;         // |z|, the pole radius (every method)
  double residue = std::nan("");  // clear box: the mode's residue magnitude (Mode::magnitude)
  bool disturbance = false;       // classified as a disturbance mode (damping below threshold)
};

struct ModelInput {
  InputProvenance file;
  double fs = 0.0;
  std::vector<std::string> output_names, input_names;
  int64_t order = 0;                        // clear box p; okid n; 0 for frf
  double damping_threshold = std::nan("");  // clear box: the one applied
  double suggested_threshold = std::nan("");
  std::vector<ModeRow> modes;  // sorted by frequency; clear box: from /clearbox/modes; okid: eig(A)
  std::vector<double> tone_hz, tone_se_hz;  // /clearbox/tones (refined), else disturbance modes
  std::vector<std::string> output_units, input_units;
  // /evidence (measured FRF vs model, free run on the validation part, residual whiteness) and
  // /order_selection (--order auto); absent when the file has none.
  std::optional<ModelEvidence> evidence;
  std::optional<OrderSelection> order_selection;
};

struct LqffInput {
  std::string model, model_description;
  bool discrete = false;
  std::vector<std::string> state_names, state_units;
  std::string input_name, input_unit, disturbance_name, disturbance_unit;
  Eigen::VectorXd K;                // (n,) feedback gain u = -K x
  std::vector<Eigen::VectorXd> Kf;  // Kf_0 .. Kf_R, (n,) each
  Eigen::VectorXd poles_real, poles_imag;
  Eigen::VectorXd bode_hz, bode_open_loop, bode_lqr, bode_lqr_ff;  // lqr_ff may be empty
  double dc_gain_reduction = std::nan("");
  double relative_residual = std::nan("");
};

// /prediction of fdcb and adjoint designs.
struct PredictionInput {
  Eigen::VectorXd frequencies_hz, spectral_radius, norm;  // (P,)
  Eigen::MatrixXd contraction;                            // (P, q)
  Eigen::MatrixXd plant_eigenvalues;                      // (P, q); empty for fdcb
};

struct FeedforwardInput {
  InputProvenance file;
  double fs = 0.0;
  std::vector<std::string> actuator_names, actuator_units, sensor_names, sensor_units;
  std::optional<LqffInput> lqff;
  std::optional<PredictionInput> prediction;
  // fdcb: lambda_i(G G^H) of the design's plant responses at its frequencies, descending,
  // computed here from /fdcb/plant_response_real, _imag (f x q).
  Eigen::VectorXd fdcb_frequencies_hz;
  Eigen::MatrixXd fdcb_plant_eigenvalues;
};

struct RepetitionsInput {
  int64_t repetition_samples = 0;
  int64_t repetitions_to_20db = -1;
  Eigen::VectorXd time_s, error_rms, uncontrolled_rms;  // (R,)
  Eigen::VectorXd frequencies_hz;                       // (f,)
  Eigen::MatrixXd tone_residual, tone_uncontrolled;     // (R, f)
  Eigen::VectorXd final_tone_attenuation_db;            // (f,)
};

struct DirectionInput {
  double frequency_hz = 0.0;
  Eigen::MatrixXd magnitude;  // (R, q): |c_i| per repetition along the predicted directions
  Eigen::VectorXd predicted_contraction, measured_contraction;  // (q,), NaN = not measured
  Eigen::VectorXd predicted_repetitions_to_20db, measured_repetitions_to_20db,
      observed_repetitions_to_20db;
  Eigen::VectorXd plant_eigenvalues;  // (q,) adjoint only, else empty
};

struct ReplaySeries {
  Eigen::MatrixXd y, uncontrolled;  // N x q
  Eigen::MatrixXd u, u_command;     // N x m
};

struct ReplayInput {
  InputProvenance file;
  std::string plant, status, controller;
  std::vector<std::string> notes;
  double fs = 0.0;
  int64_t samples = 0;
  std::vector<std::string> sensor_names, sensor_units, actuator_names, actuator_units;
  nlohmann::json metrics;  // /metrics attribute json (keys of `vibiso replay --json`)
  Eigen::VectorXd envelope_time_s, envelope_before, envelope_after;  // (B,)
  std::string envelope_unit;                                         // e.g. "V^2"
  std::optional<RepetitionsInput> repetitions;
  std::vector<DirectionInput> directions;
  // Actuator limits the replay applied (/actuator_limits, one per actuator, 0 = none): |u| <=
  // saturation (actuator unit) and |du/dt| <= rate_limit (unit / s). Empty for files written
  // before the group was added, which do not state them.
  Eigen::VectorXd saturation, rate_limit;
  std::optional<ReplaySeries> series;  // only when read with series = true
};

// The kind of a file from its root `schema` attribute. Throws InputError naming the file: missing,
// not HDF5, not a vibiso file, or a kind the report does not read (a log, ...), listing the
// accepted schemas.
ReportInputKind ClassifyReportInput(const std::string& path);

// Reader per kind. Throw InputError naming the file and dataset at fault.
ReplayInput ReadReplayInput(const std::string& path, bool series);
ModelInput ReadModelInput(const std::string& path);
FeedforwardInput ReadFeedforwardInput(const std::string& path);

}  // namespace vibiso
