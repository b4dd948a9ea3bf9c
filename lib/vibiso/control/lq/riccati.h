// Algebraic Riccati equations for the LQR designs of Hampton et al. 1992 (eq. 33) and their
// discrete counterparts, solved by ordered Schur decompositions (LAPACK) with optional Newton
// refinement.
//
// Why riccati.cc is long (about 690 lines): CARE and DARE share the balancing, the ordered
// Schur/QZ step, the stabilising-subspace check and the residuals; each solver is the same
// pipeline with its own pencil, so they stay in one file.
//
//   CARE:  A' X + X A - (X B + S) R^-1 (B' X + S') + Q = 0,    K = R^-1 (B' X + S')
//          u = -K x stabilises x' = A x + B u: the closed loop A - B K has every eigenvalue in
//          the open left half plane.
//   DARE:  A' X A - X - (A' X B + S)(R + B' X B)^-1 (B' X A + S') + Q = 0,
//          K = (R + B' X B)^-1 (B' X A + S'), closed loop A - B K inside the unit circle.
//
// A n x n, B n x m, Q n x n symmetric, R m x m symmetric positive definite (DARE: positive
// semidefinite is enough when R + B' X B is definite, e.g. R = 0), S n x m (may be empty = 0).
// (A, B) stabilisable and the Hamiltonian / symplectic pencil without eigenvalues on the
// imaginary axis / unit circle, else NumericalError. The paper's notation: W1 = Q, W3 = R,
// P = X (eq. 33).
//
// Method (docs/algorithms.md, "Riccati equations"):
//   CARE: the Hamiltonian H = [A - B R^-1 S', -B R^-1 B'; -(Q - S R^-1 S'), -(A - B R^-1 S')'],
//         optionally balanced by a symplectic diagonal similarity diag(D, D^-1) (keeps H
//         Hamiltonian), real Schur form with the stable eigenvalues ordered first (LAPACK dgees
//         with a selection), X = U21 U11^-1 from the stable invariant subspace, symmetrised.
//   DARE: the symplectic pencil [A - B R^-1 S', 0; -(Q - S R^-1 S'), I] - z [I, B R^-1 B'; 0,
//         (A - B R^-1 S')'], formed without R^-1 as the extended (2n + m) pencil in (x, costate,
//         u) compressed back to 2n by a QR of its u columns (Van Dooren 1981), balanced the same
//         way when R is definite; generalised real Schur form (QZ, LAPACK dgges) with |z| < 1
//         first, X = U21 U11^-1.
//   Newton refinement (Kleinman for CARE with the exact line search of Benner & Byers 1998,
//         Hewer for DARE): X <- X + t N with N the solution of the Lyapunov / Stein equation of
//         the current closed loop driven by the residual; repeated while the relative residual
//         falls, up to max_newton_steps. The result is never worse than the Schur solution.
//   Fallback: when the balanced attempt fails for numerical reasons or leaves a relative
//         residual above 1e-8, the unbalanced one is tried too and the better stabilising answer
//         kept (balancing can tip a problem at the edge of double precision, ||X|| ~ 1e15, into
//         a non-stabilising subspace); RiccatiResult::balanced says which was kept.
//   The returned X always stabilises (NumericalError otherwise). A tiny condition_u11 (~ 1 /
//   ||X||) flags an ill-conditioned problem: judge relative_residual before trusting X.
// Complex Hermitian DARE (three of the benchmark cases) is solved through its real embedding
// [Re, -Im; Im, Re], whose stabilising solution is the embedding of the complex one.
#pragma once

#include <Eigen/Core>
#include <string>

namespace vibiso {

struct RiccatiOptions {
  bool balance = true;       // symplectic diagonal balancing of H / the pencil first
  int max_newton_steps = 4;  // >= 0; 0 = the Schur solution as it is
  // Stop refining when the relative residual is below this (>= 0) or stops falling. 0 (the
  // default) refines until the residual stops falling: one extra step past convergence, cheap
  // beside the 2n x 2n Schur form, and it is what meets scipy's tightest DARE criteria.
  double newton_tolerance = 0.0;
  bool IsValid(std::string* why) const;
};

struct RiccatiResult {
  Eigen::MatrixXd X;                   // n x n symmetric stabilising solution (P in the paper)
  Eigen::MatrixXd K;                   // m x n optimal gain, u = -K x
  Eigen::VectorXcd closed_loop_poles;  // n eigenvalues of A - B K (s-plane CARE, z-plane DARE)
  // ||residual(X)||_F / max(||X||_F, tiny), after and before Newton refinement.
  double relative_residual = 0.0;
  double schur_relative_residual = 0.0;
  double max_abs_residual = 0.0;  // max |residual(X)_ij| (the criterion scipy's tests use)
  int newton_steps = 0;           // taken
  double condition_u11 = 0.0;     // reciprocal condition estimate of U11 (small = ill-posed)
  bool balanced = false;          // the kept solution came from the balanced problem
};

// Throws UsageError for shapes that disagree, non-finite entries, Q or R not symmetric (relative
// tolerance 1e-10) or R not positive definite (DARE: semidefinite), naming the matrix;
// NumericalError when no stabilising solution exists (eigenvalues on the imaginary axis / unit
// circle, U11 singular, or the computed X does not stabilise) or the Schur ordering fails.
RiccatiResult SolveCare(const Eigen::Ref<const Eigen::MatrixXd>& A,
                        const Eigen::Ref<const Eigen::MatrixXd>& B,
                        const Eigen::Ref<const Eigen::MatrixXd>& Q,
                        const Eigen::Ref<const Eigen::MatrixXd>& R,
                        const Eigen::Ref<const Eigen::MatrixXd>& S = Eigen::MatrixXd(),
                        const RiccatiOptions& options = {});
RiccatiResult SolveDare(const Eigen::Ref<const Eigen::MatrixXd>& A,
                        const Eigen::Ref<const Eigen::MatrixXd>& B,
                        const Eigen::Ref<const Eigen::MatrixXd>& Q,
                        const Eigen::Ref<const Eigen::MatrixXd>& R,
                        const Eigen::Ref<const Eigen::MatrixXd>& S = Eigen::MatrixXd(),
                        const RiccatiOptions& options = {});

// Complex Hermitian DARE (A, B, Q, R complex; Q, R Hermitian) via the real embedding.
struct ComplexRiccatiResult {
  Eigen::MatrixXcd X;  // n x n Hermitian
  Eigen::MatrixXcd K;
  double relative_residual = 0.0;
  double max_abs_residual = 0.0;
};
ComplexRiccatiResult SolveDareComplex(const Eigen::Ref<const Eigen::MatrixXcd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXcd>& B,
                                      const Eigen::Ref<const Eigen::MatrixXcd>& Q,
                                      const Eigen::Ref<const Eigen::MatrixXcd>& R,
                                      const RiccatiOptions& options = {});

// The residuals themselves (the left-hand sides above), for tests and reports.
Eigen::MatrixXd CareResidual(const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& B,
                             const Eigen::Ref<const Eigen::MatrixXd>& Q,
                             const Eigen::Ref<const Eigen::MatrixXd>& R,
                             const Eigen::Ref<const Eigen::MatrixXd>& S,
                             const Eigen::Ref<const Eigen::MatrixXd>& X);
Eigen::MatrixXd DareResidual(const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& B,
                             const Eigen::Ref<const Eigen::MatrixXd>& Q,
                             const Eigen::Ref<const Eigen::MatrixXd>& R,
                             const Eigen::Ref<const Eigen::MatrixXd>& S,
                             const Eigen::Ref<const Eigen::MatrixXd>& X);

}  // namespace vibiso
