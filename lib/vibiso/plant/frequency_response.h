// Frequency response of a state-space model.
#pragma once

#include <Eigen/Core>

#include "vibiso/core/state_space.h"

namespace vibiso {

// G at frequency f Hz: C (sI - A)^-1 B + D with s = j 2 pi f for continuous models and
// z = e^{j 2 pi f dt} for discrete ones. q x m complex. Throws NumericalError if sI - A is
// singular at f (a pole on the axis).
Eigen::MatrixXcd FrequencyResponse(const StateSpace& sys, double f_hz);

}  // namespace vibiso
