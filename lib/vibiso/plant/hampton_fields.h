// Internal to plant/: the parameters every Hampton et al. 1992 model shares (the experiment's
// mass on the umbilicals' stiffness and damping, and the actuator's force constant), for the
// parameter tables of the simulation models (hampton.cc) and the LQ design models (hampton_lq.cc).
#pragma once

#include <vector>

#include "vibiso/plant/param_table.h"

namespace vibiso::plant_internal {

// P has double members mass, stiffness, damping and alpha.
template <typename P>
std::vector<ParamField<P>> HamptonSingleMassFields() {
  return {
      {"mass", &P::mass, 0, kInf, true, "kg"},
      {"stiffness", &P::stiffness, 0, kInf, true, "N/m"},
      {"damping", &P::damping, 0, kInf, false, "N s/m"},
      {"alpha", &P::alpha, 0, kInf, true, "N/A"},
  };
}

}  // namespace vibiso::plant_internal
