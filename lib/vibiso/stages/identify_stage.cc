#include "vibiso/stages/identify_stage.h"

#include <fstream>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/resources.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/field_toml.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/toml_tree.h"

namespace vibiso {
namespace {

using scenario_internal::TomlTableReader;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the study file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the study file");
  return text.str();
}

// A whole number >= 1, or "auto": then *automatic is set and `current` returned unchanged.
int ParseCount(const std::string& text, const std::string& option, int current, bool* automatic) {
  if (text == "auto") {
    *automatic = true;
    return current;
  }
  size_t used = 0;
  long v = -1;
  try {
    v = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < 1 || v > 100000) {
    throw UsageError(option + ": expected a whole number >= 1 or 'auto', got '" + text + "'");
  }
  *automatic = false;
  return static_cast<int>(v);
}

}  // namespace

void ApplyIdentifyToml(const std::string& toml_text, const std::string& origin,
                       IdentifyOptions* o) {
  const toml::table root = scenario_internal::ParseToml(toml_text, origin);
  const toml::node* node = root.get("identify");
  if (node == nullptr) return;
  if (!node->is_table()) {
    scenario_internal::FailAt(node, origin, "'identify' must be a table ([identify])");
  }
  TomlTableReader r(node->as_table(), "identify", origin);
  ReadFields(&r, o);
}

IdentifyOptions ResolveIdentifyOptions(const IdentifyRequest& q) {
  IdentifyOptions o;
  if (!q.config.empty()) ApplyIdentifyToml(ReadText(q.config), q.config, &o);
  if (q.method) o.method = *q.method;
  if (q.order) o.order = ParseCount(*q.order, "--order", o.order, &o.automatic_order);
  if (q.input_delay) {
    o.input_delay = ParseCount(*q.input_delay, "--input-delay", o.input_delay, &o.automatic_delay);
  }
  if (q.input_order) o.input_order = *q.input_order;
  if (q.max_order) o.max_order = *q.max_order;
  if (q.plant_order) o.plant_order_bound = *q.plant_order;
  if (q.tones) o.tone_bound = *q.tones;
  if (q.damping_threshold) {
    if (*q.damping_threshold == "auto") {
      o.automatic_threshold = true;
    } else {
      size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(*q.damping_threshold, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != q.damping_threshold->size()) {
        throw UsageError(
            "--damping-threshold: expected a damping ratio in (0, 1] or 'auto', got '" +
            *q.damping_threshold + "'");
      }
      o.damping_threshold = v;
      o.automatic_threshold = false;
    }
  }
  if (q.solver) o.solver = *q.solver;
  if (q.window) o.welch.window = *q.window;
  if (q.model_order) o.model_order = *q.model_order;
  if (q.block_rows) o.block_rows = *q.block_rows;
  if (q.fir_taps) o.fir_taps = *q.fir_taps;
  if (q.segment_length) o.welch.segment_length = *q.segment_length;
  if (q.overlap) o.welch.overlap = *q.overlap;
  if (q.refine_tones) o.refine_tones = *q.refine_tones;
  if (q.detrend) o.detrend = *q.detrend;
  if (q.highpass) o.highpass_hz = *q.highpass;
  if (!q.disturbance_frequencies.empty()) o.disturbance_frequencies_hz = q.disturbance_frequencies;
  if (q.estimate) o.estimate = *q.estimate;
  if (q.validate_on) o.validate_on = *q.validate_on;
  if (q.allow_unstable) o.allow_unstable = *q.allow_unstable;
  std::string why;
  if (!o.IsValid(&why)) throw UsageError("identify: " + why);
  return o;
}

IdentifyResult RunIdentify(const IdentifyRequest& q) {
  if (q.log.empty()) throw UsageError("identify: the log file (LOG.h5) is required");
  if (q.output.empty()) throw UsageError("identify: -o/--output is required (the model to write)");
  const IdentifyOptions options = ResolveIdentifyOptions(q);
  std::vector<std::string> inputs = {q.log};
  if (!q.config.empty()) inputs.push_back(q.config);
  if (!q.validate.empty()) inputs.push_back(q.validate);
  CheckOutputPath(q.output, inputs);

  const Log log = ReadLog(q.log);
  const IdentifyMemoryEstimate need =
      EstimateIdentifyMemory(options, log.u.channels(), log.y.channels(), log.samples());
  CheckMemoryFor(need.bytes, need.what, need.advice);
  IdentifyResult result = Identify(log, options, q.progress);
  AddFrequencyPoints(log, q.frequencies_hz, !q.frequencies_hz.empty(), &result);
  if (!q.validate.empty()) CrossValidate(ReadLog(q.validate), q.validate, &result);

  Provenance prov;
  prov.command_line = q.command_line;
  prov.options = FieldsToToml(result.options, "identify");
  for (const auto& in : inputs) prov.inputs.push_back({in, Sha256File(in)});
  WriteModelFile(result, q.output, prov, inputs);
  return result;
}

}  // namespace vibiso
