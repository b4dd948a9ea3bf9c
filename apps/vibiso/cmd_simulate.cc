// vibiso simulate: run a built-in or TOML scenario on a built-in plant and write a log.
//   vibiso simulate --scenario NAME|file.toml [--duration S] [--seed N] [--set key=value ...]
//                   -o log.h5
//   vibiso simulate --list
// Binds flags to SimulateRequest and calls RunSimulate (lib/vibiso/scenario/simulate_scenario.h).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli.h"
#include "vibiso/core/error.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/scenario/simulate_scenario.h"
#include "vibiso/stages/simulate_stage.h"

namespace vibiso::cli {
namespace {

struct SimulateFlags {
  std::string scenario;
  std::vector<std::string> sets;
  std::string duration, seed;
  std::string output;
  int compression = 0;
  bool list = false;
};

void PrintList(bool json) {
  const auto list = ListBuiltinScenarios();
  if (json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& s : list) {
      j.push_back({{"name", s.name},
                   {"plant", s.plant},
                   {"sample_rate_hz", s.fs_hz},
                   {"duration_s", s.duration_s},
                   {"summary", s.summary}});
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  size_t wn = 4, wp = 5;
  for (const auto& s : list) {
    wn = std::max(wn, s.name.size());
    wp = std::max(wp, s.plant.size());
  }
  for (const auto& s : list) {
    std::printf("%-*s  %-*s  %7s Hz  %7s s  %s\n", static_cast<int>(wn), s.name.c_str(),
                static_cast<int>(wp), s.plant.c_str(), FormatNumber(s.fs_hz).c_str(),
                FormatNumber(s.duration_s).c_str(), s.summary.c_str());
  }
}

void Run(SimulateFlags& f, const GlobalFlags& g) {
  if (f.list) {
    if (!f.scenario.empty() || !f.output.empty()) {
      throw UsageError("simulate: --list takes no --scenario or -o");
    }
    PrintList(g.json);
    return;
  }
  SimulateRequest req;
  req.scenario = f.scenario;
  req.sets = f.sets;
  if (!f.duration.empty()) req.duration = f.duration;
  if (!f.seed.empty()) req.seed = f.seed;
  req.output = f.output;
  req.compression = f.compression;
  SetProvenance(req, g);
  const SimulateSummary s = RunSimulate(req);
  if (g.json) {
    nlohmann::json rms = nlohmann::json::array();
    for (int i = 0; i < s.sensors; ++i) {
      rms.push_back({{"sensor", s.sensor_names[i]},
                     {"y_rms", s.y_rms(i)},
                     {"disturbance_rms", s.disturbance_rms(i)},
                     {"unit", s.sensor_units[i]}});
    }
    nlohmann::json j = {{"scenario", s.scenario},
                        {"plant", s.plant},
                        {"sample_rate_hz", s.fs_hz},
                        {"n_samples", s.samples},
                        {"duration_s", static_cast<double>(s.samples) / s.fs_hz},
                        {"channels", {{"u", s.actuators}, {"y", s.sensors}, {"x", s.references}}},
                        {"sensors", rms},
                        {"output", s.output}};
    std::cout << j.dump(2) << "\n";
  } else if (!g.quiet) {
    std::fputs(s.BriefReport().c_str(), stderr);
  }
}

}  // namespace

void RegisterSimulate(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<SimulateFlags>(
      app, flags, "simulate",
      "Simulate a built-in or TOML scenario on a built-in plant and write a log", &Run);
  sub->add_option("--scenario", f->scenario,
                  "Built-in scenario name (see --list) or a scenario .toml file")
      ->type_name("NAME|FILE");
  // Text, not numbers, here: the stage reads them as it reads `--set duration_s=...`, with the
  // same checks and messages.
  sub->add_option("--duration", f->duration, "Record length in seconds (sets duration_s)")
      ->type_name("FLOAT")
      ->default_str("the scenario's");
  sub->add_option("--seed", f->seed, "Random seed, a non-negative integer (sets seed)")
      ->type_name("INT")
      ->default_str("the scenario's");
  AddList(sub, "--set", f->sets,
          "Override a scenario key: key.path=value, e.g. "
          "disturbance.tones.0.frequency_hz=130 (repeatable; docs/scenarios.md)",
          List::kRepeated)
      ->type_name("KEY=VALUE");
  sub->add_option("-o,--output", f->output, "Log file to write (HDF5)")->type_name("FILE");
  sub->add_option("--compression", f->compression, "Deflate level of the log, 0 (off) .. 9")
      ->check(DeflateLevel())
      ->capture_default_str();
  sub->add_flag("--list", f->list, "List the built-in scenarios, one per line, and exit");
  AddQuietAndJson(sub, flags);
  SetExamples(sub, {"vibiso simulate --list", "vibiso simulate --scenario uqp-120hz -o log.h5",
                    "vibiso simulate --scenario uqp-120hz --duration 10 --seed 3 "
                    "--set disturbance.tones.0.frequency_hz=130 -o log.h5"});
}

}  // namespace vibiso::cli
