#include "vibiso/ident/identify_stage.h"

#include <fstream>
#include <limits>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/ident/model_file.h"
#include "vibiso/io/atomic_output.h"
#include "vibiso/io/checksum.h"
#include "vibiso/io/log_file.h"
#include "vibiso/scenario/toml_tree.h"

namespace vibiso {
namespace {

using scenario_internal::AtLeast;
using scenario_internal::Between;
using scenario_internal::Range;
using scenario_internal::TableReader;

constexpr std::int64_t kMaxInt = std::numeric_limits<int>::max();

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the study file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the study file");
  return text.str();
}

int Int(TableReader& r, const char* key, int fallback, std::int64_t lo) {
  return static_cast<int>(r.Integer(key, fallback, lo, kMaxInt));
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
  TableReader r(node->as_table(), "identify", origin);
  o->method = IdentifyMethodFromString(
      r.Choice("method", ToString(o->method), {"clearbox", "okid", "frf"}), origin);
  o->order = Int(r, "order", o->order, 0);
  o->plant_order_bound = Int(r, "plant_order", o->plant_order_bound, 0);
  o->tone_bound = Int(r, "tones", o->tone_bound, 0);
  if (const toml::node* t = r.Node("damping_threshold"); t != nullptr && t->is_string()) {
    if (r.String("damping_threshold", "") != "auto") {
      r.Fail("damping_threshold", "expected a damping ratio in (0, 1] or \"auto\"");
    }
    o->automatic_threshold = true;
  } else {
    o->damping_threshold =
        r.Number("damping_threshold", o->damping_threshold, Range{0.0, 1.0, true, false, ""});
  }
  o->solver = ArxSolverFromString(
      r.Choice("solver", ToString(o->solver), {"auto", "cholesky", "qr"}), origin);
  r.Allow("refine_tones");
  r.Allow("remove_mean");
  if (const toml::node* b = r.Node("refine_tones"); b != nullptr) {
    if (!b->is_boolean()) r.Fail("refine_tones", "expected true or false");
    o->refine_tones = b->as_boolean()->get();
  }
  o->tone_fit.max_iterations = Int(r, "tone_max_iterations", o->tone_fit.max_iterations, 1);
  o->model_order = Int(r, "model_order", o->model_order, 0);
  o->welch.segment_length = Int(r, "segment_length", static_cast<int>(o->welch.segment_length), 0);
  o->welch.overlap = r.Number("overlap", o->welch.overlap, Range{0.0, 1.0, false, true, ""});
  o->welch.window =
      WindowKindFromString(r.Choice("window", ToString(o->welch.window),
                                    {"hann", "hamming", "rectangular", "blackman-harris"}),
                           origin);
  if (const toml::node* b = r.Node("remove_mean"); b != nullptr) {
    if (!b->is_boolean()) r.Fail("remove_mean", "expected true or false");
    o->welch.remove_mean = b->as_boolean()->get();
  }
  o->fir_taps = Int(r, "fir_taps", o->fir_taps, 0);
  o->whiteness_lags = Int(r, "whiteness_lags", o->whiteness_lags, 1);
  r.Finish();
}

IdentifyOptions ResolveIdentifyOptions(const IdentifyRequest& q) {
  IdentifyOptions o;
  if (!q.config.empty()) ApplyIdentifyToml(ReadText(q.config), q.config, &o);
  if (q.method) o.method = IdentifyMethodFromString(*q.method, "--method");
  if (q.order) o.order = *q.order;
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
  if (q.solver) o.solver = ArxSolverFromString(*q.solver, "--solver");
  if (q.window) o.welch.window = WindowKindFromString(*q.window, "--window");
  if (q.model_order) o.model_order = *q.model_order;
  if (q.fir_taps) o.fir_taps = *q.fir_taps;
  if (q.segment_length) o.welch.segment_length = *q.segment_length;
  if (q.overlap) o.welch.overlap = *q.overlap;
  if (q.refine_tones) o.refine_tones = *q.refine_tones;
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
  IdentifyResult result = Identify(log, options, q.progress);
  if (!q.validate.empty()) CrossValidate(ReadLog(q.validate), q.validate, &result);

  Provenance prov;
  prov.command_line = q.command_line;
  prov.options = result.options.ToToml();
  for (const auto& in : inputs) prov.inputs.push_back({in, Sha256File(in)});
  WriteModelFile(result, q.output, prov, inputs);
  return result;
}

}  // namespace vibiso
