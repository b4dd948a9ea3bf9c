// Helpers shared by the plant tests and the scenario tests that check against a plant model.
#pragma once

#include <Eigen/Core>
#include <complex>

#include "vibiso/core/state_space.h"

namespace vibiso::testing {

// Z(jw) = K + jw C - w^2 M from a structure's stiffness, damping and mass matrices (members K, C
// and M), independent of any state-space assembly.
template <typename Structure>
Eigen::MatrixXcd MechanicalImpedance(const Structure& s, double w) {
  using cd = std::complex<double>;
  return s.K.template cast<cd>() + cd(0, w) * s.C.template cast<cd>() -
         w * w * s.M.template cast<cd>();
}

// The disturbance path w -> y of a plant (a PlantModel or a DiscretePlant): its state space with
// Bw and Dw in place of the control inputs (whose names and units no longer apply).
template <typename Plant>
StateSpace DisturbancePath(const Plant& m) {
  StateSpace w = m.plant;
  w.B = m.Bw;
  w.D = m.Dw;
  w.input_names.clear();
  w.input_units.clear();
  return w;
}

}  // namespace vibiso::testing
