// The steady-state Kalman predictor of the digital lqff controller (control/lq/lqff_controller.h).
// Hampton et al. 1992 take the states as accessible ("Physical Realizability of the Control",
// after eq. 44); a rig measures a few sensors instead, so the controller estimates the design
// model's state from them. Not in the paper: standard stationary Kalman prediction.
//
// Noise model on the sampled design model (lq/lqff_implementation.h), v white, unit variance:
//   x(k+1) = Ad x(k) + Bd (u(k) + s_u v_u(k)) + Ed (w(k) + s_w v_w(k))
//   y(k)   = Cy x(k) + ... + diag(s_y) v_y(k)
//   Qn = s_w^2 Ed Ed' + s_u^2 Bd Bd',   Rn = diag(s_y^2)
// The prediction error covariance X solves the filter DARE (the dual of the control DARE, solved
// by control/lq/riccati.h on (Ad', Cy')):
//   X = Ad X Ad' - Ad X Cy' (Rn + Cy X Cy')^-1 Cy X Ad' + Qn,
//   L = Ad X Cy' (Rn + Cy X Cy')^-1,
// and the estimation error e = x - xh follows e(k+1) = (Ad - L Cy) e(k) + noise.
//
// A state the controller knows exactly (known_state, e.g. the actuator current that is the
// controller's own integrator in model sdof-accel) is not estimated: its row of L is zero and it
// is left out of the error dynamics (its error is zero).
#pragma once

#include <Eigen/Core>
#include <string>

#include "vibiso/control/lq/lqff_implementation.h"
#include "vibiso/control/lq/riccati.h"

namespace vibiso {

struct LqffPredictorOptions {
  double process_noise = 0.0;    // s_w, rms of w per sample, disturbance unit, > 0
  double input_noise = 0.0;      // s_u, rms of the input, input unit, > 0
  Eigen::VectorXd sensor_noise;  // q: s_y per sensor, sensor units, each > 0
  // The index of a state known exactly (0 <= known_state < n), or -1 for none.
  Eigen::Index known_state = -1;
};

struct LqffPredictor {
  Eigen::MatrixXd L;               // n x q predictor gain (row known_state zero)
  RiccatiResult filter;            // X = prediction error covariance, K = L' before zeroing
  Eigen::MatrixXd error_dynamics;  // Ad - L Cy without the known state's row and column
  double spectral_radius = 0.0;    // max |eig(error_dynamics)|; < 1 for a stable predictor
};

// model: Ad, Bd, Ed (m = d = 1); Cy q x n. UsageError for shapes or options that disagree
// (naming the option); NumericalError from the DARE (no stabilising solution: (Ad, Cy) not
// detectable). An unstable result is returned as it is: check it with CheckPredictor.
LqffPredictor DesignLqffPredictor(const SampledLqffModel& model,
                                  const Eigen::Ref<const Eigen::MatrixXd>& Cy,
                                  const LqffPredictorOptions& options);

// NumericalError "the state predictor is not stable (spectral radius <r>)" unless
// predictor.spectral_radius < 1.
void CheckPredictor(const LqffPredictor& predictor);

// The state that is the actuator current when the command is the current itself: current =
// current_row x + current_input u with current_input == 0 and current_row a unit row (one entry
// of magnitude 1, the rest 0). Returns its index, or -1.
Eigen::Index KnownCurrentState(const Eigen::Ref<const Eigen::RowVectorXd>& current_row,
                               double current_input);

}  // namespace vibiso
