#include "vibiso/control/batch/partial_cancellation.h"

#include <nlopt.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <type_traits>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

// Largest f for the exhaustive yes/no search (2^16 subsets of cheap products).
constexpr int kExhaustiveMaxFrequencies = 16;
// Active-set thresholds (slack in beta units) tried by KktResidual, smallest first.
constexpr double kActiveThresholds[] = {0.0, 1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2};
// Slack below which SLSQP's point is taken to lie on a constraint when refining it.
constexpr double kRefineActive = 1e-9;
// NLopt's tolerance on the scaled command rows (C_k (1 - beta) / u_k - 1 <= tol).
constexpr double kSlsqpConstraintTol = 1e-10;

void Validate(const PartialCancellationProblem& p) {
  const std::string who = "partial cancellation: ";
  if (p.D.rows() < 1 || p.D.cols() < 1) {
    throw UsageError(who + "D is " + CompactShapeText(p.D) +
                     ", expected q x f with q >= 1 outputs and f >= 1 frequencies");
  }
  if (p.C.rows() < 1 || p.C.cols() != p.D.cols()) {
    throw UsageError(who + "C is " + CompactShapeText(p.C) + ", expected m x " +
                     std::to_string(p.D.cols()) +
                     " (m >= 1 actuators, one column per frequency as in D)");
  }
  if (p.u_max.size() != p.C.rows()) {
    throw UsageError(who + "u_max has " + std::to_string(p.u_max.size()) + " entries, expected " +
                     std::to_string(p.C.rows()) + " (one per actuator, rows of C)");
  }
  auto check = [&who](const Eigen::MatrixXd& m, const char* name) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      for (Eigen::Index i = 0; i < m.rows(); ++i) {
        if (!(m(i, j) >= 0.0) || !std::isfinite(m(i, j))) {
          throw UsageError(who + name + "(" + std::to_string(i) + "," + std::to_string(j) +
                           ") = " + ShortNumber(m(i, j)) + ", expected a finite amplitude >= 0");
        }
      }
    }
  };
  check(p.D, "D");
  check(p.C, "C");
  for (Eigen::Index k = 0; k < p.u_max.size(); ++k) {
    if (!(p.u_max(k) > 0.0) || !std::isfinite(p.u_max(k))) {
      throw UsageError(who + "u_max(" + std::to_string(k) + ") = " + ShortNumber(p.u_max(k)) +
                       ", expected a finite limit > 0");
    }
  }
}

bool Fits(const PartialCancellationProblem& p, const Eigen::VectorXd& alpha) {
  return ((p.C * alpha).array() <= p.u_max.array()).all();
}

// Fills every field from alpha (the canonical variable: the command is C alpha exactly).
CancellationAllocation Make(const PartialCancellationProblem& p, const Eigen::VectorXd& alpha,
                            const std::string& solver) {
  CancellationAllocation a;
  a.alpha = alpha;
  a.beta = Eigen::VectorXd::Ones(alpha.size()) - alpha;
  a.worst_case_residual = p.D * a.beta;
  a.worst_case_command = p.C * alpha;
  a.objective = a.worst_case_residual.squaredNorm();
  a.full = (alpha.array() == 1.0).all();
  a.solver = solver;
  return a;
}

// Clips alpha to [0, 1] and shrinks it (C alpha is linear and C >= 0) until C alpha <= u_max
// holds in floating point: the actuators must stay within their limits, whatever the solver's
// constraint tolerance.
Eigen::VectorXd MakeFeasible(const PartialCancellationProblem& p, Eigen::VectorXd alpha) {
  alpha = alpha.cwiseMax(0.0).cwiseMin(1.0);
  const Eigen::VectorXd cmd = p.C * alpha;
  double t = 1.0;
  for (Eigen::Index k = 0; k < cmd.size(); ++k) {
    if (cmd(k) > p.u_max(k)) t = std::min(t, p.u_max(k) / cmd(k));
  }
  if (t < 1.0) alpha *= t;
  for (int i = 0; i < 60 && !Fits(p, alpha); ++i) alpha *= 1.0 - 4.0 * (i + 1) * 1e-16;
  assert(Fits(p, alpha));
  return alpha;
}

