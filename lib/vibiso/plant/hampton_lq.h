// The five continuous-time LQ design models of Hampton et al. 1992 ("MATHEMATICAL MODELS",
// eqs. 1-12), each in the paper's form  x' = A x + B u + f  (eq. 1, 12a)  with f = E w, and the
// state weight W1 of the cost  J = 1/2 int (x' W1 x + W3 u^2) dt  (eq. 12b).
//
// Parameters are SI (m, s, kg, N, A); the defaults are the paper's m = 100 lbm, k = 0.3 lbf/ft,
// c = 0.000622 lbf s/ft, alpha = 5 lbf/A converted with kPoundMass, kPoundForce, kFoot (hampton.h).
// docs/plants.md ("Hampton LQ design models") gives the derivations and the reconstructions of the
// equations the OCR lost (eqs. 4, 10a in part, 11).
//
//   "sdof"          model 1, eq. 3. x = [x, x'] (m, m/s), u = i (A),
//                   f = [0, (k d + c d')/m]: E = [0, 1], w = (k d + c d')/m (m/s^2).
//   "sdof-relative" model 2 (eq. 4 lost; reconstructed). x = [x - d, x'] (m, m/s), u = i (A),
//                   f = [-d', (c/m) d']: E = [-1, c/m], w = d' (m/s, wall velocity).
//   "sdof-accel"    model 3, eqs. 5-8. x = [x - d, x' - d', i] (m, m/s, A), u = di/dt (A/s),
//                   f = [0, -d'', 0]: E = [0, -1, 0], w = d'' (m/s^2).
//   "two-mass-accel"    model 4, eqs. 9-10: experiment m1 on umbilicals k1, c1, accelerometer
//                   proof mass m2 on k2, c2. x = [x1, x2, x3, x4] = [x~1 - d, x~2 - x~1,
//                   x~1' - d', x~2' - x~1'] (m, m, m/s, m/s), u = i (A), w = d'' (m/s^2),
//                   E = [0, 0, -1, 0]. With integral_state = 1 the paper's x0 (x0' = x2, m s) is
//                   prepended: n = 5, but x0 is then an uncontrollable mode at s = 0 (the
//                   combination x0 + (c2/k2) x2 + (m2/k2)(x3 + x4) has derivative -(m2/k2) d'' and
//                   no input), so no stabilising LQ solution exists; the default omits it.
//   "two-mass-loadcell" model 5 (eq. 11 lost; reconstructed): a small plate m1 (plate_mass) on
//                   the actuator, tied to the wall by the umbilicals, carries the experiment m2
//                   (mass) on a load cell of stiffness k2 (cell_stiffness). Same states and
//                   equations as model 4 with these roles; the experiment acceleration is
//                   x~2'' = -(k2 x2 + c2 x4) / m2, exactly -(k2/m2) x2 for the paper's undamped
//                   cell (cell_damping = 0, the default).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "vibiso/plant/plant_model.h"

