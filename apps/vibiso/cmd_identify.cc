// vibiso identify: clear-box, OKID/ERA, subspace (n4sid) or FRF/FIR identification of a log into a
// model file.
//   vibiso identify LOG.h5 --method clearbox|okid|frf|n4sid [--detrend none|mean|linear]
//                   [--estimate T0:T1] [--validate-on T0:T1] [--order P|auto] [--plant-order N]
//                   [--tones F] [--model-order N] [--block-rows S] [--damping-threshold Z|auto]
//                   [--fir-taps J] [--config study.toml] [--validate other.h5]
//                   [--allow-unstable] -o MODEL.h5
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
  // CLI11 binds plain values; presence is read from the option objects.
  std::string method, solver, window, detrend;
  bool no_refine = false, allow_unstable = false;
  CLI::Option *o_method, *o_solver, *o_window, *o_detrend;
};

void Run(IdentifyFlags& f, const GlobalFlags& g) {
  IdentifyRequest& q = f.request;
  if (f.o_method->count() > 0) q.method = IdentifyMethodFromString(f.method, "--method");
  if (f.o_solver->count() > 0) q.solver = ArxSolverFromString(f.solver, "--solver");
  if (f.o_window->count() > 0) q.window = WindowKindFromString(f.window, "--window");
  if (f.no_refine) q.refine_tones = false;
  if (f.o_detrend->count() > 0) q.detrend = DetrendKindFromString(f.detrend, "--detrend");
  if (f.allow_unstable) q.allow_unstable = true;
  SetProvenance(q, g);
  PrintSummary(RunIdentify(q), g, q.output, /*json_output=*/true);
}

}  // namespace

void RegisterIdentify(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<IdentifyFlags>(
      app, flags, "identify",
      "Identify the plant and its periodic disturbances from a log (model file out)", &Run);
  sub->add_option("log", f->request.log, "The log to identify (vibiso.log HDF5)")->required();
  f->o_method = sub->add_option("--method", f->method,
                                "clearbox (ARX + disturbance modes, default), okid (OKID/ERA "
                                "state space), frf (Welch H1 FRF + FIR model) or n4sid "
                                "(subspace state space with Kalman gain)");
  f->o_detrend = sub->add_option("--detrend", f->detrend,
                                 "none, mean (default) or linear: the trend fitted on the "
                                 "estimation part and removed from u and y first");
  AddOptional(sub, "--highpass", f->request.highpass,
              "Zero-phase high-pass cut-off in Hz applied to u and y after detrending (removes "
              "slow drift and low-frequency disturbances; the plant relation is unchanged); "
              "default: off");
  AddOptional(sub, "--estimate", f->request.estimate,
              "Estimation part T0:T1 in s (a side may be empty); default: the whole record");
  AddOptional(sub, "--validate-on", f->request.validate_on,
              "Validation part T0:T1 in s; default: the estimation part (in-sample fits)");
  sub->add_flag("--allow-unstable", f->allow_unstable,
                "Write a model whose plant part is unstable instead of failing (exit 4)");
  AddOptional(sub, "--order", f->request.order,
              "ARX order p (clearbox) or observer order (okid), or 'auto': choose the model "
              "order by validation (clearbox p, okid and n4sid state order n); default: the "
              "smallest p of eq. (10) from --plant-order and --tones");
  AddOptional(sub, "--input-order", f->request.input_order,
              "clearbox: ARX input order nb (beta_i estimated for nb lags from the delay on); "
              "default: the ARX order");
  AddOptional(sub, "--input-delay", f->request.input_delay,
              "clearbox: ARX input delay nk >= 1 in samples (y(k) depends on u(k - nk) at the "
              "earliest), or 'auto' (lowest residual over nk = 1..10); default 1");
  AddOptional(sub, "--max-order", f->request.max_order,
              "--order auto: the largest order tried (default: clearbox 2 x eq. (10) or 20, "
              "okid and n4sid --plant-order or 10)");
  AddOptional(sub, "--plant-order", f->request.plant_order,
              "Upper bound n on the plant's state dimension");
  AddOptional(sub, "--tones", f->request.tones,
              "Upper bound f on the number of disturbance frequencies");
  AddOptional(sub, "--damping-threshold", f->request.damping_threshold,
              "Modes less damped than this ratio are disturbances, (0, 1], "
              "or 'auto' for the largest-gap rule (default 0.01)");
  f->o_solver = sub->add_option("--solver", f->solver,
                                "Least squares: auto (Cholesky, QR when ill-conditioned), "
                                "cholesky or qr");
  AddOptional(sub, "--model-order", f->request.model_order,
              "okid: ERA model order; n4sid: state order (default: from the singular values)");
  AddOptional(sub, "--block-rows", f->request.block_rows,
              "n4sid: block rows s, the past and future horizon in samples (default 15)");
  AddOptional(sub, "--fir-taps", f->request.fir_taps,
              "frf: FIR taps J per channel pair (default: segment length / 2)");
  AddOptional(sub, "--segment-length", f->request.segment_length,
              "frf: Welch segment length in samples (default: N/8 rounded "
              "down to a power of two)");
  AddOptional(sub, "--overlap", f->request.overlap,
              "frf: segment overlap fraction, [0, 1) (default 0.5)");
  f->o_window = sub->add_option("--window", f->window,
                                "frf: hann (default), hamming, rectangular or blackman-harris");
  sub->add_flag("--no-refine-tones", f->no_refine,
                "clearbox: skip the Ceres refinement of the disturbance tones");
  sub->add_option("--config", f->request.config,
                  "Study TOML whose [identify] table sets these options (flags win)");
  sub->add_option("--validate", f->request.validate,
                  "A second log (same channels) to validate the identified model on");
  sub->add_option("-o,--output", f->request.output, "Model file to write (HDF5)")->required();
  AddQuietAndJson(sub, flags);
}

}  // namespace vibiso::cli
