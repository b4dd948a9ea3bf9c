// Simulating a scenario into a Log (in memory; stages/simulate_stage.h writes it).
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

}  // namespace vibiso
