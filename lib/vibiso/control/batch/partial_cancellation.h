// Partial cancellation under limited actuator authority (Agrawal & Chen 2004, sec. 3.3.2,
// eqs. 35-40): with f disturbance frequencies, q outputs and m actuators, choose the fraction
// alpha_i of frequency i to cancel so that the worst-case remaining disturbance is smallest while
// the worst-case command stays within the limits.
//
//   d_i (q)  amplitudes of frequency i at the outputs (>= 0, sensor unit)
//   c_i (m)  amplitudes of the input that cancels frequency i fully (>= 0, actuator unit)
//   D = [d_1 .. d_f] (q x f),  C = [c_1 .. c_f] (m x f),  beta = 1 - alpha
// The worst case adds the amplitudes (all components at their peak at once):
//   remaining disturbance  D beta                                           (37)
//   command amplitude      C (1 - beta) <= u_max                            (36)
//   minimise J = beta^T D^T D beta                                          (38)
//   subject to 0 <= beta_i <= 1                                             (39)
//              -C beta <= u_max - C 1                                       (40)
// J is convex (D^T D is positive semi-definite) and the feasible set is never empty (beta = 1,
// no cancellation, needs no command), so the minimum exists; it is unique in D beta.
//
// Solvers: AllocateByQp uses NLopt's SLSQP (Debian libnlopt-dev) from the yes/no allocation's
// point (feasible), on the scaled problem J / J(1) with command rows C_k / u_max,k, with
// analytic gradients for J and the m command rows (the bounds are NLopt box bounds). Then:
//   refine  the equality-constrained QP on the active set SLSQP's point suggests (slack
//           <= 1e-9: bounds fixed at 0 or 1, binding command rows as equalities) is solved
//           exactly by its KKT linear system, removing the digits SLSQP's quasi-Newton
//           iteration leaves;
//   polish  every candidate is clipped to 0 <= alpha <= 1 and, if C alpha > u_max anywhere
//           (a solver's constraint tolerance), alpha is scaled down by min_k u_k / (C alpha)_k
//           (C >= 0, so this reaches feasibility at the least uniform cost), so that
//           C alpha <= u_max holds exactly in floating point: the actuators stay in their limits;
//   choose  among the start, SLSQP's point and the refined point (all polished) the lowest J
//           (never above the yes/no J), ties to rounding broken by the smaller KKT residual.
// AllocateYesNo is the rule the paper replaces: each frequency cancelled fully or not at all,
// the feasible subset with the least J (exhaustive for f <= 16, otherwise greedy: frequencies
// in decreasing ||d_i||_2, each taken if it still fits with those already taken, else skipped).
//
// KKT residual (KktResidual, CancellationAllocation::kkt_residual). Write eqs. (39)-(40) as
// rows a_j^T beta <= b_j with unit normals a_j: -e_i, +e_i, and -C_k / ||C_k|| (zero rows of C
// never bind and are left out), so that the slack s_j = b_j - a_j^T beta is a distance in beta
// units. With the gradient g = 2 D^T D beta and the scale S = ||2 D^T D 1||_2 (the gradient with
// no cancellation; 1 when D = 0), for an active threshold tau let A = {j : s_j <= tau} and
// mu >= 0 the non-negative least-squares multipliers, mu = argmin_{mu >= 0} ||g + A_A^T mu||_2
// (Lawson-Hanson). Then
//   r(tau) = max( ||g + A_A^T mu||_inf / S,            stationarity
//                 max_{j in A} mu_j |s_j| / S,          complementarity
//                 max_j max(0, -s_j) )                  primal feasibility (beta units)
// (dual feasibility mu >= 0 holds by construction) and the residual is the least r(tau) over
// tau in {0, 1e-14, 1e-12, ..., 1e-2}: each r(tau) is the violation certified by one set of
// multipliers, so the minimum is. It is 0 at an exact optimum and of the order of the distance
// to the optimal set near it; a point with a wrong active set (e.g. beta = 1 when cancellation
// is possible) gives O(1) (stationarity fails by the unbalanced gradient).
#pragma once

#include <Eigen/Core>
#include <string>

namespace vibiso {

struct PartialCancellationProblem {
  Eigen::MatrixXd D;      // q x f, entries >= 0
  Eigen::MatrixXd C;      // m x f, entries >= 0
  Eigen::VectorXd u_max;  // m, entries > 0 (the paper's one limit for all: a constant vector)
};

struct QpOptions {
  double tolerance = 1e-12;     // NLopt's relative x and f tolerance, in (0, 1)
  int max_evaluations = 10000;  // NLopt's maxeval, >= 1
};

struct CancellationAllocation {
  Eigen::VectorXd alpha;                // f, fraction cancelled, in [0, 1]
  Eigen::VectorXd beta;                 // f, 1 - alpha
  double objective = 0.0;               // J of eq. (38)
  Eigen::VectorXd worst_case_residual;  // q, D beta
  Eigen::VectorXd worst_case_command;   // m, C alpha (<= u_max up to the tolerance)
  // Largest violation, relative to the problem's scale, of the KKT conditions (stationarity,
  // primal and dual feasibility, complementarity) at beta; 0 for the yes/no rule (not defined).
  double kkt_residual = 0.0;
  bool full = false;     // every frequency cancelled fully: no limit binds
  std::string solver;    // "full", "slsqp", "yesno-exhaustive", "yesno-greedy"
  int evaluations = 0;   // objective evaluations by SLSQP (0 without a solve)
  int nlopt_status = 0;  // NLopt's nlopt_result (> 0 success, -4 roundoff-limited), 0 no solve
};

// Throws UsageError for shapes that disagree or entries out of range (naming D, C or u_max and
// the entry), or invalid options (naming qp.tolerance or qp.max_evaluations). When
// C 1 <= u_max the answer is alpha = 1 without a solve (solver "full", both functions).
// A failed SLSQP run (NLopt error codes other than invalid arguments / out of memory, which
// throw NumericalError) is not an error: the best polished candidate is returned and
// kkt_residual and nlopt_status tell how good it is.
CancellationAllocation AllocateByQp(const PartialCancellationProblem& problem,
                                    const QpOptions& options = {});
CancellationAllocation AllocateYesNo(const PartialCancellationProblem& problem);

// The KKT residual of beta for the problem (see CancellationAllocation::kkt_residual), for tests
// and for checking an allocation from elsewhere.
double KktResidual(const PartialCancellationProblem& problem,
                   const Eigen::Ref<const Eigen::VectorXd>& beta);

}  // namespace vibiso
