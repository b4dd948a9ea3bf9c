// Scenario files (the study-file TOML of docs/scenarios.md): parsing, checking and resolving a
// scenario's text, from a file or built in (scenario/builtin_scenarios.h), into the in-memory
// Scenario that scenario/simulate_scenario.h simulates. The only toml++ user for scenarios.
#pragma once

#include <string>
#include <vector>

#include "vibiso/scenario/builtin_scenarios.h"
#include "vibiso/scenario/scenario.h"

namespace vibiso {

// Parses, applies the overrides in order, checks and resolves. `origin` names the text in error
// messages: a file path, or "builtin:<name>". `default_name` is used when the text has no
// top-level name (e.g. the file's stem). Throws InputError / UsageError as described above
// (UsageError also for an unknown plant or plant parameter set by an override).
Scenario ResolveScenario(const std::string& toml_text, const std::string& origin,
                         const std::vector<ScenarioOverride>& overrides = {},
                         const std::string& default_name = "");

struct BuiltinScenarioInfo {
  std::string name;
  std::string plant;
  double fs_hz = 0.0;
  double duration_s = 0.0;
  std::string summary;
};

// Each built-in scenario, resolved (so fs and duration are the effective values).
std::vector<BuiltinScenarioInfo> ListBuiltinScenarios();

// A built-in scenario resolved with overrides (origin "builtin:<name>").
Scenario ResolveBuiltinScenario(const std::string& name,
                                const std::vector<ScenarioOverride>& overrides = {});

}  // namespace vibiso
