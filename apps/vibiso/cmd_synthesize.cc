// vibiso synthesize: set a cancellation controller up from a model file (feedforward file out).
//   vibiso synthesize MODEL.h5 --method melms|sincos|basis [--log LOG.h5] [options] -o FF.h5
// Binds flags to SynthesizeRequest and calls RunSynthesize (lib/vibiso/control/synthesize_stage.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli.h"
#include "vibiso/control/synthesize_stage.h"
#include "vibiso/core/error.h"

namespace vibiso::cli {
namespace {

struct SynthesizeFlags {
  SynthesizeRequest request;
  int taps = 0, plant_taps = 0, basis_count = 0, error_band_sections = 0;
  std::string error_band;
  double mu = 0, mu_fraction = 0, leakage = 0, normalized_mu = 0, forgetting = 0,
         initial_covariance = 0, update_interval = 0;
  CLI::Option *o_taps, *o_plant_taps, *o_basis_count, *o_mu, *o_mu_fraction, *o_leakage,
      *o_normalized_mu, *o_forgetting, *o_initial_cov, *o_update, *o_error_band, *o_error_sections;
};

// "LO:HI" in Hz.
std::pair<double, double> ParseBand(const std::string& text) {
  const size_t colon = text.find(':');
  char* end = nullptr;
  if (colon != std::string::npos) {
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    const double lo = std::strtod(a.c_str(), &end);
    if (!a.empty() && *end == '\0') {
      const double hi = std::strtod(b.c_str(), &end);
      if (!b.empty() && *end == '\0') return {lo, hi};
    }
  }
  throw UsageError("--error-band: expected LO:HI in Hz, got '" + text + "'");
}

void Run(SynthesizeFlags& f, const GlobalFlags& g) {
  SynthesizeRequest& q = f.request;
  q.taps = IfGiven(f.o_taps, f.taps);
  q.plant_taps = IfGiven(f.o_plant_taps, f.plant_taps);
  q.basis_count = IfGiven(f.o_basis_count, f.basis_count);
  q.mu = IfGiven(f.o_mu, f.mu);
  q.mu_fraction = IfGiven(f.o_mu_fraction, f.mu_fraction);
  q.leakage = IfGiven(f.o_leakage, f.leakage);
  q.normalized_mu = IfGiven(f.o_normalized_mu, f.normalized_mu);
  q.forgetting = IfGiven(f.o_forgetting, f.forgetting);
  q.initial_covariance = IfGiven(f.o_initial_cov, f.initial_covariance);
  q.update_interval_s = IfGiven(f.o_update, f.update_interval);
  q.error_band_sections = IfGiven(f.o_error_sections, f.error_band_sections);
  if (f.o_error_band->count() > 0) q.error_band = ParseBand(f.error_band);
  q.command_line = g.command_line;
  q.progress = !g.quiet;
  PrintSummary(RunSynthesize(q), g, q.output);
}

}  // namespace

void RegisterSynthesize(CLI::App& app, GlobalFlags& flags) {
  auto f = std::make_shared<SynthesizeFlags>();
  CLI::App* sub = app.add_subcommand(
      "synthesize", "Set a cancellation controller up from a model file (feedforward file out)");
  sub->add_option("model", f->request.model, "The model file (vibiso identify's output)")
      ->required();
  sub->add_option("--method", f->request.method,
                  "melms (multiple-error LMS, needs a reference), sincos (clear box, sine/cosine "
                  "basis) or basis (clear box, adaptive basis of delayed eta)")
      ->required();
  sub->add_option("--log", f->request.log,
                  "melms: the log whose reference sets the step-size bound of eq. (7)");
  f->o_taps = sub->add_option("--taps", f->taps,
                              "melms: controller taps I per actuator and "
                              "reference (default 64)");
  f->o_plant_taps =
      sub->add_option("--plant-taps", f->plant_taps, "melms: plant FIR taps J (default 64)");
  sub->add_option("--plant", f->request.plant,
                  "melms: model the plant FIR comes from: auto (okid, else clearbox, else fir), "
                  "okid, clearbox or fir");
  f->o_mu = sub->add_option("--mu", f->mu,
                            "melms: adaptation rate mu of eq. (6) (default: "
                            "--mu-fraction of 1/lambda_max)");
  f->o_mu_fraction =
      sub->add_option("--mu-fraction", f->mu_fraction,
                      "melms: mu as a fraction of 1/lambda_max, (0, 1) (default 0.1)");
  f->o_leakage = sub->add_option("--leakage", f->leakage, "melms: leakage gamma >= 0 (default 0)");
  sub->add_flag("--normalized", f->request.normalized, "melms: normalized LMS step");
  f->o_error_band = sub->add_option("--error-band", f->error_band,
                                    "melms: adapt on the band-passed error, LO:HI in Hz "
                                    "(default off: eq. 6 as written)");
  f->o_error_sections = sub->add_option("--error-band-sections", f->error_band_sections,
                                        "melms: second-order sections of the error band-pass "
                                        "(default 2)");
  f->o_normalized_mu = sub->add_option("--normalized-mu", f->normalized_mu,
                                       "melms: normalized step mu_n, (0, 2) (default 0.5)");
  sub->add_flag("--force-mu", f->request.force_mu,
                "melms: accept mu at or above 1/lambda_max (to study divergence)");
  sub->add_option("--model-scale", f->request.model_scale,
                  "Deliberate model error: plant FIR times this factor (-1 flips its sign)");
  sub->add_option("--model-delay", f->request.model_delay,
                  "Deliberate model error: plant FIR delayed by this many samples");
  sub->add_option("--frequencies", f->request.frequencies_hz,
                  "sincos: start frequencies in Hz, comma-separated (default: the model's tones)")
      ->delimiter(',');
  f->o_forgetting = sub->add_option("--forgetting", f->forgetting,
                                    "sincos/basis: RLS forgetting factor lambda_f, (0, 1]");
  f->o_initial_cov = sub->add_option("--initial-covariance", f->initial_covariance,
                                     "sincos/basis: RLS initial covariance (default automatic)");
  f->o_update = sub->add_option("--update-interval", f->update_interval,
                                "sincos: seconds between batch frequency re-estimates (default 1)");
  sub->add_flag("--no-tracking", f->request.no_tracking,
                "sincos: keep the start frequencies (no re-estimation)");
  sub->add_option("--delays", f->request.delays,
                  "basis: delays Delta_i in samples, comma-separated (default: generated)")
      ->delimiter(',');
  f->o_basis_count = sub->add_option("--basis-count", f->basis_count,
                                     "basis: number N of delayed copies (default 2 f + 1)");
  sub->add_option("-o,--output", f->request.output, "Feedforward file to write (HDF5)")->required();
  sub->add_flag("-q,--quiet", flags.quiet, "No progress or informational messages on stderr");
  sub->add_flag("--json", flags.json, "Print a machine-readable summary on stdout");
  sub->callback([f, &flags]() { Run(*f, flags); });
}

}  // namespace vibiso::cli
