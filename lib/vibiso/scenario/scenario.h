// Scenario: one simulated experiment on a built-in plant, from TOML text.
//
// A scenario names a plant (and its parameter overrides and sample rate), the disturbance
// driving it, the disturbance and noise at its sensors, the identification excitation on its
// actuators and the reference the rig records, for a duration and a random seed. Built-in
// scenarios (builtin_scenarios.h) are TOML text in the code; a study's own file uses the same
// schema, documented key by key in docs/scenarios.md.
//
// Resolution: the text is parsed, command-line overrides ("key.path=value", like --set) edit the
// parsed tree, every key is checked (an unknown key is an error naming it and listing the valid
// keys at its level), and every default is filled in — some need the plant (its default sample
// rate, channel counts, actuator limit, a realistic sensor noise floor) so the plant is built.
// The result is a Scenario with every field explicit; ScenarioToToml writes it back as TOML that
// resolves to the same Scenario (and so simulates to bit-identical data).
//
// Errors: a problem in a file is an InputError "<file>:<line>: <key>: <what>" (exit 3); a
// problem in an override is a UsageError "<--set key=value>: <key>: <what>" (exit 2).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vibiso/core/format.h"  // FormatNumber, which the scenario TOML writes numbers with
#include "vibiso/plant/plant_model.h"
#include "vibiso/scenario/disturbance.h"
#include "vibiso/scenario/excitation.h"

namespace vibiso {

struct PlantSpec {
  std::string name;     // built-in plant (plant/builtin.h)
  double fs_hz = 0.0;   // sample rate, Hz, (0, 1e6]; default the plant's default_fs
  ParamMap parameters;  // resolved: every parameter of the plant, overrides applied
};

struct SensorNoiseSpec {
  std::vector<double> rms;  // per sensor (q), output unit, >= 0; white Gaussian
};

struct Scenario {
  std::string name;          // short identifier, e.g. "uqp-120hz"
  std::string summary;       // one line
  std::string description;   // one paragraph (may be empty)
  double duration_s = 10.0;  // (0, 1e7] s
  std::uint64_t seed = 1;    // [0, 2^63 - 1]: all random draws (noise, white excitation)
  double settle_s = 0.0;     // [0, 1e6] s: the disturbance runs this long before t = 0
  PlantSpec plant;
  DisturbanceSpec disturbance;
  SensorDisturbanceSpec sensor_disturbance;
  SensorNoiseSpec sensor_noise;
  ExcitationSpec excitation;
  ReferenceSpec reference;

  std::int64_t samples() const;  // round(duration_s * fs_hz), >= 1
  // Values the simulated log holds per sample (u, y, truth/disturbance, truth/sensor_noise and
  // the reference: m + 3 q + r), set by ResolveScenario for the memory and disk estimates; 0 when
  // not resolved from a file.
  int log_values_per_sample = 0;
};

// One edit of the parsed tree before it is checked: `assignment` is "key.path=value" where the
// path is dot-separated table keys and 0-based array indices (disturbance.tones.0.frequency_hz;
// an index equal to the array's length appends an element) and value is a TOML value (number,
// "string", true, [array], {inline = "table"}); text that does not parse as a TOML value is taken
// as a bare string (so plant.name=uqp works). `label` names the origin in error messages
// (e.g. "--set disturbance.tones.0.frequency_hz=130" or "--duration 5").
struct ScenarioOverride {
  std::string assignment;
  std::string label;
};

// The resolved scenario as TOML, every key explicit, in schema order, numbers written so they
// read back to the same double.
std::string ScenarioToToml(const Scenario& scenario);

// A paragraph for people: plant, disturbance, sensors, excitation, reference.
std::string DescribeScenario(const Scenario& scenario);

// The sensor noise floor used when a scenario does not set sensor_noise.rms: RMS per sensor in
// its output unit, from the sensing chain each built-in plant models (docs/scenarios.md says
// where each comes from); zeros for a plant it does not know.
std::vector<double> DefaultSensorNoiseRms(const PlantModel& model);

}  // namespace vibiso
