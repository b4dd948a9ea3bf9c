// `vibiso simulate` as one library entry point: resolves a built-in or file scenario with the
// command line's overrides (files/scenario_file.h), simulates it (scenario/simulate_scenario.h)
// and writes the log (files/log_file.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/scenario/scenario.h"

namespace vibiso {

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
