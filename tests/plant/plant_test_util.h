// Helpers shared by the plant tests and the scenario tests that check against a plant model.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <cstdint>
#include <initializer_list>

#include "vibiso/core/state_space.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/random_mimo.h"

namespace vibiso::testing {

// The continuous plant of MakeRandomMimo with `states`, `inputs` and `outputs`, a random D of scale
// `feedthrough` (0: strictly proper) and `seed`; the other parameters at their defaults.
inline StateSpace RandomMimoPlant(int states, int inputs, int outputs, double feedthrough,
                                  std::uint64_t seed) {
  return MakeRandomMimo(RandomMimoParamsWithOverrides({{"states", states},
                                                       {"inputs", inputs},
                                                       {"outputs", outputs},
                                                       {"feedthrough", feedthrough},
                                                       {"seed", static_cast<double>(seed)}}))
      .plant;
}

// Z(jw) = K + jw C - w^2 M from a structure's stiffness, damping and mass matrices (members K, C
// and M), independent of any state-space assembly.
template <typename Structure>
Eigen::MatrixXcd MechanicalImpedance(const Structure& s, double w) {
  using cd = std::complex<double>;
  return s.K.template cast<cd>() + cd(0, w) * s.C.template cast<cd>() -
         w * w * s.M.template cast<cd>();
}

// At each frequency f (Hz) of `hz`, the plant's response is within tol |G| (Frobenius norms) of
// G = expected(w, Z) from the structure's mechanical impedance Z(jw), w = 2 pi f.
template <typename Structure, typename Expected>
void ExpectResponseFromImpedance(const StateSpace& plant, const Structure& s,
                                 std::initializer_list<double> hz, double tol,
                                 const Expected& expected) {
  for (double f : hz) {
    const double w = 2 * M_PI * f;
    const Eigen::MatrixXcd g = expected(w, MechanicalImpedance(s, w));
    EXPECT_LT((FrequencyResponse(plant, f) - g).norm(), tol * g.norm()) << f << " Hz";
  }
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
