#include "vibiso/ident/disturbance_free.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <sstream>
#include <string>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/ident/modes.h"

namespace vibiso {

DisturbanceFreeModel RemoveDisturbanceModes(const ArxModel& corrupted, double damping_threshold) {
  if (!(damping_threshold > 0.0 && damping_threshold <= 1.0)) {
    std::ostringstream s;
    s << "damping_threshold must be in (0, 1], got " << damping_threshold;
    throw UsageError(s.str());
  }
  if (!(corrupted.dt > 0.0)) {
    throw UsageError("RemoveDisturbanceModes: the ARX model needs a sample time dt > 0 s");
  }
  const StateSpace full = ArxCanonical(corrupted);
  const int p = corrupted.order();
  const Eigen::Index n = full.states(), q = full.outputs();
  const double fs = 1.0 / corrupted.dt;

  Eigen::EigenSolver<Eigen::MatrixXd> es(full.A, true);
  if (es.info() != Eigen::Success) {
    throw NumericalError("RemoveDisturbanceModes: eigenvalue iteration did not converge");
  }
  // Real pseudo-eigenvectors keep the arithmetic real: each complex pair becomes one 2x2 block in
  // the same positions as the pair in eigenvalues().
  const Eigen::MatrixXd v = es.pseudoEigenvectors();
  const Eigen::MatrixXd d = es.pseudoEigenvalueMatrix();
  const Eigen::VectorXcd lambda = es.eigenvalues();
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(v);
  if (!(lu.rcond() > 1e-14)) {
    throw NumericalError(
        "RemoveDisturbanceModes: modal basis is singular (repeated poles in the "
        "corrupted ARX); cannot separate disturbance modes");
  }
  std::vector<Eigen::Index> keep;
  DisturbanceFreeModel out;
  for (Eigen::Index i = 0; i < n; ++i) {
    // Both members of a pair share |s| and Re(s), hence the same decision.
    if (IsDisturbanceMode(ModeFromEigenvalue(lambda(i), fs), damping_threshold)) {
      ++out.removed_modes;
    } else {
      keep.push_back(i);
    }
  }
  const Eigen::Index nr = static_cast<Eigen::Index>(keep.size());
  // An AR model (m = 0) has no input columns: skip the solve (Eigen's n x 0 solve is UB).
  const Eigen::MatrixXd vinv_b =
      full.B.cols() == 0 ? Eigen::MatrixXd(full.B.rows(), 0) : Eigen::MatrixXd(lu.solve(full.B));
  const Eigen::MatrixXd c_v = full.C * v;
  StateSpace& r = out.reduced;
  r.A.resize(nr, nr);
  r.B.resize(nr, full.inputs());
  r.C.resize(q, nr);
  for (Eigen::Index a = 0; a < nr; ++a) {
    for (Eigen::Index b = 0; b < nr; ++b) r.A(a, b) = d(keep[a], keep[b]);
    if (full.inputs() > 0) r.B.row(a) = vinv_b.row(keep[a]);  // a row of n x 0 would be UB too
    r.C.col(a) = c_v.col(keep[a]);
  }
  r.D = Eigen::MatrixXd::Zero(q, full.inputs());
  r.dt = full.dt;

  // Observability matrix O_p and C_r A_r^p.
  Eigen::MatrixXd obs(p * q, nr), cak = r.C;
  for (int i = 0; i < p; ++i) {
    obs.middleRows(i * q, q) = cak;
    cak = cak * r.A;
  }
  // M O_p = C A^p  <=>  O_p^T M^T = (C A^p)^T, underdetermined when nr < p q: the complete
  // orthogonal decomposition gives the minimum-norm M, which is exact when O_p has full column
  // rank (its rows then span R^nr).
  Eigen::MatrixXd m_coef(q, p * q);
  if (nr > 0) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(obs.transpose());
    m_coef = cod.solve(cak.transpose()).transpose();
    const double denom = std::max(cak.norm(), 1e-300);
    out.fit_residual = (m_coef * obs - cak).norm() / denom;
    if (cak.norm() > 0.0 && !(out.fit_residual <= 1e-8)) {
      std::ostringstream s;
      s << "RemoveDisturbanceModes: reduced " << nr
        << "-state model is not observable within p = " << p << " steps (relative residual "
        << out.fit_residual << "); cannot write it as an "
        << "order-" << p << " ARX";
      throw NumericalError(s.str());
    }
  } else {
    m_coef.setZero();
  }
  ArxModel& arx = out.model;
  arx.dt = corrupted.dt;
  for (int i = 1; i <= p; ++i) arx.alpha.push_back(m_coef.middleCols((p - i) * q, q));
  // Markov parameters h_j = C A^(j-1) B and beta_j = h_j - sum_{i<j} alpha_i h_{j-i}.
  std::vector<Eigen::MatrixXd> h;
  Eigen::MatrixXd ca = r.C;
  for (int j = 1; j <= p; ++j) {
    h.push_back(ca * r.B);
    ca = ca * r.A;
    Eigen::MatrixXd beta = h[j - 1];
    for (int i = 1; i < j; ++i) beta -= arx.alpha[i - 1] * h[j - i - 1];
    arx.beta.push_back(beta);
  }
  return out;
}

Eigen::MatrixXd DisturbanceEffect(const ArxModel& disturbance_free,
                                  const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  const Eigen::Ref<const Eigen::MatrixXd>& u) {
  return ArxResidual(disturbance_free, y, u);
}

}  // namespace vibiso