// Lawson-Hanson non-negative least squares: argmin_{x >= 0} ||E x - y||_2.
Eigen::VectorXd Nnls(const Eigen::MatrixXd& E, const Eigen::VectorXd& y) {
  const Eigen::Index n = E.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  if (n == 0) return x;
  std::vector<bool> passive(n, false);
  const double tol = 10.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, E.norm()) *
                     std::max(1.0, y.norm());
  auto solve_passive = [&](Eigen::VectorXd* z) {
    std::vector<Eigen::Index> idx;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (passive[j]) idx.push_back(j);
    }
    Eigen::MatrixXd Ep(E.rows(), static_cast<Eigen::Index>(idx.size()));
    for (size_t k = 0; k < idx.size(); ++k) Ep.col(static_cast<Eigen::Index>(k)) = E.col(idx[k]);
    const Eigen::VectorXd zp = Ep.completeOrthogonalDecomposition().solve(y);
    z->setZero(n);
    for (size_t k = 0; k < idx.size(); ++k) (*z)(idx[k]) = zp(static_cast<Eigen::Index>(k));
  };
  for (Eigen::Index outer = 0; outer < 3 * n + 10; ++outer) {
    const Eigen::VectorXd w = E.transpose() * (y - E * x);
    Eigen::Index t = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!passive[j] && w(j) > best) {
        best = w(j);
        t = j;
      }
    }
    if (t < 0) break;
    passive[t] = true;
    Eigen::VectorXd z;
    for (Eigen::Index inner = 0; inner < 3 * n + 10; ++inner) {
      solve_passive(&z);
      bool positive = true;
      double step = 1.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (passive[j] && z(j) <= 0.0) {
          positive = false;
          step = std::min(step, x(j) / (x(j) - z(j)));
        }
      }
      if (positive) break;
      x += step * (z - x);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (passive[j] && x(j) <= tol) {
          passive[j] = false;
          x(j) = 0.0;
        }
      }
    }
    for (Eigen::Index j = 0; j < n; ++j) x(j) = passive[j] ? std::max(z(j), 0.0) : 0.0;
  }
  return x;
}

// The constraints of eqs. (39)-(40) as rows a_j^T beta <= b_j with unit normals, so that the
// slack b_j - a_j^T beta is a distance in beta units. Rows of C that are zero never bind and
// are left out.
struct Constraints {
  Eigen::MatrixXd A;  // rows a_j^T
  Eigen::VectorXd b;
};

Constraints BuildConstraints(const PartialCancellationProblem& p) {
  const Eigen::Index f = p.D.cols();
  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = 0; k < p.C.rows(); ++k) {
    if (p.C.row(k).norm() > 0.0) rows.push_back(k);
  }
  const Eigen::Index nc = static_cast<Eigen::Index>(rows.size());
  Constraints c;
  c.A = Eigen::MatrixXd::Zero(2 * f + nc, f);
  c.b = Eigen::VectorXd::Zero(2 * f + nc);
  for (Eigen::Index i = 0; i < f; ++i) {
    c.A(i, i) = -1.0;  // -beta_i <= 0
    c.A(f + i, i) = 1.0;
    c.b(f + i) = 1.0;  // beta_i <= 1
  }
  for (Eigen::Index r = 0; r < nc; ++r) {
    const Eigen::Index k = rows[r];
    const double norm = p.C.row(k).norm();
    c.A.row(2 * f + r) = -p.C.row(k) / norm;  // -C_k beta <= u_k - C_k 1   (40)
    c.b(2 * f + r) = (p.u_max(k) - p.C.row(k).sum()) / norm;
  }
  return c;
}

