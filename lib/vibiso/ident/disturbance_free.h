// Disturbance-free model and disturbance effect (Agrawal & Chen 2004, eqs. 15-16).
//
// The corrupted ARX (fitted to data containing periodic disturbances) has the disturbances as
// undamped modes. They are removed in the real modal form of A_p: with A_p V = V D (V real, D
// block diagonal with 1x1 blocks for real and 2x2 blocks [a b; -b a] for complex pairs a +- ib),
// the retained blocks give the reduced model
//   A_r = D_kk,  B_r = (V^-1 B_p)_k,  C_r = (C_p V)_:k,
// all real. It is converted back to an ARX of the same order p exactly (the deadbeat-observer
// form): alpha_bar solves  C_r A_r^p = sum_{i=1..p} alpha_bar_i C_r A_r^(p-i)  (minimum-norm
// solution through the observability matrix O_p = [C_r; C_r A_r; ...; C_r A_r^(p-1)]), and
//   beta_bar_j = h_j - sum_{i<j} alpha_bar_i h_{j-i},   h_j = C_r A_r^(j-1) B_r   (j = 1..p),
// so the ARX's Markov parameters equal the reduced model's for every lag. Then (eq. 16)
//   eta(k) = y(k) - sum alpha_bar_i y(k-i) - sum beta_bar_i u(k-i).
// See docs/algorithms.md, "Disturbance-free model".
#pragma once

#include <Eigen/Core>

#include "vibiso/core/state_space.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

struct DisturbanceFreeModel {
  ArxModel model;           // alpha_bar, beta_bar, same order p and dt as the corrupted model
  StateSpace reduced;       // A_r, B_r, C_r (real modal form, disturbance modes removed), D = 0
  int removed_modes = 0;    // eigenvalues removed (a complex pair counts 2)
  double fit_residual = 0;  // |C_r A_r^p - M O_p| / |C_r A_r^p| of the alpha_bar solve
};

// Removes every eigenvalue of the canonical form of `corrupted` that is a disturbance mode
// (IsDisturbanceMode in modes.h, at fs = 1 / dt: damping ratio below damping_threshold and not
// outside the unit circle), and converts back to ARX. Throws
// UsageError for a threshold outside (0, 1] or a model without dt, NumericalError when the modal
// basis is singular or the reduced model cannot be written as an order-p ARX (fit_residual >
// 1e-8: reduced model not observable within p steps).
DisturbanceFreeModel RemoveDisturbanceModes(const ArxModel& corrupted, double damping_threshold);

// eta(k) of eq. (16) for k = p .. N-1, (N - p) x q, from y (N x q) and u (N x m).
Eigen::MatrixXd DisturbanceEffect(const ArxModel& disturbance_free,
                                  const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  const Eigen::Ref<const Eigen::MatrixXd>& u);

}  // namespace vibiso
