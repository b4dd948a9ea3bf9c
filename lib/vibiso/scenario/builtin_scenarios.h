// Built-in scenarios: TOML text in the code, in the schema of docs/scenarios.md.
//
//   uqp-120hz          UQP, 120 Hz shaker tone, low-level PRBS on the struts, drive reference
//   uqp-varying        UQP, one tone that holds, ramps and holds (Agrawal & Chen Fig. 6 style)
//   uqp-five-tones     UQP, five constant tones 60-150 Hz, whole periods in 400-sample batches
//   naval-mount-60hz   naval mount, 60 Hz imbalance + 2 harmonics, tachometer reference
//   sdof-microgravity  Hampton et al. single mass, micro-g wall tones + broadband, 20 min
//   random-mimo-small  small random MIMO plant, short record (tests)
// docs/scenarios.md gives the reasoning behind every rate, amplitude and noise level.
#pragma once

#include <string>
#include <vector>

#include "vibiso/scenario/scenario.h"

namespace vibiso {

std::vector<std::string> BuiltinScenarioNames();

// The TOML text of a built-in scenario; UsageError listing the names for an unknown one.
const std::string& BuiltinScenarioText(const std::string& name);

}  // namespace vibiso
