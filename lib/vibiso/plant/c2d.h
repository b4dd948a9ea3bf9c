// Continuous to discrete conversion.
#pragma once

#include <Eigen/Core>

#include "vibiso/core/state_space.h"
#include "vibiso/plant/plant_model.h"

namespace vibiso {

// Exact zero-order-hold discretisation with sample time dt > 0 s:
//   Ad = e^{A dt},  Bd = int_0^dt e^{A s} ds B,
// both from one matrix exponential of the block matrix [[A, B], [0, 0]] dt (Van Loan), which
// also handles singular A (integrators). C and D are unchanged; names/units are carried over.
// Throws UsageError if dt <= 0 or `continuous` is already discrete.
StateSpace DiscretizeZoh(const StateSpace& continuous, double dt);

// A PlantModel discretised with a zero-order hold on both the actuators u and the disturbance
// sources w (w held constant over each sample, like u):
//   x(k+1) = Ad x(k) + Bd u(k) + Bwd w(k),   y(k) = C x(k) + D u(k) + Dw w(k).
struct DiscretePlant {
  StateSpace plant;    // Ad, Bd, C, D; dt > 0; names/units as the continuous plant
  Eigen::MatrixXd Bw;  // n x d, Bwd
  Eigen::MatrixXd Dw;  // q x d, unchanged
};

// Discretises [B Bw] jointly with DiscretizeZoh. Throws UsageError for dt <= 0 and InputError if
// Bw/Dw do not fit the plant.
DiscretePlant DiscretizePlantZoh(const PlantModel& model, double dt);

}  // namespace vibiso
