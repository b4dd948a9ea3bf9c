#include "vibiso/replay/uncontrolled_record.h"

#include <string>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {

UncontrolledRecord UncontrolledFromTruth(const LogTruth& truth) {
  UncontrolledRecord r;
  r.y0 = truth.disturbance.data;
  if (!truth.sensor_noise.empty()) {
    if (truth.sensor_noise.data.rows() != r.y0.rows() ||
        truth.sensor_noise.data.cols() != r.y0.cols()) {
      throw InputError("truth: sensor_noise is " + std::to_string(truth.sensor_noise.samples()) +
                       " x " + std::to_string(truth.sensor_noise.channels()) +
                       ", the disturbance " + ShapeText(r.y0));
    }
    r.noise = truth.sensor_noise.data;
    r.y0 += r.noise;
  }
  return r;
}

Eigen::MatrixXd UncontrolledFromRecording(const Signals& y, const Signals& u,
                                          const ReplayPlant& plant) {
  Eigen::MatrixXd y0 = y.data;
  if (u.channels() > 0) {
    const Eigen::MatrixXd gu = PlantResponse(plant, u.data);
    if (gu.rows() != y0.rows() || gu.cols() != y0.cols()) {
      throw InputError("recorded log: the plant's response to u is " + ShapeText(gu) + ", y is " +
                       ShapeText(y0));
    }
    y0 -= gu;
  }
  return y0;
}

Eigen::MatrixXd PlantResponse(const ReplayPlant& p, const Eigen::MatrixXd& u) {
  if (const auto* ss = std::get_if<StateSpace>(&p.model)) return SimulateDiscrete(*ss, u);
  return SimulateFir(std::get<FirModel>(p.model), u);
}

}  // namespace vibiso
