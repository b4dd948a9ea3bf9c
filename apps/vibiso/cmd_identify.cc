// vibiso identify: clear-box, OKID/ERA, subspace (n4sid) or FRF/FIR identification of a log into a
// model file.
//   vibiso identify LOG.h5 --method clearbox|okid|frf|n4sid [--detrend none|mean|linear]
//                   [--estimate T0:T1] [--validate-on T0:T1] [--order P|auto] [--plant-order N]
//                   [--max-tones F] [--model-order N] [--block-rows S] [--damping-threshold Z|auto]
//                   [--fir-taps J] [--config study.toml] [--validate other.h5]
//                   [--frequencies HZ,...] [--disturbance-frequencies HZ,...] [--allow-unstable]
//                   -o MODEL.h5
// Binds flags to IdentifyRequest and calls RunIdentify (lib/vibiso/stages/identify_stage.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli.h"
#include "vibiso/stages/identify_stage.h"

namespace vibiso::cli {
namespace {

struct IdentifyFlags {
  IdentifyRequest request;
  // Choices are parsed in Run (unset = the study file's value or the default).
  std::optional<std::string> method, solver, welch_window, detrend;
  bool no_refine = false, allow_unstable = false;
};

void Run(IdentifyFlags& f, const GlobalFlags& g) {
  IdentifyRequest& q = f.request;
  if (f.method) q.method = IdentifyMethodFromString(*f.method, "--method");
  if (f.solver) q.solver = ArxSolverFromString(*f.solver, "--solver");
  if (f.welch_window) q.window = WindowKindFromString(*f.welch_window, "--welch-window");
  if (f.no_refine) q.refine_tones = false;
  if (f.detrend) q.detrend = DetrendKindFromString(*f.detrend, "--detrend");
  if (f.allow_unstable) q.allow_unstable = true;
  SetProvenance(q, g);
  PrintSummary(RunIdentify(q), g, q.output, /*json_output=*/true);
}

}  // namespace

void RegisterIdentify(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<IdentifyFlags>(
      app, flags, "identify",
      "Identify the plant and its periodic disturbances from a log (model file out)", &Run);
  const IdentifyOptions defaults;
  sub->add_option("log", f->request.log, "The log to identify (vibiso.log HDF5)")
      ->required()
      ->type_name("FILE");
  AddOptional(sub, "--method", f->method,
              "clearbox (ARX + disturbance modes), okid (OKID/ERA state space), frf (Welch H1 "
              "FRF + FIR model) or n4sid (subspace state space with Kalman gain)")
      ->type_name("{clearbox,okid,frf,n4sid}")
      ->default_str(ToString(defaults.method));
  AddOptional(sub, "--detrend", f->detrend,
              "The trend fitted on the estimation part and removed from u and y first")
      ->type_name("{none,mean,linear}")
      ->default_str(ToString(defaults.detrend));
  AddOptional(sub, "--highpass", f->request.highpass,
              "Zero-phase high-pass cut-off in Hz applied to u and y after detrending (removes "
              "slow drift and low-frequency disturbances; the plant relation is unchanged)")
      ->type_name("HZ")
      ->default_str("off");
  AddList(sub, "--disturbance-frequencies", f->request.disturbance_frequencies,
          "okid, n4sid, frf: the periodic disturbance's frequencies in Hz, fitted as tones on the "
          "estimation part and removed from u and y before identification (a method without a "
          "disturbance model would take them for plant)",
          List::kCommas)
      ->type_name("HZ,...")
      ->default_str("none");
  AddOptional(sub, "--estimate", f->request.estimate,
              "Estimation part T0:T1 in s (a side may be empty)")
      ->type_name("T0:T1")
      ->default_str("the whole record");
  AddOptional(sub, "--validate-on", f->request.validate_on, "Validation part T0:T1 in s")
      ->type_name("T0:T1")
      ->default_str("the estimation part (in-sample fits)");
  AddList(sub, "--frequencies", f->request.frequencies_hz,
          "The controlled frequencies: the plant's response there is estimated from the log's "
          "spectra with its standard error (/frequency_points; synthesize --plant fd); Hz, "
          "comma-separated or repeated",
          List::kCommas)
      ->type_name("HZ,...")
      ->default_str("the fitted tones (clearbox)");
  sub->add_flag("--allow-unstable", f->allow_unstable,
                "Write a model whose plant part is unstable instead of failing (exit 4)");
  AddOptional(sub, "--order", f->request.order,
              "ARX order p (clearbox) or observer order (okid), or 'auto': choose the model "
              "order by validation (clearbox p, okid and n4sid state order n)")
      ->type_name("INT|auto")
      ->default_str("the smallest p of eq. (10) from --plant-order and --max-tones");
  AddOptional(sub, "--input-order", f->request.input_order,
              "clearbox: ARX input order nb (beta_i estimated for nb lags from the delay on)")
      ->default_str("the ARX order");
  AddOptional(sub, "--input-delay", f->request.input_delay,
              "clearbox: ARX input delay nk >= 1 in samples (y(k) depends on u(k - nk) at the "
              "earliest), or 'auto' (lowest residual over nk = 1..10)")
      ->type_name("INT|auto")
      ->default_str(std::to_string(defaults.input_delay));
  AddOptional(sub, "--max-order", f->request.max_order, "--order auto: the largest order tried")
      ->default_str("clearbox 2 x eq. (10) or 20, okid and n4sid --plant-order or 10");
  AddOptional(sub, "--plant-order", f->request.plant_order,
              "Upper bound n on the plant's state dimension");
  const auto set_tones = [f = f](int v) { f->request.tones = v; };
  AddOptional(sub, "--max-tones", f->request.tones,
              "Upper bound f on the number of disturbance frequencies");
  AddDeprecatedName<int>(sub, "--tones", "--max-tones", set_tones);
  AddOptional(sub, "--damping-threshold", f->request.damping_threshold,
              "Modes less damped than this ratio are disturbances, (0, 1], or 'auto' for the "
              "largest-gap rule")
      ->type_name("FLOAT|auto")
      ->default_str(DefaultNumber(defaults.damping_threshold));
  AddOptional(sub, "--solver", f->solver,
              "Least squares: auto (Cholesky, QR when ill-conditioned), cholesky or qr")
      ->type_name("{auto,cholesky,qr}")
      ->default_str(ToString(defaults.solver));
  AddOptional(sub, "--model-order", f->request.model_order,
              "okid: ERA model order; n4sid: state order")
      ->default_str("from the singular values");
  AddOptional(sub, "--block-rows", f->request.block_rows,
              "n4sid: block rows s, the past and future horizon in samples")
      ->default_str(std::to_string(defaults.block_rows));
  AddOptional(sub, "--fir-taps", f->request.fir_taps, "frf: FIR taps J per channel pair")
      ->default_str("segment length / 2");
  AddOptional(sub, "--segment-length", f->request.segment_length,
              "frf: Welch segment length in samples")
      ->default_str("N/8 rounded down to a power of two");
  AddOptional(sub, "--overlap", f->request.overlap, "frf: segment overlap fraction, [0, 1)")
      ->default_str(DefaultNumber(defaults.welch.overlap));
  AddOptional(sub, "--welch-window", f->welch_window, "frf: the Welch segments' window")
      ->type_name("{hann,hamming,rectangular,blackman-harris}")
      ->default_str(ToString(defaults.welch.window));
  AddDeprecatedName<std::string>(sub, "--window", "--welch-window",
                                 [f = f](const std::string& v) { f->welch_window = v; });
  sub->add_flag("--no-refine-tones", f->no_refine,
                "clearbox: skip the Ceres refinement of the disturbance tones");
  sub->add_option("--config", f->request.config,
                  "Study TOML whose [identify] table sets these options (flags win)")
      ->type_name("FILE");
  sub->add_option("--validate", f->request.validate,
                  "A second log (same channels) to validate the identified model on")
      ->type_name("FILE");
  sub->add_option("-o,--output", f->request.output, "Model file to write (HDF5)")
      ->required()
      ->type_name("FILE");
  AddQuietAndJson(sub, flags);
  SetExamples(sub, {"vibiso identify log.h5 --method clearbox -o model.h5",
                    "vibiso identify log.h5 --method okid --order auto --estimate :20 -o model.h5",
                    "vibiso identify log.h5 --method okid --plant-order 24 --model-order 30 "
                    "--disturbance-frequencies 60,120,180 -o model.h5",
                    "vibiso identify log.h5 --method frf --segment-length 4096 -o fir.h5"});
}

}  // namespace vibiso::cli