double Residual(const PartialCancellationProblem& p, const Constraints& c,
                const Eigen::Ref<const Eigen::VectorXd>& beta) {
  const Eigen::VectorXd g = 2.0 * (p.D.transpose() * (p.D * beta));
  double scale = (2.0 * (p.D.transpose() * p.D.rowwise().sum())).norm();
  if (!(scale > 0.0)) scale = 1.0;  // D == 0: J is identically zero
  const Eigen::VectorXd slack = c.b - c.A * beta;
  const double primal = std::max(0.0, -slack.minCoeff());
  double best = std::numeric_limits<double>::infinity();
  for (double tau : kActiveThresholds) {
    std::vector<Eigen::Index> active;
    for (Eigen::Index j = 0; j < slack.size(); ++j) {
      if (slack(j) <= tau) active.push_back(j);
    }
    Eigen::MatrixXd E(beta.size(), static_cast<Eigen::Index>(active.size()));
    for (size_t k = 0; k < active.size(); ++k) {
      E.col(static_cast<Eigen::Index>(k)) = c.A.row(active[k]).transpose();
    }
    const Eigen::VectorXd mu = Nnls(E, -g);
    const double stationarity = (g + E * mu).cwiseAbs().maxCoeff() / scale;
    double complementarity = 0.0;
    for (size_t k = 0; k < active.size(); ++k) {
      complementarity =
          std::max(complementarity, mu(static_cast<Eigen::Index>(k)) * std::abs(slack(active[k])));
    }
    complementarity /= scale;
    best = std::min(best, std::max({stationarity, complementarity, primal}));
  }
  return best;
}

// Solves the equality-constrained QP on the active set that SLSQP's point suggests (bounds at
// 0 or 1 fixed, the binding command rows as equalities): Newton's exact step for a QP, which
// removes the last digits SLSQP's quasi-Newton iteration leaves. Returns alpha.
Eigen::VectorXd RefineOnActiveSet(const PartialCancellationProblem& p, const Constraints& c,
                                  const Eigen::VectorXd& beta) {
  const Eigen::Index f = beta.size();
  const Eigen::VectorXd slack = c.b - c.A * beta;
  std::vector<Eigen::Index> free_idx, eq_rows;
  Eigen::VectorXd fixed = beta;
  for (Eigen::Index i = 0; i < f; ++i) {
    if (slack(i) <= kRefineActive) {
      fixed(i) = 0.0;
    } else if (slack(f + i) <= kRefineActive) {
      fixed(i) = 1.0;
    } else {
      free_idx.push_back(i);
    }
  }
  for (Eigen::Index j = 2 * f; j < slack.size(); ++j) {
    if (slack(j) <= kRefineActive) eq_rows.push_back(j);
  }
  const Eigen::Index nf = static_cast<Eigen::Index>(free_idx.size());
  const Eigen::Index ne = static_cast<Eigen::Index>(eq_rows.size());
  Eigen::VectorXd out = fixed;
  if (nf > 0) {
    // min ||D_F x + D_X beta_X||^2  s.t.  A_EF x = b_E - A_EX beta_X, by its KKT system.
    Eigen::MatrixXd DF(p.D.rows(), nf);
    Eigen::VectorXd base = Eigen::VectorXd::Zero(f);
    for (Eigen::Index i = 0; i < f; ++i) base(i) = fixed(i);
    for (Eigen::Index k = 0; k < nf; ++k) {
      DF.col(k) = p.D.col(free_idx[k]);
      base(free_idx[k]) = 0.0;
    }
    const Eigen::VectorXd r0 = p.D * base;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nf + ne, nf + ne);
    Eigen::VectorXd rhs(nf + ne);
    K.topLeftCorner(nf, nf) = 2.0 * DF.transpose() * DF;
    rhs.head(nf) = -2.0 * DF.transpose() * r0;
    for (Eigen::Index e = 0; e < ne; ++e) {
      for (Eigen::Index k = 0; k < nf; ++k) {
        K(nf + e, k) = c.A(eq_rows[e], free_idx[k]);
        K(k, nf + e) = K(nf + e, k);
      }
      rhs(nf + e) = c.b(eq_rows[e]) - c.A.row(eq_rows[e]).dot(base);
    }
    const Eigen::VectorXd sol = K.completeOrthogonalDecomposition().solve(rhs);
    for (Eigen::Index k = 0; k < nf; ++k) out(free_idx[k]) = sol(k);
  }
  return MakeFeasible(p, Eigen::VectorXd::Ones(f) - out);
}