namespace vibiso {

// The model names, in the paper's order.
std::vector<std::string> HamptonLqModelNames();

struct HamptonLqModel {
  std::string name, description;                   // description: one paragraph for people
  Eigen::MatrixXd A, B;                            // n x n, n x 1 (SI: m, s, A, N)
  Eigen::MatrixXd E;                               // n x 1: the disturbance term f = E w of eq. (1)
  std::string disturbance_name, disturbance_unit;  // what w is, e.g. "wall acceleration d''"
  // w in terms of the wall position D(s): w(s) = (c0 + c1 s + c2 s^2) D(s). sdof: {k/m, c/m, 0};
  // sdof-relative: {0, 1, 0}; sdof-accel and the two-mass models: {0, 0, 1}.
  Eigen::Vector3d wall_polynomial = Eigen::Vector3d::Zero();
  // Experiment absolute position x_e = position_row x + position_wall d (m), for the
  // transmissibility x_e / d = x_e'' / d'' used by the Bode plots.
  Eigen::RowVectorXd position_row;
  double position_wall = 0.0;
  // Experiment absolute acceleration (m/s^2), exactly:
  //   acceleration_row x + acceleration_input u + acceleration_disturbance w.
  Eigen::RowVectorXd acceleration_row;
  double acceleration_input = 0.0, acceleration_disturbance = 0.0;
  // The actuator current the rig applies (A): i = current_row x + current_input u
  // (sdof-accel: i = x3, current_input 0; the others: current_row 0, current_input 1).
  Eigen::RowVectorXd current_row;
  double current_input = 1.0;
  std::vector<std::string> state_names, state_units;  // n each
  std::string input_name, input_unit;                 // "i", "A" or "di/dt", "A/s"
  std::map<std::string, double> parameters;           // every parameter used (SI), defaults applied
};

// Parameters by model (SI; all masses, stiffnesses, alpha, frequencies > 0, dampings >= 0):
//   sdof, sdof-relative, sdof-accel: mass (kg), stiffness (N/m), damping (N s/m), alpha (N/A).
//   two-mass-accel: the same for the experiment m1 and umbilical k1, c1, plus accel_mass (kg,
//     0.05), accel_frequency (Hz, 100: k2 = m2 (2 pi f_a)^2), accel_damping (1, 0.7:
//     c2 = 2 zeta_a sqrt(k2 m2)) as HamptonTwoMassParams, and integral_state (0 or 1, default 0).
//   two-mass-loadcell: mass (experiment m2, kg), stiffness and damping (umbilical k1, c1 on the
//     plate), alpha, plate_mass (m1, kg, 0.5), cell_stiffness (k2, N/m, 1e7), cell_damping (1,
//     0: damping ratio of the cell mode, c2 = 2 zeta sqrt(k2 m1 m2 / (m1 + m2))), integral_state.
// Throws UsageError listing the valid names for an unknown model, listing the valid parameters
// for an unknown parameter name, or naming a non-physical parameter value.
HamptonLqModel MakeHamptonLqModel(const std::string& name, const ParamMap& overrides = {});

// The paper's scalar weights, placed into W1 of eq. (12b) by HamptonLqStateWeight:
//   sdof, sdof-relative: W1 = diag(w11, w22) on (x or x - d, x'); rho must be 0 (these models
//     cannot weight acceleration, x'' is not a function of the state alone).
//   sdof-accel: W1 = rho W11 + diag(w11, w22, 0) (eq. 8b), W11 = a a' of eq. (5b) with a the
//     acceleration row, so x' W11 x = x''^2.
//   two-mass: w11 on x1 (relative position of m1), w22 on x3 (its relative velocity),
//     rho (k2/m2)^2 on x2 (rho times the squared calibrated sensor reading -(k2/m2) x2: the
//     accelerometer's estimate of x1'', or the load cell's x2'' exactly when undamped), 0 on x4
//     and x0.
struct HamptonLqWeights {
  double w11 = 1.0, w22 = 1.0;   // >= 0, weights on the first two physical states
  double rho = 0.0;              // >= 0, acceleration weight rho_1 of eq. (7), (m/s^2)^-2 scale
  double w3 = 1.0;               // > 0, control weight W3
  std::vector<double> diagonal;  // when non-empty: n entries >= 0 replacing the w11/w22
                                 // placement (W12 of eq. 8b); rho's term is still added
};

// W1 (n x n, symmetric positive semidefinite). UsageError naming the weight that is negative,
// non-finite, not applicable (rho on sdof, sdof-relative) or the wrong size (diagonal).
Eigen::MatrixXd HamptonLqStateWeight(const HamptonLqModel& model, const HamptonLqWeights& w);

// The paper's weights are for states in ft, ft/s (slug, lbf, A): a weight set given in the
// paper's units, converted for the SI model. w11, w22, rho and the diagonal entries of states
// whose unit involves length scale by 1/kFoot^2; current states (A) and w3 (u is A or A/s in both
// systems) are unchanged. x' W1 x and so the LQ design are the same physical problem.
// UsageError if diagonal has the wrong size.
HamptonLqWeights HamptonLqWeightsFromPaperUnits(const HamptonLqModel& model,
                                                const HamptonLqWeights& w);

}  // namespace vibiso
