// `vibiso replay` as one library entry point: read the log, the model file and the feedforward
// file, build the plant and the uncontrolled sensor record, run the closed loop
// (replay/closed_loop.h), compute the attenuation metrics (replay/metrics.h) and write the
// replay file (schema "vibiso.replay", docs/hdf5-schema.md section 5) atomically.
//
// Plant (--plant):
//   truth   the log's true discrete plant (simulated logs; the default for them)
//   model   the identified one from MODEL.h5: okid state space, else the clear box's
//           disturbance-free ARX in canonical form, else the frf FIR (the default for recorded
//           logs)
// Uncontrolled record y0: simulated logs: truth.disturbance + truth.sensor_noise, so the loop
// sees the same disturbance and noise the identification did; recorded logs: y - G u_log with
// the identified G, the output disturbance as the model sees it (it also holds whatever G gets
// wrong; documented as an approximation in docs/algorithms.md).
// Band (metrics over LO..HI Hz, replay/metrics.h): --band, else the whole record for a simulated
// log (its disturbance is known exactly, without offset or drift) and for a recorded one LO =
// fs / 1000 (DC, offsets and the low bins that hold a drift excluded), HI = fs / 2; with an
// excitation, LO is raised to where the identified model's error on the excitation no longer
// dominates the uncontrolled record (replay/model_error.h), with a note. On a recorded log the
// sensor-noise floor is estimated from the record: the uncontrolled record's PSD between its
// tone lines in the band, less the model error.
// Clipped samples: on a recorded log, runs of a sensor at its extreme code (replay/clip_repair.h)
// are filled in the uncontrolled record from a local fit of the tones, with a note, unless
// keep_clipped.
// Channels: the log's u/y (and x) channel names and units must match the model file's and the
// design's (InputError naming both files and the channel) unless allow_unit_mismatch (units
// only; names must match); a unit "" (unknown) matches anything.
// Actuator limits: saturation from --saturation, else the built-in plant's actuator limit for a
// simulated log (the UQP's 10 V amplifier command = 50 um piezo stroke), else none; rate limit
// from --rate-limit (V/s), else none.
// Batch methods: the per-repetition error norm and tone residuals (replay/repetition_metrics.h)
// and the measured per-direction decay beside the design's prediction, the noise floor of the
// fit taken from the log's sensor noise when it has one.
// Divergence: the loop trips (closed_loop.h); the stage then fails with a NumericalError naming
// when, why and what to check, and writes nothing, unless allow_divergence (the file is then
// written with status "diverged").
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/replay/replay_summary.h"

namespace vibiso {

// Which plant the loop runs on (--plant); see above.
enum class ReplayPlantChoice {
  kAuto,   // "auto": truth for a simulated log, else model
  kTruth,  // "truth"
  kModel,  // "model"
};

struct ReplayRequest {
  std::string model;   // --model MODEL.h5
  std::string ff;      // --ff FF.h5
  std::string log;     // --log LOG.h5
  std::string output;  // -o REPLAY.h5
  ReplayPlantChoice plant = ReplayPlantChoice::kAuto;
  // "none", one value for every actuator, or a comma-separated list of m values (unset = as
  // described above).
  std::optional<std::string> saturation, rate_limit;
  // Steady window "T0:T1" in s (either side may be empty: automatic start / record end).
  std::optional<std::string> window;
  std::vector<std::string> eval_windows;  // "name=T0:T1", repeatable
  std::vector<double> tones_hz;           // empty = the model's tones / the design's frequencies
  // Band of the broadband figures "LO:HI" in Hz, either side may be empty (automatic, see
  // above). Unset = both automatic.
  std::optional<std::string> band;
  // Channel names and units of the log, the model and the design must agree (see above);
  // allow_unit_mismatch accepts differing units, unit_scale ("y=1e-3", "u=1", "x=..." , comma-
  // separated) multiplies the log's groups first (e.g. a log in mV against a design in V).
  bool allow_unit_mismatch = false;
  // Recorded logs: keep the clipped sensor samples as recorded instead of filling the
  // uncontrolled record across them (see above).
  bool keep_clipped = false;
  std::string unit_scale;
  double snapshot_interval_s = 0.05;
  double divergence_db = 20.0;
  double adapt_start_s = 0.0;
  bool allow_divergence = false;
  std::string command_line;
  bool progress = true;
};

ReplaySummary RunReplay(const ReplayRequest& request);

}  // namespace vibiso