struct SlsqpData {
  const PartialCancellationProblem* p;
  Eigen::MatrixXd H;     // D^T D / J(1)
  Eigen::MatrixXd Cs;    // rows C_k / u_k
  Eigen::VectorXd csum;  // Cs 1
  int evaluations = 0;
};

double Objective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<SlsqpData*>(data);
  ++d->evaluations;
  const Eigen::Map<const Eigen::VectorXd> beta(x, n);
  const Eigen::VectorXd hb = d->H * beta;
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, n) = 2.0 * hb;
  return beta.dot(hb);
}

// (C (1 - beta))_k / u_k - 1 <= 0, gradient -C_k / u_k (row-major m x n).
void CommandConstraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                        void* data) {
  auto* d = static_cast<SlsqpData*>(data);
  const Eigen::Map<const Eigen::VectorXd> beta(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = d->csum - d->Cs * beta - Eigen::VectorXd::Ones(m);
  if (grad != nullptr) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) =
        -d->Cs;
  }
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};

}  // namespace

CancellationAllocation AllocateYesNo(const PartialCancellationProblem& problem) {
  Validate(problem);
  const PartialCancellationProblem& p = problem;
  const Eigen::Index f = p.D.cols();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(f);
  if (Fits(p, ones)) return Make(p, ones, "full");
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(f);
  if (f <= kExhaustiveMaxFrequencies) {
    // Every subset: alpha = bits of s. The empty set (beta = 1) always fits.
    Eigen::VectorXd best = alpha, trial(f);
    double best_j = (p.D * ones).squaredNorm();
    for (std::uint32_t s = 1; s < (1u << f); ++s) {
      for (Eigen::Index i = 0; i < f; ++i) trial(i) = (s >> i) & 1u ? 1.0 : 0.0;
      if (!Fits(p, trial)) continue;
      const double j = (p.D * (ones - trial)).squaredNorm();
      if (j < best_j) {
        best_j = j;
        best = trial;
      }
    }
    return Make(p, best, "yesno-exhaustive");
  }
  std::vector<Eigen::Index> order(f);
  std::iota(order.begin(), order.end(), 0);
  const Eigen::VectorXd size = p.D.colwise().norm();
  std::stable_sort(order.begin(), order.end(),
                   [&size](Eigen::Index a, Eigen::Index b) { return size(a) > size(b); });
  for (Eigen::Index i : order) {
    alpha(i) = 1.0;
    if (!Fits(p, alpha)) alpha(i) = 0.0;
  }
  return Make(p, alpha, "yesno-greedy");
}

double KktResidual(const PartialCancellationProblem& problem,
                   const Eigen::Ref<const Eigen::VectorXd>& beta) {
  Validate(problem);
  if (beta.size() != problem.D.cols()) {
    throw UsageError("KktResidual: beta has " + std::to_string(beta.size()) +
                     " entries, expected f = " + std::to_string(problem.D.cols()));
  }
  if (!beta.allFinite()) throw UsageError("KktResidual: beta has non-finite entries");
  return Residual(problem, BuildConstraints(problem), beta);
}

