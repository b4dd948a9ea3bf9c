#include "vibiso/scenario/simulate_scenario.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/progress.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {
namespace {

Signals MakeSignals(Eigen::Index rows, double fs, std::vector<std::string> names,
                    std::vector<std::string> units) {
  Signals s;
  s.data.resize(rows, static_cast<Eigen::Index>(names.size()));
  s.fs = fs;
  s.names = std::move(names);
  s.units = std::move(units);
  return s;
}

std::vector<std::string> Prefixed(const std::string& prefix, const std::vector<std::string>& v) {
  std::vector<std::string> out;
  for (const auto& x : v) out.push_back(prefix + x);
  return out;
}

}  // namespace

Log SimulateScenario(const Scenario& s, const SimulateScenarioOptions& options) {
  const PlantModel model = MakeBuiltinPlant(s.plant.name, s.plant.parameters);
  const double fs = s.plant.fs_hz;
  const double dt = 1.0 / fs;
  const StateSpace truth_plant = DiscretizeZoh(model.plant, dt);
  const DiscretePlant joint = DiscretizePlantZoh(model, dt);
  StateSpace dist_path;  // w -> y
  dist_path.A = joint.plant.A;
  dist_path.B = joint.Bw;
  dist_path.C = joint.plant.C;
  dist_path.D = joint.Dw;
  dist_path.dt = dt;

  const int m = static_cast<int>(model.plant.inputs());
  const int q = static_cast<int>(model.plant.outputs());
  const int d = static_cast<int>(model.Bw.cols());
  const std::int64_t n = s.samples();
  const std::int64_t settle = std::llround(s.settle_s * fs);

  DisturbanceGenerator dist(s.disturbance, d, fs, s.seed, -settle);
  SensorDisturbanceGenerator sensor_dist(s.sensor_disturbance, q, fs, 0);
  SensorNoiseGenerator noise(s.sensor_noise.rms, s.seed);
  ExcitationGenerator exc(s.excitation, m, fs, model.actuator_limit, s.seed);
  ReferenceGenerator ref(s.reference, d, fs, 0);
  const int r = ref.channels();

  Log log;
  log.u = MakeSignals(n, fs, model.plant.input_names, model.plant.input_units);
  log.y = MakeSignals(n, fs, model.plant.output_names, model.plant.output_units);
  if (r > 0) {
    if (s.reference.type == ReferenceType::kDrive) {
      log.x =
          MakeSignals(n, fs, Prefixed("drive_", model.disturbance_names), model.disturbance_units);
    } else {
      log.x = MakeSignals(n, fs, {"tachometer"}, {"V"});
    }
  }
  LogTruth truth;
  truth.disturbance = MakeSignals(n, fs, model.plant.output_names, model.plant.output_units);
  truth.sensor_noise = MakeSignals(n, fs, model.plant.output_names, model.plant.output_units);
  truth.plant = truth_plant;
  truth.scenario = ScenarioToToml(s);
  truth.description = DescribeScenario(s) + " Plant: " + model.description;

  const Eigen::Index block =
      static_cast<Eigen::Index>(std::max<std::int64_t>(1, options.block_rows));
  Eigen::MatrixXd w(block, d), sd(block, q), u(block, m), x(block, r);
  Eigen::VectorXd xw = Eigen::VectorXd::Zero(dist_path.states());
  Eigen::VectorXd xu = Eigen::VectorXd::Zero(truth_plant.states());

  Progress progress("simulate " + s.name, settle + n, options.progress);
  // Settle: the disturbance path alone, outputs discarded, so t = 0 starts in steady state.
  for (std::int64_t k = 0; k < settle; k += block) {
    const Eigen::Index rows = static_cast<Eigen::Index>(std::min<std::int64_t>(block, settle - k));
    dist.Next(w.topRows(rows));
    SimulateDiscrete(dist_path, w.topRows(rows), &xw);
    progress.Update(k + rows);
  }
  for (std::int64_t k = 0; k < n; k += block) {
    const Eigen::Index rows = static_cast<Eigen::Index>(std::min<std::int64_t>(block, n - k));
    auto wb = w.topRows(rows);
    dist.Next(wb);
    sensor_dist.Next(sd.topRows(rows));
    auto dblk = truth.disturbance.data.middleRows(k, rows);
    dblk = SimulateDiscrete(dist_path, wb, &xw) + sd.topRows(rows);

    auto ub = log.u.data.middleRows(k, rows);
    exc.Next(ub);
    auto nb = truth.sensor_noise.data.middleRows(k, rows);
    noise.Next(nb);
    log.y.data.middleRows(k, rows) = (SimulateDiscrete(truth_plant, ub, &xu) + dblk) + nb;
    if (r > 0) {
      ref.Next(wb, x.topRows(rows));
      log.x->data.middleRows(k, rows) = x.topRows(rows);
    }
    progress.Update(settle + k + rows);
  }
  progress.Finish();

  log.truth = std::move(truth);
  log.provenance.options = log.truth->scenario;
  return log;
}

}  // namespace vibiso
