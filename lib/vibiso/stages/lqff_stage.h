// `vibiso lqff` as one library entry point: design the LQR + preview feedforward controller of
// Hampton et al. 1992 for one of the paper's five models (plant/hampton_lq.h), evaluate it
// (closed-loop poles, CARE residual, DC gain reduction, transmissibility Bode curves) and write a
// feedforward file (method "lqff", docs/hdf5-schema.md section 4) that `vibiso replay` runs; or
// reproduce Table I.
//
// Design (control/lq/lq_preview.h): W1 from the paper's weights (HamptonLqStateWeight), W3 = w3;
// continuous CARE (eq. 33) and the preview gains of eq. (35) up to --derivatives R, or with
// --discrete the DARE design of the zero-order-hold model at fs (Q = W1 dt, R = W3 dt, r = 0).
// Digital implementation at fs (control/lq/lqff_controller.h): the ZOH model, and a steady-state
// Kalman predictor of the state from the experiment-acceleration and relative-position sensors
// (the filter DARE with process noise sigma_w^2 Ed Ed' + sigma_u^2 Bd Bd' and sensor noise
// sigma_y^2 I). The sampled closed loop (Ad - Bd K) must be stable at fs, else NumericalError
// suggesting --discrete or a higher rate.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/control/lq/lq_table1.h"
#include "vibiso/plant/plant_model.h"

namespace vibiso {

// The digital controller's rate without --fs or --log, Hz: the sdof-microgravity scenario's.
inline constexpr double kLqffDefaultFs = 50.0;
// Sensor noise RMS for the state predictor without --sensor-noise or a log's truth.
inline constexpr double kLqffDefaultSensorNoise = 1e-6;

struct LqffRequest {
  std::string model = "sdof";  // a HamptonLqModelNames() entry
  ParamMap parameters;         // model parameter overrides (SI)
  // Weights (plant/hampton_lq.h): unset = the model's defaults.
  std::optional<double> w11, w22, w3, rho;
  std::vector<double> w1_diagonal;  // the whole diagonal of W1 instead
  bool paper_units = false;         // weights given per ft^2 (the paper's units), not per m^2
  int derivatives = 0;              // R >= 0 (continuous designs)
  bool discrete = false;
  // Implement the LQR feedback alone (feedforward gains zeroed), for the comparison the paper
  // makes; the design file still records the feedforward gains.
  bool feedback_only = false;
  std::optional<double> fs;     // Hz; else the log's, else 50 Hz (sdof-microgravity's rate)
  std::string log;              // optional: a log to take fs, the sensor names and noise from
  double process_noise = 1e-6;  // sigma_w, in w's unit (m/s^2 for acceleration disturbances)
  double input_noise = 1e-6;    // sigma_u, in the design input's unit
  std::optional<double>
      sensor_noise;  // sigma_y per sensor; else the log's truth noise RMS, else 1e-6
  double bode_lo_hz = 1e-4, bode_hi_hz = 10.0;
  int bode_points = 200;
  std::string output;      // -o design.h5 (may be empty with table1)
  bool table1 = false;     // reproduce Table I instead of designing
  std::string table1_csv;  // --table1 -o table.csv
  std::string command_line;
};

struct LqffSummary {
  std::string model, output;
  bool discrete = false;
  double fs = 0.0;
  Eigen::MatrixXd K;                         // m x n
  std::vector<Eigen::MatrixXd> feedforward;  // Kf_r
  Eigen::VectorXd feedforward_on_w;          // g_r = Kf_r E
  Eigen::VectorXcd poles, sampled_poles;     // continuous (or z for discrete) and z at fs
  double relative_residual = 0.0, schur_relative_residual = 0.0;
  int newton_steps = 0;
  double eigenvector_difference = 0.0;
  double dc_gain_reduction = 0.0;         // NaN when the model's DC gain is zero
  double observer_spectral_radius = 0.0;  // of Ad - L Cy
  std::vector<std::string> state_names;
  std::vector<std::string> notes;
  std::vector<Table1Entry> table1;  // --table1
  double table1_worst_relative_error = 0.0;
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

LqffSummary RunLqff(const LqffRequest& request);

}  // namespace vibiso
