// Log: what one recording (or simulation) of an isolation platform holds, at one sample rate.
//
//   u  N x m  actuator commands (required, m >= 0 — an output-only record has m = 0)
//   y  N x q  sensor outputs (required, q >= 1)
//   x  N x r  disturbance-correlated reference, e.g. shaker drive or tachometer (optional)
//
// Simulated logs also carry the truth a real recording cannot: the disturbance at each sensor,
// the sensor noise, the true discrete plant and the scenario text that made them. The on-disk
// form is docs/hdf5-schema.md; files/log_file.h reads and writes it.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/core/signals.h"
#include "vibiso/core/state_space.h"

namespace vibiso {

// Where a file came from: written as root attributes / a /provenance group in every output.
struct Provenance {
  std::string vibiso_version;  // filled by the writer if empty
  std::string created_utc;     // ISO 8601, filled by the writer if empty
  std::string command_line;    // the exact command that made the file
  std::string options;         // the options or study file used, as TOML text
  struct Input {
    std::string path;    // as given on the command line
    std::string sha256;  // lowercase hex of the file's bytes
  };
  std::vector<Input> inputs;
};

struct LogTruth {
  Signals disturbance;              // N x q: what the disturbance alone adds to y (before noise)
  Signals sensor_noise;             // N x q: the noise added to y (may be empty)
  std::optional<StateSpace> plant;  // the true discrete plant from u to y (dt = 1/fs)
  std::string scenario;             // the scenario, as TOML text, with every default made explicit
  std::string description;          // one paragraph for people: plant, disturbance, excitation
};

struct Log {
  Signals u;                      // actuator commands
  Signals y;                      // sensor outputs
  std::optional<Signals> x;       // reference
  std::optional<LogTruth> truth;  // simulated logs only
  Provenance provenance;

  double fs() const { return y.fs; }
  Eigen::Index samples() const { return y.samples(); }

  // Same sample rate and length across u, y, x and truth; each block valid (Signals::IsValid);
  // q >= 1; N >= 1. Throws InputError naming `what` (the file path) and the dataset at fault.
  void Validate(const std::string& what) const;
};

}  // namespace vibiso
