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
  std::string error_band;
  CLI::Option* o_error_band;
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
  if (f.o_error_band->count() > 0) {
    const auto [lo, hi] = ParseRange(f.error_band, "--error-band", "LO:HI in Hz", false);
    q.error_band = std::make_pair(*lo, *hi);
  }
  SetProvenance(q, g);
  PrintSummary(RunSynthesize(q), g, q.output);
}

}  // namespace

void RegisterSynthesize(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<SynthesizeFlags>(
      app, flags, "synthesize",
      "Set a cancellation controller up from a model file (feedforward file out)", &Run);
  sub->add_option("model", f->request.model, "The model file (vibiso identify's output)")
      ->required();
  sub->add_option("--method", f->method,
                  "melms (multiple-error LMS, needs a reference), sincos (clear box, sine/cosine "
                  "basis), basis (clear box, adaptive basis of delayed eta), fdcb (batch "
                  "frequency-domain clear box) or adjoint (adjoint repetitive control)")
      ->required();
  sub->add_option("--log", f->request.log,
                  "melms: the log whose reference sets the step-size bound of eq. (7)");
  AddOptional(sub, "--taps", f->request.taps,
              "melms: controller taps I per actuator and "
              "reference (default 64)");
  AddOptional(sub, "--plant-taps", f->request.plant_taps,
              "melms / adjoint: plant FIR taps J (default 64 / the period N)");
  sub->add_option("--plant", f->plant,
                  "melms / fdcb / adjoint: the model the controller's plant comes from: auto "
                  "(okid, else clearbox, else fir), okid, clearbox or fir");
  AddOptional(sub, "--mu", f->request.mu,
              "melms: adaptation rate mu of eq. (6) (default: "
              "--mu-fraction of 1/lambda_max)");
  AddOptional(sub, "--mu-fraction", f->request.mu_fraction,
              "melms: mu as a fraction of 1/lambda_max, (0, 1) (default 0.1)");
  AddOptional(sub, "--leakage", f->request.leakage, "melms: leakage gamma >= 0 (default 0)");
  sub->add_flag("--normalized", f->request.normalized, "melms: normalized LMS step");
  f->o_error_band = sub->add_option("--error-band", f->error_band,
                                    "melms: adapt on the band-passed error, LO:HI in Hz "
                                    "(default off: eq. 6 as written)");
  AddOptional(sub, "--error-band-sections", f->request.error_band_sections,
              "melms: second-order sections of the error band-pass "
              "(default 2)");
  AddOptional(sub, "--normalized-mu", f->request.normalized_mu,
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
  AddOptional(sub, "--forgetting", f->request.forgetting,
              "sincos/basis: RLS forgetting factor lambda_f, (0, 1]");
  AddOptional(sub, "--initial-covariance", f->request.initial_covariance,
              "sincos/basis: RLS initial covariance (default automatic)");
  AddOptional(sub, "--update-interval", f->request.update_interval_s,
              "sincos: seconds between batch frequency re-estimates (default 1)");
  sub->add_flag("--no-tracking", f->request.no_tracking,
                "sincos: keep the start frequencies (no re-estimation)");
  sub->add_option("--delays", f->request.delays,
                  "basis: delays Delta_i in samples, comma-separated (default: generated)")
      ->delimiter(',');
  AddOptional(sub, "--basis-count", f->request.basis_count,
              "basis: number N of delayed copies (default 2 f + 1)");
  AddOptional(sub, "--batch", f->request.batch,
              "fdcb: measured samples per repetition (default: the shortest "
              "holding whole periods of every frequency, 0.1-2 s)");
  AddOptional(sub, "--settle", f->request.settle,
              "fdcb: unmeasured samples after each update (default batch / 2)");
  sub->add_option("--law", f->law,
                  "fdcb: learning law phase (eqs. 32-34, default), svd, reginv or adjoint");
  AddOptional(sub, "--learning-gain", f->request.learning_gain,
              "fdcb: gamma in (0, 1], eigenvalues of L G in (0, gamma] "
              "(default 0.5)");
  AddOptional(sub, "--magnitude-floor", f->request.magnitude_floor,
              "fdcb: eq. (32)'s threshold g0 in plant units, below "
              "which |G| is not normalised (default 0; the paper: 1)");
  AddOptional(sub, "--regularization", f->request.regularization,
              "fdcb --law reginv: eps relative to sigma_max^2 "
              "(default 1e-3)");
  sub->add_option("--allocation", f->allocation,
                  "fdcb: limited authority: none (default), yesno (cancel a frequency fully or "
                  "not) or qp (partial cancellation, eqs. 35-40)");
  AddOptional(sub, "--u-max", f->request.u_max,
              "fdcb: actuator limit for --allocation, one value or one per "
              "actuator, comma-separated (input unit)");
  AddOptional(sub, "--period", f->request.period,
              "adjoint: period N in samples (default fs / f0, the lowest "
              "disturbance frequency)");
  AddOptional(sub, "--adjoint-gain", f->request.adjoint_gain,
              "adjoint (and fdcb --law adjoint): learning gain b > 0");
  AddOptional(sub, "--gain-fraction", f->request.gain_fraction,
              "adjoint: b as this fraction of eq. (8)'s bound 1 / sup "
              "sigma_max(G)^2 (default 0.5)");
  sub->add_option("--form", f->form,
                  "adjoint: causal (eq. 6 sample by sample, default) or batch (once per period "
                  "by FFT)");
  sub->add_flag("--force-gain", f->request.force_gain,
                "fdcb / adjoint: accept a gain the prediction says diverges");
  sub->add_option("-o,--output", f->request.output, "Feedforward file to write (HDF5)")->required();
  AddQuietAndJson(sub, flags);
}

}  // namespace vibiso::cli