CancellationAllocation AllocateByQp(const PartialCancellationProblem& problem,
                                    const QpOptions& options) {
  if (!(options.tolerance > 0.0 && options.tolerance < 1.0)) {
    throw UsageError("qp.tolerance: expected a relative tolerance in (0, 1), got " +
                     ShortNumber(options.tolerance));
  }
  if (options.max_evaluations < 1) {
    throw UsageError("qp.max_evaluations: expected >= 1, got " +
                     std::to_string(options.max_evaluations));
  }
  const CancellationAllocation start = AllocateYesNo(problem);
  const PartialCancellationProblem& p = problem;
  const Eigen::Index f = p.D.cols();
  const Eigen::Index m = p.C.rows();
  const Constraints cons = BuildConstraints(p);
  if (start.full) {
    CancellationAllocation a = Make(p, start.alpha, "full");
    a.kkt_residual = Residual(p, cons, a.beta);
    return a;
  }
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(f);
  const double j1 = (p.D * ones).squaredNorm();
  if (!(j1 > 0.0)) {
    // D == 0: nothing to cancel, every feasible point is optimal.
    CancellationAllocation a = Make(p, start.alpha, "slsqp");
    a.kkt_residual = Residual(p, cons, a.beta);
    return a;
  }

  // Scaled so that J(1) = 1 and each command row is relative to its limit.
  SlsqpData data;
  data.p = &p;
  data.H = p.D.transpose() * p.D / j1;
  data.Cs = p.u_max.cwiseInverse().asDiagonal() * p.C;
  data.csum = data.Cs.rowwise().sum();
  std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter> opt(
      nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(f)));
  if (!opt) throw NumericalError("AllocateByQp: NLopt could not create an SLSQP optimiser");
  // NLopt returns the best point that meets the constraints to within ctol; SLSQP approaches
  // an active row from the outside by rounding, so with 0 it would keep the start. The polish
  // below restores C alpha <= u_max exactly.
  const std::vector<double> lower(f, 0.0), upper(f, 1.0), ctol(m, kSlsqpConstraintTol);
  nlopt_set_lower_bounds(opt.get(), lower.data());
  nlopt_set_upper_bounds(opt.get(), upper.data());
  nlopt_set_min_objective(opt.get(), Objective, &data);
  nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(m), CommandConstraints, &data,
                                   ctol.data());
  nlopt_set_xtol_rel(opt.get(), options.tolerance);
  nlopt_set_ftol_rel(opt.get(), options.tolerance);
  nlopt_set_maxeval(opt.get(), options.max_evaluations);
  std::vector<double> x(start.beta.data(), start.beta.data() + f);
  double minf = 0.0;
  const nlopt_result status = nlopt_optimize(opt.get(), x.data(), &minf);
  if (status == NLOPT_INVALID_ARGS || status == NLOPT_OUT_OF_MEMORY) {
    throw NumericalError("AllocateByQp: NLopt SLSQP failed (code " + std::to_string(status) + ")");
  }

  // Candidates, each made feasible: the start, SLSQP's point, and its active-set refinement.
  // The lowest objective wins; among equals (to rounding) the smallest KKT residual.
  const Eigen::VectorXd beta_slsqp = Eigen::Map<const Eigen::VectorXd>(x.data(), f);
  std::vector<Eigen::VectorXd> candidates = {
      start.alpha, MakeFeasible(p, ones - beta_slsqp),
      RefineOnActiveSet(p, cons, beta_slsqp.cwiseMax(0.0).cwiseMin(1.0))};
  CancellationAllocation best;
  bool have = false;
  const double same = 1e-13 * j1;
  for (const Eigen::VectorXd& alpha : candidates) {
    CancellationAllocation a = Make(p, alpha, "slsqp");
    if (a.objective > start.objective) continue;  // never worse than the yes/no rule
    a.kkt_residual = Residual(p, cons, a.beta);
    if (!have || a.objective < best.objective - same ||
        (a.objective <= best.objective + same && a.kkt_residual < best.kkt_residual)) {
      best = a;
      have = true;
    }
  }
  best.evaluations = data.evaluations;
  best.nlopt_status = static_cast<int>(status);
  return best;
}

}  // namespace vibiso
