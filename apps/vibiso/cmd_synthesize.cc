// vibiso synthesize: set a cancellation controller up from a model file (feedforward file out).
//   vibiso synthesize MODEL.h5 --method melms|sincos|basis [--log LOG.h5] [options] -o FF.h5
// Binds flags to SynthesizeRequest and calls RunSynthesize (lib/vibiso/stages/synthesize_stage.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli.h"
#include "vibiso/core/error.h"
#include "vibiso/core/option_values.h"
#include "vibiso/stages/synthesize_stage.h"

namespace vibiso::cli {
namespace {

struct SynthesizeFlags {
  SynthesizeRequest request;
  // The choices, parsed in Run ("" for law, allocation and form = the option's default).
  std::string method, plant = "auto", law, allocation, form;
  int taps = 0, plant_taps = 0, basis_count = 0, error_band_sections = 0;
  std::string error_band;
  double mu = 0, mu_fraction = 0, leakage = 0, normalized_mu = 0, forgetting = 0,
         initial_covariance = 0, update_interval = 0;
  CLI::Option *o_taps, *o_plant_taps, *o_basis_count, *o_mu, *o_mu_fraction, *o_leakage,
      *o_normalized_mu, *o_forgetting, *o_initial_cov, *o_update, *o_error_band, *o_error_sections;
  // fdcb / adjoint
  int batch = 0, settle = 0, period = 0;
  double learning_gain = 0, magnitude_floor = 0, regularization = 0, adjoint_gain = 0,
         gain_fraction = 0;
  std::string u_max;
  CLI::Option *o_batch, *o_settle, *o_period, *o_learning_gain, *o_magnitude_floor,
      *o_regularization, *o_adjoint_gain, *o_gain_fraction, *o_u_max;
};

void Run(SynthesizeFlags& f, const GlobalFlags& g) {
  SynthesizeRequest& q = f.request;
  q.method = FeedforwardMethodFromString(f.method, "--method");
  q.plant = PlantModelChoiceFromString(f.plant, "--plant");
  if (!f.law.empty()) q.law = LearningLawFromString(f.law, "--law");
  if (!f.allocation.empty()) {
    q.allocation = CancellationAllocationRuleFromString(f.allocation, "--allocation");
  }
  if (!f.form.empty()) q.form = AdjointFormFromString(f.form, "--form");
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
  if (f.o_error_band->count() > 0) {
    const auto [lo, hi] = ParseRange(f.error_band, "--error-band", "LO:HI in Hz", false);
    q.error_band = std::make_pair(*lo, *hi);
  }
  q.batch = IfGiven(f.o_batch, f.batch);
  q.settle = IfGiven(f.o_settle, f.settle);
  q.period = IfGiven(f.o_period, f.period);
  q.learning_gain = IfGiven(f.o_learning_gain, f.learning_gain);
  q.magnitude_floor = IfGiven(f.o_magnitude_floor, f.magnitude_floor);
  q.regularization = IfGiven(f.o_regularization, f.regularization);
  q.adjoint_gain = IfGiven(f.o_adjoint_gain, f.adjoint_gain);
  q.gain_fraction = IfGiven(f.o_gain_fraction, f.gain_fraction);
  q.u_max = IfGiven(f.o_u_max, f.u_max);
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
  sub->add_option("--method", f->method,
                  "melms (multiple-error LMS, needs a reference), sincos (clear box, sine/cosine "
                  "basis), basis (clear box, adaptive basis of delayed eta), fdcb (batch "
                  "frequency-domain clear box) or adjoint (adjoint repetitive control)")
      ->required();
  sub->add_option("--log", f->request.log,
                  "melms: the log whose reference sets the step-size bound of eq. (7)");
  f->o_taps = sub->add_option("--taps", f->taps,
                              "melms: controller taps I per actuator and "
                              "reference (default 64)");
  f->o_plant_taps =
      sub->add_option("--plant-taps", f->plant_taps,
                      "melms / adjoint: plant FIR taps J (default 64 / the period N)");
  sub->add_option("--plant", f->plant,
                  "melms / fdcb / adjoint: the model the controller's plant comes from: auto "
                  "(okid, else clearbox, else fir), okid, clearbox or fir");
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
                  "sincos: start frequencies; fdcb: the controlled frequencies; adjoint: the "
                  "disturbance frequencies of the prediction; Hz, comma-separated (default: the "
                  "model's tones)")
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
  f->o_batch = sub->add_option("--batch", f->batch,
                               "fdcb: measured samples per repetition (default: the shortest "
                               "holding whole periods of every frequency, 0.1-2 s)");
  f->o_settle = sub->add_option("--settle", f->settle,
                                "fdcb: unmeasured samples after each update (default batch / 2)");
  sub->add_option("--law", f->law,
                  "fdcb: learning law phase (eqs. 32-34, default), svd, reginv or adjoint");
  f->o_learning_gain = sub->add_option("--learning-gain", f->learning_gain,
                                       "fdcb: gamma in (0, 1], eigenvalues of L G in (0, gamma] "
                                       "(default 0.5)");
  f->o_magnitude_floor = sub->add_option("--magnitude-floor", f->magnitude_floor,
                                         "fdcb: eq. (32)'s threshold g0 in plant units, below "
                                         "which |G| is not normalised (default 0; the paper: 1)");
  f->o_regularization = sub->add_option("--regularization", f->regularization,
                                        "fdcb --law reginv: eps relative to sigma_max^2 "
                                        "(default 1e-3)");
  sub->add_option("--allocation", f->allocation,
                  "fdcb: limited authority: none (default), yesno (cancel a frequency fully or "
                  "not) or qp (partial cancellation, eqs. 35-40)");
  f->o_u_max = sub->add_option("--u-max", f->u_max,
                               "fdcb: actuator limit for --allocation, one value or one per "
                               "actuator, comma-separated (input unit)");
  f->o_period = sub->add_option("--period", f->period,
                                "adjoint: period N in samples (default fs / f0, the lowest "
                                "disturbance frequency)");
  f->o_adjoint_gain = sub->add_option("--adjoint-gain", f->adjoint_gain,
                                      "adjoint (and fdcb --law adjoint): learning gain b > 0");
  f->o_gain_fraction = sub->add_option("--gain-fraction", f->gain_fraction,
                                       "adjoint: b as this fraction of eq. (8)'s bound 1 / sup "
                                       "sigma_max(G)^2 (default 0.5)");
  sub->add_option("--form", f->form,
                  "adjoint: causal (eq. 6 sample by sample, default) or batch (once per period "
                  "by FFT)");
  sub->add_flag("--force-gain", f->request.force_gain,
                "fdcb / adjoint: accept a gain the prediction says diverges");
  sub->add_option("-o,--output", f->request.output, "Feedforward file to write (HDF5)")->required();
  sub->add_flag("-q,--quiet", flags.quiet, "No progress or informational messages on stderr");
  sub->add_flag("--json", flags.json, "Print a machine-readable summary on stdout");
  sub->callback([f, &flags]() { Run(*f, flags); });
}

}  // namespace vibiso::cli
