// Simulating a scenario into a Log, and `vibiso simulate` as one library entry point.
//
// The plant is discretised by exact ZOH at dt = 1/fs (plant/c2d.h), u and w held over each
// sample. The system is linear, so the actuator part and the disturbance part are simulated
// separately, each from its own state, and summed:
//
//   y = G u  +  [ G_w w + sensor tones + sensor bias ]  +  sensor noise
//       (truth.plant on u, from rest at t = 0)   (truth.disturbance)      (truth.sensor_noise)
//
// so truth.disturbance is exactly what the disturbance adds at the sensors. With settle_s > 0 the
// disturbance path runs for settle_s before t = 0 (its state at t = 0 is steady); the actuator
// path always starts from rest. Simulation runs in blocks: only the output arrays are as long as
// the record, no per-sample allocation. Same scenario (and seed) -> bit-identical arrays.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/scenario/scenario.h"

namespace vibiso {

struct SimulateScenarioOptions {
  bool progress = false;           // draw a progress line on stderr (only if it is a terminal)
  std::int64_t block_rows = 4096;  // rows per simulation block, >= 1 (results do not depend on it)
};

// The simulated log: u (excitation), y, x (reference, if any), truth (disturbance, sensor noise,
// discrete plant, resolved scenario TOML, description). provenance.options holds the resolved
// TOML; the caller fills command_line and inputs.
Log SimulateScenario(const Scenario& scenario, const SimulateScenarioOptions& options = {});

// ---------------------------------------------------------------------------------------------
// vibiso simulate

struct SimulateRequest {
  std::string scenario;                 // built-in name, or a path (contains '/' or ends in .toml)
  std::vector<std::string> sets;        // --set key.path=value, applied in order
  std::optional<std::string> duration;  // --duration S: duration_s, applied after the sets
  std::optional<std::string> seed;      // --seed N: seed, applied after the sets
  std::string output;                   // -o log.h5
  int compression = 0;                  // --compression: deflate level 0 (off) .. 9
  std::string command_line;             // for provenance
  bool progress = true;
};

struct SimulateSummary {
  std::string scenario, plant, output;
  double fs_hz = 0.0;
  std::int64_t samples = 0;
  int actuators = 0, sensors = 0, references = 0;
  std::vector<std::string> sensor_names, sensor_units;
  Eigen::VectorXd y_rms, disturbance_rms;  // per sensor, in its unit
  std::string BriefReport() const;         // a few lines for people
};

// True when `scenario` names a file rather than a built-in scenario.
bool IsScenarioFile(const std::string& scenario);

// Resolves the scenario of a request (file or built-in, sets, --duration, --seed).
Scenario ResolveRequestScenario(const SimulateRequest& request);

// Resolves, checks the output path, simulates and writes the log atomically (WriteLog) with
// provenance (command line, resolved scenario, the scenario file's SHA-256). Throws vibiso::Error.
SimulateSummary RunSimulate(const SimulateRequest& request);

}  // namespace vibiso
