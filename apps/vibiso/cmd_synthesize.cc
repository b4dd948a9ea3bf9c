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
#include "vibiso/control/adaptive/frequency_tracker.h"
#include "vibiso/control/adaptive/me_lms.h"
#include "vibiso/control/batch/adjoint_rc.h"
#include "vibiso/control/batch/frequency_domain_clear_box.h"
#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/core/error.h"
#include "vibiso/core/option_values.h"
#include "vibiso/stages/synthesize_stage.h"

namespace vibiso::cli {
namespace {

struct SynthesizeFlags {
  SynthesizeRequest request;
  // The choices, parsed in Run ("" for law, allocation and form = the option's default).
  std::string method, plant = "auto", law, allocation, form, tracker;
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
  if (!f.tracker.empty()) q.tracker = FrequencyEstimatorFromString(f.tracker, "--tracker");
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
  // The defaults shown are the library's own (the options structs the stage fills).
  const MeLmsOptions lms;
  const LearningGainOptions learning;
  const FrequencyDomainClearBoxOptions fdcb;
  const AdjointRcOptions adjoint;
  const FrequencyTrackerOptions tracker;
  sub->add_option("model", f->request.model, "The model file (vibiso identify's output)")
      ->required()
      ->type_name("FILE");
  sub->add_option("--method", f->method,
                  "melms (multiple-error LMS, needs a reference), sincos (clear box, sine/cosine "
                  "basis), basis (clear box, adaptive basis of delayed eta), fdcb (batch "
                  "frequency-domain clear box) or adjoint (adjoint repetitive control)")
      ->required()
      ->type_name("{melms,sincos,basis,fdcb,adjoint}");
  sub->add_option("--log", f->request.log,
                  "melms: the log whose reference sets the step-size bound of eq. (7)")
      ->type_name("FILE");
  AddOptional(sub, "--taps", f->request.taps, "melms: controller taps I per actuator and reference")
      ->default_str(std::to_string(lms.taps));
  AddOptional(sub, "--plant-taps", f->request.plant_taps, "melms / adjoint: plant FIR taps J")
      ->default_str("melms " + std::to_string(kDefaultMeLmsPlantTaps) + ", adjoint the period N");
  sub->add_option("--plant", f->plant,
                  "melms / fdcb / adjoint: the model the controller's plant comes from: auto "
                  "(okid, else clearbox, else fir), okid, clearbox, fir, or fd (fdcb only: the "
                  "frequency-domain estimate of identify --frequencies)")
      ->type_name("{auto,okid,clearbox,fir,fd}")
      ->capture_default_str();
  AddOptional(sub, "--mu", f->request.mu, "melms: adaptation rate mu of eq. (6)")
      ->default_str("--mu-fraction of 1/lambda_max");
  AddOptional(sub, "--mu-fraction", f->request.mu_fraction,
              "melms: mu as a fraction of 1/lambda_max, (0, 1)")
      ->default_str(DefaultNumber(lms.mu_fraction));
  AddOptional(sub, "--leakage", f->request.leakage, "melms: leakage gamma >= 0")
      ->default_str(DefaultNumber(lms.leakage));
  sub->add_flag("--normalized", f->request.normalized, "melms: normalized LMS step");
  f->o_error_band = sub->add_option("--error-band", f->error_band,
                                    "melms: adapt on the band-passed error, LO:HI in Hz")
                        ->type_name("LO:HI")
                        ->default_str("off: eq. 6 as written");
  AddOptional(sub, "--error-band-sections", f->request.error_band_sections,
              "melms: second-order sections of the error band-pass")
      ->default_str(std::to_string(lms.error_band_sections));
  AddOptional(sub, "--normalized-mu", f->request.normalized_mu,
              "melms: normalized step mu_n, (0, 2)")
      ->default_str(DefaultNumber(lms.normalized_mu));
  sub->add_flag("--force-mu", f->request.force_mu,
                "melms: accept mu at or above 1/lambda_max (to study divergence)");
  sub->add_option("--model-scale", f->request.model_scale,
                  "Deliberate model error: plant FIR times this factor (-1 flips its sign)")
      ->capture_default_str();
  sub->add_option("--model-delay", f->request.model_delay,
                  "Deliberate model error: plant FIR delayed by this many samples")
      ->capture_default_str();
  AddList(sub, "--frequencies", f->request.frequencies_hz,
          "sincos: start frequencies; fdcb: the controlled frequencies; adjoint: the "
          "disturbance frequencies of the prediction; Hz, comma-separated or repeated",
          List::kCommas)
      ->type_name("HZ,...")
      ->default_str("the model's tones");
  AddOptional(sub, "--forgetting", f->request.forgetting,
              "sincos/basis: RLS forgetting factor lambda_f, (0, 1]");
  AddOptional(sub, "--initial-covariance", f->request.initial_covariance,
              "sincos/basis: RLS initial covariance")
      ->default_str("automatic");
  AddOptional(sub, "--update-interval", f->request.update_interval_s,
              "sincos: seconds between batch frequency re-estimates")
      ->default_str(DefaultNumber(tracker.update_interval_s));
  sub->add_option("--tracker", f->tracker,
                  "sincos: frequency re-estimation: periodogram (peaks refined by a tone fit) or "
                  "arx-modal (the paper's ARX modal re-identification of the batch)")
      ->type_name("{periodogram,arx-modal}")
      ->default_str(ToString(tracker.estimator));
  sub->add_flag("--no-tracking", f->request.no_tracking,
                "sincos: keep the start frequencies (no re-estimation)");
  AddList(sub, "--delays", f->request.delays,
          "basis: delays Delta_i in samples, comma-separated or repeated", List::kCommas)
      ->type_name("INT,...")
      ->default_str("generated");
  AddOptional(sub, "--basis-count", f->request.basis_count, "basis: number N of delayed copies")
      ->default_str("2 f + 1");
  AddOptional(sub, "--batch", f->request.batch, "fdcb: measured samples per repetition")
      ->default_str("the shortest holding whole periods of every frequency, 0.1-2 s");
  AddOptional(sub, "--settle", f->request.settle, "fdcb: unmeasured samples after each update")
      ->default_str("batch / 2");
  sub->add_option("--law", f->law,
                  "fdcb: learning law: phase (eqs. 32-34, gamma 0.5, g0 0), svd, reginv, adjoint "
                  "or eq32 (eq. 32 as printed: gamma 1, g0 1 unless given)")
      ->type_name("{phase,svd,reginv,adjoint,eq32}")
      ->default_str(ToString(learning.law));
  AddOptional(sub, "--learning-gain", f->request.learning_gain,
              "fdcb: gamma in (0, 1], eigenvalues of L G in (0, gamma]")
      ->default_str(DefaultNumber(learning.gain));
  AddOptional(sub, "--magnitude-floor", f->request.magnitude_floor,
              "fdcb: eq. (32)'s threshold g0 in plant units, below which |G| is not normalised "
              "(the paper: 1)")
      ->default_str(DefaultNumber(learning.magnitude_floor));
  AddOptional(sub, "--regularization", f->request.regularization,
              "fdcb --law reginv: eps relative to sigma_max^2")
      ->default_str(DefaultNumber(learning.regularization));
  sub->add_option("--allocation", f->allocation,
                  "fdcb: limited authority: none, yesno (cancel a frequency fully or not) or qp "
                  "(partial cancellation, eqs. 35-40)")
      ->type_name("{none,yesno,qp}")
      ->default_str(ToString(fdcb.allocation));
  AddOptional(sub, "--u-max", f->request.u_max,
              "fdcb: actuator limit for --allocation, one value or one per actuator, "
              "comma-separated (input unit)")
      ->type_name("V[,V...]");
  AddOptional(sub, "--period", f->request.period, "adjoint: period N in samples")
      ->default_str("fs / f0, the lowest disturbance frequency");
  AddOptional(sub, "--adjoint-gain", f->request.adjoint_gain,
              "adjoint (and fdcb --law adjoint): learning gain b > 0")
      ->default_str("--gain-fraction of eq. (8)'s bound");
  AddOptional(sub, "--gain-fraction", f->request.gain_fraction,
              "adjoint: b as this fraction of eq. (8)'s bound 1 / sup sigma_max(G)^2")
      ->default_str(DefaultNumber(kDefaultAdjointGainFraction));
  sub->add_option("--form", f->form,
                  "adjoint: causal (eq. 6 sample by sample) or batch (once per period by FFT)")
      ->type_name("{causal,batch}")
      ->default_str(ToString(adjoint.form));
  sub->add_flag("--force-gain", f->request.force_gain,
                "fdcb / adjoint: accept a gain the prediction says diverges");
  sub->add_option("-o,--output", f->request.output, "Feedforward file to write (HDF5)")
      ->required()
      ->type_name("FILE");
  AddQuietAndJson(sub, flags);
  SetExamples(sub, {"vibiso synthesize model.h5 --method sincos -o ff.h5",
                    "vibiso synthesize model.h5 --method melms --log log.h5 --mu-fraction 0.01 "
                    "-o ff.h5",
                    "vibiso synthesize model.h5 --method fdcb --frequencies 120,240 -o ff.h5"});
}

}  // namespace vibiso::cli
