// `vibiso identify` as one library entry point: read the log, resolve the options (study file
// [identify] table, then command-line flags), identify, optionally cross-validate on a second
// log, and write the model file atomically with provenance.
//
// Study files: the [identify] table of a scenario/study TOML (docs/scenarios.md) may hold
//   method, detrend, estimate, validate_on, highpass_hz, allow_unstable, order (number or "auto"),
//   plant_order, tones, damping_threshold (number or "auto"), solver, refine_tones,
//   tone_max_iterations, model_order, segment_length, overlap, window, remove_mean, fir_taps,
//   whiteness_lags, block_rows, input_order, input_delay, max_order
// with the meanings of IdentifyOptions (ident/identify.h); flags given on the command line win.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vibiso/dsp/window.h"
#include "vibiso/ident/identify.h"

namespace vibiso {

struct IdentifyRequest {
  std::string log;     // LOG.h5
  std::string config;  // --config study.toml ("" = none)
  // Command-line overrides (unset = from the study file or the default).
  std::optional<IdentifyMethod> method;
  std::optional<std::string> damping_threshold;  // a damping ratio or "auto"
  std::optional<ArxSolver> solver;
  std::optional<WindowKind> window;
  std::optional<std::string> order, input_delay;  // a number or "auto"
  std::optional<int> plant_order, tones, model_order, fir_taps, segment_length, max_order,
      input_order;
  std::optional<int> block_rows;  // n4sid
  std::optional<double> overlap;
  std::optional<bool> refine_tones;
  std::optional<DetrendKind> detrend;
  std::optional<double> highpass;                    // --highpass HZ
  std::vector<double> disturbance_frequencies;       // Hz; empty = from the study file / none
  std::optional<std::string> estimate, validate_on;  // "T0:T1" in s
  std::optional<bool> allow_unstable;
  std::string validate;  // --validate other.h5 ("" = none)
  // --frequencies: the controlled frequencies, Hz, of the frequency-domain estimate
  // (AddFrequencyPoints in ident/identify.h); empty = the clear box's fitted tones.
  std::vector<double> frequencies_hz;
  std::string output;        // -o MODEL.h5
  std::string command_line;  // for provenance
  bool progress = true;
};

// Applies the [identify] table of a TOML text (origin names it in messages) onto *options.
// Unknown keys and out-of-range values are InputError "<origin>:<line>: ...". A text without an
// [identify] table leaves *options unchanged.
void ApplyIdentifyToml(const std::string& toml_text, const std::string& origin,
                       IdentifyOptions* options);

// The options a request resolves to (study file, then flags). Throws UsageError / InputError.
IdentifyOptions ResolveIdentifyOptions(const IdentifyRequest& request);

// Runs the stage. Throws vibiso::Error; writes nothing unless everything succeeded.
IdentifyResult RunIdentify(const IdentifyRequest& request);

}  // namespace vibiso
