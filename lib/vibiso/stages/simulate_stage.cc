#include "vibiso/stages/simulate_stage.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/resources.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/scenario/simulate_scenario.h"

namespace vibiso {

std::string SimulateSummary::BriefReport() const {
  std::ostringstream o;
  o << "simulated " << scenario << " (plant " << plant << "): " << samples << " samples at "
    << FormatNumber(fs_hz) << " Hz (" << FormatNumber(static_cast<double>(samples) / fs_hz)
    << " s), " << actuators << " actuators, " << sensors << " sensors, " << references
    << " reference channel(s)\n";
  for (int i = 0; i < sensors; ++i) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-24s RMS y %.4g %s, disturbance %.4g %s\n",
                  sensor_names[i].c_str(), y_rms(i), sensor_units[i].c_str(), disturbance_rms(i),
                  sensor_units[i].c_str());
    o << line;
  }
  o << "wrote " << output << "\n";
  return o.str();
}

bool IsScenarioFile(const std::string& scenario) {
  const std::string ext = ".toml";
  return scenario.find('/') != std::string::npos ||
         (scenario.size() >= ext.size() &&
          scenario.compare(scenario.size() - ext.size(), ext.size(), ext) == 0);
}

Scenario ResolveRequestScenario(const SimulateRequest& req) {
  if (req.scenario.empty()) {
    throw UsageError(
        "simulate: --scenario is required (a built-in name or a .toml file; "
        "vibiso simulate --list shows the built-in ones)");
  }
  std::vector<ScenarioOverride> overrides;
  for (const auto& set : req.sets) overrides.push_back({set, "--set " + set});
  if (req.duration)
    overrides.push_back({"duration_s=" + *req.duration, "--duration " + *req.duration});
  if (req.seed) overrides.push_back({"seed=" + *req.seed, "--seed " + *req.seed});
  if (!IsScenarioFile(req.scenario)) return ResolveBuiltinScenario(req.scenario, overrides);

  std::ifstream in(req.scenario, std::ios::binary);
  if (!in) throw InputError(req.scenario + ": cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(req.scenario + ": cannot read the scenario file");
  const std::string stem = std::filesystem::path(req.scenario).stem().string();
  return ResolveScenario(text.str(), req.scenario, overrides, stem);
}

namespace {
// Peak memory of a simulation per byte of its log's arrays: the arrays, the simulation's working
// copies and HDF5's chunk buffers. Measured 1.39 (222 MB peak RSS for a 160 MB log: 400 s of
// uqp-120hz); 1.5 leaves room for larger plants.
constexpr double kSimulatePeakBytesPerLogByte = 1.5;
}  // namespace

SimulateSummary RunSimulate(const SimulateRequest& req) {
  const Scenario scenario = ResolveRequestScenario(req);
  if (req.output.empty()) throw UsageError("simulate: -o/--output is required (the log to write)");
  // Fail before simulating when the log cannot be written (WriteLog checks again atomically).
  CheckOutputPath(req.output, IsScenarioFile(req.scenario) ? std::vector<std::string>{req.scenario}
                                                           : std::vector<std::string>{});
  // Refused up front when this machine cannot hold the log (below the scenario file's fixed
  // 2 GB cap on a small machine or under a cgroup limit), or its disk cannot: the log's arrays as
  // written (deflate may make them smaller; then that is an upper bound and not checked).
  const double log_bytes = static_cast<double>(scenario.samples()) *
                           scenario.log_values_per_sample * static_cast<double>(sizeof(double));
  const std::string what = "simulate: a log of " + FormatNumber(scenario.duration_s) + " s at " +
                           FormatNumber(scenario.plant.fs_hz) + " Hz";
  CheckMemoryFor(log_bytes * kSimulatePeakBytesPerLogByte, what,
                 "shorten --duration (duration_s) or lower plant.fs_hz");
  if (req.compression == 0) {
    CheckDiskFor(log_bytes, req.output, what,
                 "free some space, write it elsewhere with -o, or shorten --duration");
  }
  SimulateScenarioOptions opt;
  opt.progress = req.progress;
  Log log = SimulateScenario(scenario, opt);
  log.provenance.command_line = req.command_line;
  std::vector<std::string> protect;
  if (IsScenarioFile(req.scenario)) {
    log.provenance.inputs.push_back({req.scenario, Sha256File(req.scenario)});
    protect.push_back(req.scenario);
  }
  LogWriteOptions write;
  write.compression = req.compression;
  WriteLog(log, req.output, write, protect);

  SimulateSummary sum;
  sum.scenario = scenario.name;
  sum.plant = scenario.plant.name;
  sum.output = req.output;
  sum.fs_hz = log.fs();
  sum.samples = log.samples();
  sum.actuators = static_cast<int>(log.u.channels());
  sum.sensors = static_cast<int>(log.y.channels());
  sum.references = log.x ? static_cast<int>(log.x->channels()) : 0;
  sum.sensor_names = log.y.names;
  sum.y_rms = log.y.Rms();
  sum.disturbance_rms = log.truth->disturbance.Rms();
  sum.sensor_units = log.y.units;
  return sum;
}

}  // namespace vibiso
