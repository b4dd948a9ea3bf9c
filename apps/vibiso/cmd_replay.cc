// vibiso replay: run a feedforward controller in closed loop against a plant (replay file out).
//   vibiso replay --model MODEL.h5 --ff FF.h5 --log LOG.h5 [options] -o REPLAY.h5
// Binds flags to ReplayRequest and calls RunReplay (lib/vibiso/stages/replay_stage.h).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli.h"
#include "vibiso/core/error.h"
#include "vibiso/stages/replay_stage.h"

namespace vibiso::cli {
namespace {

struct ReplayFlags {
  ReplayRequest request;
  std::string plant = "auto";
};

ReplayPlantChoice ReplayPlantFromString(const std::string& name) {
  if (name == "auto") return ReplayPlantChoice::kAuto;
  if (name == "truth") return ReplayPlantChoice::kTruth;
  if (name == "model") return ReplayPlantChoice::kModel;
  throw UsageError("--plant: expected auto, truth or model, got '" + name + "'");
}

void Run(ReplayFlags& f, const GlobalFlags& g) {
  ReplayRequest& q = f.request;
  q.plant = ReplayPlantFromString(f.plant);
  SetProvenance(q, g);
  PrintSummary(RunReplay(q), g, q.output);
}

}  // namespace

void RegisterReplay(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<ReplayFlags>(
      app, flags, "replay",
      "Run a feedforward controller in closed loop against a plant (replay file out)", &Run);
  sub->add_option("--model", f->request.model,
                  "The model file (vibiso identify's output); needed for --plant model and "
                  "recorded logs")
      ->type_name("FILE");
  sub->add_option("--ff", f->request.ff, "The feedforward file (vibiso synthesize's output)")
      ->required()
      ->type_name("FILE");
  sub->add_option("--log", f->request.log, "The log whose disturbance is replayed")
      ->required()
      ->type_name("FILE");
  sub->add_option("--plant", f->plant,
                  "auto (truth for simulated logs, else model), truth (the log's true plant) or "
                  "model (the identified one)")
      ->type_name("{auto,truth,model}")
      ->capture_default_str();
  AddOptional(sub, "--saturation", f->request.saturation,
              "Actuator limit |u| <= V: 'none', one value or one per actuator")
      ->type_name("V[,V...]|none")
      ->default_str("the simulated plant's limit");
  AddOptional(sub, "--rate-limit", f->request.rate_limit,
              "Actuator rate limit in units/s: 'none', one value or one per actuator")
      ->type_name("V[,V...]|none")
      ->default_str("none");
  AddOptional(sub, "--window", f->request.window, "Steady-state window T0:T1 in s")
      ->type_name("T0:T1")
      ->default_str("after convergence");
  AddList(sub, "--eval-window", f->request.eval_windows,
          "Further named window NAME=T0:T1 to report (repeatable)", List::kRepeated)
      ->type_name("NAME=T0:T1");
  AddList(sub, "--tones", f->request.tones_hz,
          "Tone frequencies in Hz for the line reductions, comma-separated or repeated",
          List::kCommas)
      ->type_name("HZ,...")
      ->default_str("the model's tones");
  AddOptional(sub, "--band", f->request.band,
              "Band LO:HI in Hz of the broadband figures (RMS, attenuation, convergence); "
              "either side may be empty")
      ->type_name("LO:HI")
      ->default_str(
          "from fs/1000, raised on a recorded log to where the model's error on the "
          "excitation no longer dominates");
  sub->add_flag("--keep-clipped", f->request.keep_clipped,
                "Recorded logs: keep clipped sensor samples as recorded (otherwise the "
                "uncontrolled record is filled across them from a local fit of the tones)");
  sub->add_flag("--allow-unit-mismatch", f->request.allow_unit_mismatch,
                "Accept channel units that differ between the log, the model and the design");
  sub->add_option("--unit-scale", f->request.unit_scale,
                  "Multiply the log's groups first, e.g. y=1e-3 for a log in mV against a design "
                  "in V (comma-separated GROUP=FACTOR, groups y, u, x)")
      ->type_name("GROUP=X,...");
  sub->add_option("--snapshot-interval", f->request.snapshot_interval_s,
                  "Seconds between controller snapshots")
      ->capture_default_str();
  sub->add_option("--divergence-db", f->request.divergence_db,
                  "Divergence trip: dB above the uncontrolled level over 0.1 s")
      ->capture_default_str();
  sub->add_option("--adapt-start", f->request.adapt_start_s, "Adaptation starts at this time, s")
      ->capture_default_str();
  sub->add_flag("--allow-divergence", f->request.allow_divergence,
                "Write the record even when the loop diverged (exit 0)");
  sub->add_option("-o,--output", f->request.output, "Replay file to write (HDF5)")
      ->required()
      ->type_name("FILE");
  AddQuietAndJson(sub, flags);
  SetExamples(sub, {"vibiso replay --model model.h5 --ff ff.h5 --log log.h5 -o replay.h5",
                    "vibiso replay --ff ff.h5 --log log.h5 --plant truth --tones 120,240 "
                    "--window 10:20 -o replay.h5"});
}

}  // namespace vibiso::cli
