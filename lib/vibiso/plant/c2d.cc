#include "vibiso/plant/c2d.h"

#include <cmath>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "vibiso/core/error.h"

namespace vibiso {

StateSpace DiscretizeZoh(const StateSpace& continuous, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw UsageError("DiscretizeZoh: sample time dt must be > 0 s and finite, got " +
                     std::to_string(dt));
  }
  if (!continuous.continuous()) {
    throw UsageError(
        "DiscretizeZoh: model is already discrete (dt = " + std::to_string(continuous.dt) + " s)");
  }
  continuous.Validate("DiscretizeZoh: continuous model");
  const Eigen::Index n = continuous.states();
  const Eigen::Index m = continuous.inputs();

  // Van Loan: exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]; no inverse of A, so integrators and
  // other singular A are handled exactly.
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(n + m, n + m);
  block.topLeftCorner(n, n) = continuous.A * dt;
  block.topRightCorner(n, m) = continuous.B * dt;
  const Eigen::MatrixXd e = block.exp();

  StateSpace d = continuous;
  d.A = e.topLeftCorner(n, n);
  d.B = e.topRightCorner(n, m);
  d.dt = dt;
  if (!d.A.allFinite() || !d.B.allFinite()) {
    throw NumericalError("DiscretizeZoh: matrix exponential overflowed (|A| dt too large?)");
  }
  return d;
}

DiscretePlant DiscretizePlantZoh(const PlantModel& model, double dt) {
  const Eigen::Index n = model.plant.states();
  const Eigen::Index m = model.plant.inputs();
  const Eigen::Index d = model.Bw.cols();
  if (model.Bw.rows() != n || model.Dw.rows() != model.plant.outputs() || model.Dw.cols() != d) {
    throw InputError("DiscretizePlantZoh: plant '" + model.name +
                     "': Bw must be n x d and Dw q x d with matching d");
  }
  // Discretise actuators and disturbance sources together so both see the same hold.
  StateSpace joint = model.plant;
  joint.B.resize(n, m + d);
  joint.B << model.plant.B, model.Bw;
  joint.D.resize(model.plant.outputs(), m + d);
  joint.D << model.plant.D, model.Dw;
  joint.input_names.clear();
  joint.input_units.clear();
  const StateSpace jd = DiscretizeZoh(joint, dt);

  DiscretePlant out;
  out.plant = model.plant;
  out.plant.A = jd.A;
  out.plant.B = jd.B.leftCols(m);
  out.plant.dt = dt;
  out.Bw = jd.B.rightCols(d);
  out.Dw = model.Dw;
  return out;
}

}  // namespace vibiso
