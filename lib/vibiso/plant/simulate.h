// Time-domain simulation of a discrete state-space model.
#pragma once

#include <Eigen/Core>

#include "vibiso/core/state_space.h"

namespace vibiso {

// Runs x(k+1) = A x(k) + B u(k), y(k) = C x(k) + D u(k) for k = 0 .. N-1 from *state (zero if
// state is null or empty) and leaves the final state in *state, so long runs can be simulated
// block by block with identical results. u is N x m; returns N x q. No allocation per sample.
Eigen::MatrixXd SimulateDiscrete(const StateSpace& sys, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                 Eigen::VectorXd* state = nullptr);

}  // namespace vibiso
