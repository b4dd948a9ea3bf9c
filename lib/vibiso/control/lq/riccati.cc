#include "vibiso/control/lq/riccati.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"

// Fortran LAPACK (gfortran ABI: every argument by reference, hidden CHARACTER lengths last).
extern "C" {
using LapackSelect2 = int (*)(const double*, const double*);
using LapackSelect3 = int (*)(const double*, const double*, const double*);
void dgees_(const char* jobvs, const char* sort, LapackSelect2 select, const int* n, double* a,
            const int* lda, int* sdim, double* wr, double* wi, double* vs, const int* ldvs,
            double* work, const int* lwork, int* bwork, int* info, std::size_t jobvs_len,
            std::size_t sort_len);
void dgges_(const char* jobvsl, const char* jobvsr, const char* sort, LapackSelect3 selctg,
            const int* n, double* a, const int* lda, double* b, const int* ldb, int* sdim,
            double* alphar, double* alphai, double* beta, double* vsl, const int* ldvsl,
            double* vsr, const int* ldvsr, double* work, const int* lwork, int* bwork, int* info,
            std::size_t jobvsl_len, std::size_t jobvsr_len, std::size_t sort_len);
void dtrsyl_(const char* trana, const char* tranb, const int* isgn, const int* m, const int* n,
             const double* a, const int* lda, const double* b, const int* ldb, double* c,
             const int* ldc, double* scale, int* info, std::size_t trana_len,
             std::size_t tranb_len);

// Selection callbacks (Fortran LOGICAL = int).
static int SelectOpenLeftHalfPlane(const double* wr, const double* /*wi*/) { return *wr < 0.0; }
static int SelectInsideUnitCircle(const double* alphar, const double* alphai, const double* beta) {
  return std::hypot(*alphar, *alphai) < std::abs(*beta);
}
static int SelectNone(const double*, const double*) { return 0; }
}

namespace vibiso {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Mat = Eigen::Ref<const MatrixXd>;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Q and R must be symmetric to this relative tolerance (max |M - M'| <= tol max |M|): loose
// enough for matrices formed as C' C in floating point, tight enough to catch a wrong matrix.
constexpr double kSymmetryTol = 1e-10;

void CheckFiniteCare(const Mat& M, const char* name) {
  if (!M.allFinite()) throw UsageError(std::string(name) + ": contains NaN or Inf");
}

void CheckSymmetric(const Mat& M, const char* name) {
  const double scale = M.cwiseAbs().maxCoeff();
  const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
  if (asym > kSymmetryTol * scale) {
    throw UsageError(std::string(name) + ": expected a symmetric matrix, max |" + name + " - " +
                     name + "'| = " + std::to_string(asym) + " (max |" + name +
                     "| = " + std::to_string(scale) + ")");
  }
}

// The validated data of either equation, with S folded in:
// F = A - B R^-1 S', G = B R^-1 B', Hq = Q - S R^-1 S'.
struct Prepared {
  Index n = 0, m = 0;
  bool has_s = false;
  bool r_definite = true;  // false: R only semidefinite (allowed for the DARE); F, G, Hq unset
  MatrixXd Q, R;           // symmetrised
  MatrixXd S;              // n x m (zero when none was given)
  Eigen::LLT<MatrixXd> r_llt;
  MatrixXd F, G, Hq;
};

Prepared Prepare(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S,
                 const RiccatiOptions& options, const char* who, bool semidefinite_r_ok) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(std::string(who) + ": options: " + why);
  const Index n = A.rows();
  if (n < 1 || A.cols() != n) {
    throw UsageError(std::string(who) + ": A: expected a non-empty square matrix, got " +
                     ShapeText(A.rows(), A.cols()));
  }
  if (B.rows() != n || B.cols() < 1) {
    throw UsageError(std::string(who) + ": B: expected " + std::to_string(n) +
                     " rows (as A) and >= 1 column, got " + ShapeText(B.rows(), B.cols()));
  }
  const Index m = B.cols();
  if (Q.rows() != n || Q.cols() != n) {
    throw UsageError(std::string(who) + ": Q: expected " + ShapeText(n, n) + " (as A), got " +
                     ShapeText(Q.rows(), Q.cols()));
  }
  if (R.rows() != m || R.cols() != m) {
    throw UsageError(std::string(who) + ": R: expected " + ShapeText(m, m) + " (B has " +
                     std::to_string(m) + " columns), got " + ShapeText(R.rows(), R.cols()));
  }
  const bool has_s = S.size() > 0;
  if (has_s && (S.rows() != n || S.cols() != m)) {
    throw UsageError(std::string(who) + ": S: expected " + ShapeText(n, m) +
                     " (rows of A x columns of B) or empty, got " + ShapeText(S.rows(), S.cols()));
  }
  CheckFiniteCare(A, "A");
  CheckFiniteCare(B, "B");
  CheckFiniteCare(Q, "Q");
  CheckFiniteCare(R, "R");
  if (has_s) CheckFiniteCare(S, "S");
  CheckSymmetric(Q, "Q");
  CheckSymmetric(R, "R");

  Prepared p;
  p.n = n;
  p.m = m;
  p.has_s = has_s;
  p.Q = 0.5 * (Q + Q.transpose());
  p.R = 0.5 * (R + R.transpose());
  p.S = has_s ? MatrixXd(S) : MatrixXd::Zero(n, m);
  p.r_llt.compute(p.R);
  if (p.r_llt.info() != Eigen::Success) {
    if (!semidefinite_r_ok) {
      throw UsageError(std::string(who) + ": R: expected a symmetric positive definite matrix " +
                       "(Cholesky factorisation failed)");
    }
    const Eigen::SelfAdjointEigenSolver<MatrixXd> es(p.R, Eigen::EigenvaluesOnly);
    const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().cwiseAbs().maxCoeff();
    if (lo < -static_cast<double>(m) * kEps * hi) {
      throw UsageError(std::string(who) + ": R: expected a symmetric positive semidefinite " +
                       "matrix, smallest eigenvalue " + std::to_string(lo));
    }
    p.r_definite = false;
    return p;
  }
  // W = L^-1 B', so B R^-1 B' = W' W exactly symmetric.
  const MatrixXd W = p.r_llt.matrixL().solve(B.transpose());
  p.G = W.transpose() * W;
  if (has_s) {
    const MatrixXd V = p.r_llt.matrixL().solve(p.S.transpose());  // L^-1 S'
    p.F = A - W.transpose() * V;
    p.Hq = p.Q - V.transpose() * V;
  } else {
    p.F = A;
    p.Hq = p.Q;
  }
  return p;
}

// Symplectic diagonal balancing. With T = diag(D, D^-1) the similarity T Z T^-1 of a matrix of
// the structure Z = [F, G; Hq, +-F'] (Hamiltonian H, or both halves of the symplectic pencil)
// is the same structure built from D F D^-1, D G D, D^-1 Hq D^-1: the equation of the state
// x~ = D x. Its stable subspace [I; X~] is T [I; X] D^-1 = [I; D^-1 X D^-1], so
// X = D X~ D. Powers of two keep every scaling exact. F, G, Hq are scaled in place.
VectorXd BalanceSymplectic(MatrixXd& F, MatrixXd& G, MatrixXd& Hq) {
  const Index n = F.rows();
  VectorXd d = VectorXd::Ones(n);
  constexpr int kMaxSweeps = 100;
  constexpr double kMaxLog2 = 200.0;  // no scaling beyond 2^+-200: no overflow in X = D X~ D
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool changed = false;
    for (Index i = 0; i < n; ++i) {
      // Raising d_i by f scales row i of F, G and column i of F' by f, row i of F' and column i
      // of F by 1/f, G_ii by f^2, row/column i of Hq by 1/f, Hq_ii by 1/f^2. F and F' both
      // count, and G, Hq contribute their row and their column.
      const double fii = F(i, i) * F(i, i);
      const double up1 =
          2.0 * (F.row(i).squaredNorm() - fii) + 2.0 * (G.row(i).squaredNorm() - G(i, i) * G(i, i));
      const double up2 = G(i, i) * G(i, i);
      const double dn1 = 2.0 * (F.col(i).squaredNorm() - fii) +
                         2.0 * (Hq.row(i).squaredNorm() - Hq(i, i) * Hq(i, i));
      const double dn2 = Hq(i, i) * Hq(i, i);
      const double up = up1 + up2, dn = dn1 + dn2;
      if (!(up > 0.0) || !(dn > 0.0)) continue;
      const double e = std::round(0.25 * std::log2(dn / up));
      const double cur = std::log2(d(i));
      const double target = std::clamp(cur + e, -kMaxLog2, kMaxLog2);
      if (target == cur) continue;
      const double f = std::ldexp(1.0, static_cast<int>(target - cur));
      const double f2 = f * f;
      const double cost0 = up + dn;
      const double cost1 = f2 * up1 + f2 * f2 * up2 + dn1 / f2 + dn2 / (f2 * f2);
      if (!(cost1 < 0.95 * cost0)) continue;
      d(i) *= f;
      F.row(i) *= f;
      F.col(i) /= f;
      G.row(i) *= f;
      G.col(i) *= f;
      Hq.row(i) /= f;
      Hq.col(i) /= f;
      changed = true;
    }
    if (!changed) break;
  }
  return d;
}

// X = U21 U11^-1 from the first n Schur vectors, symmetrised; the reciprocal condition of U11.
// Only an exactly singular U11 is rejected here: a tiny condition (~ 1 / ||X||) is what a large
// but valid X looks like, and Newton refinement may still make it accurate; CheckStabilising
// judges the end result.
MatrixXd SubspaceSolution(const MatrixXd& U, Index n, double* rcond, const char* who) {
  const MatrixXd U11 = U.topLeftCorner(n, n);
  const MatrixXd U21 = U.bottomLeftCorner(n, n);
  Eigen::PartialPivLU<MatrixXd> lu(U11.transpose());
  *rcond = lu.rcond();
  MatrixXd X;
  if (*rcond > 0.0) X = lu.solve(U21.transpose()).transpose();
  if (!(*rcond > 0.0) || !X.allFinite()) {
    throw NumericalError(std::string(who) +
                         ": no stabilising solution: U11 of the stable invariant subspace is "
                         "singular; is (A, B) stabilisable?");
  }
  return 0.5 * (X + X.transpose());
}

// The refined X must stabilise: else NumericalError, naming an ill-conditioned U11 as the likely
// cause when its reciprocal condition is below n eps.
void CheckStabilising(const RiccatiResult& r, bool discrete, const char* who) {
  const Index n = r.X.rows();
  const double worst =
      discrete ? r.closed_loop_poles.cwiseAbs().maxCoeff() : r.closed_loop_poles.real().maxCoeff();
  const bool stable = discrete ? worst < 1.0 : worst < 0.0;
  if (stable) return;
  std::string m =
      std::string(who) + ": no stabilising solution found: the closed loop A - B K has " +
      (discrete ? "a pole of modulus " : "a pole with real part ") + std::to_string(worst) +
      " (relative residual " + std::to_string(r.relative_residual) + ")";
  if (r.condition_u11 < static_cast<double>(n) * kEps) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2e", r.condition_u11);
    m += "; U11 of the stable invariant subspace is numerically singular (reciprocal condition " +
         std::string(buf) + "): is (A, B) stabilisable, or is X too large for double precision?";
  }
  throw NumericalError(m);
}

double RelativeResidual(const MatrixXd& res, const MatrixXd& X) {
  return res.norm() / std::max(X.norm(), std::numeric_limits<double>::min());
}

// Real Schur form A = U T U' (no ordering); returns false if dgees failed.
bool RealSchur(const MatrixXd& A, MatrixXd* T, MatrixXd* U) {
  const int n = static_cast<int>(A.rows());
  *T = A;
  U->resize(n, n);
  VectorXd wr(n), wi(n);
  int sdim = 0, info = 0, lwork = -1;
  double wq = 0.0;
  const char jobvs = 'V', sort = 'N';
  dgees_(&jobvs, &sort, SelectNone, &n, T->data(), &n, &sdim, wr.data(), wi.data(), U->data(), &n,
         &wq, &lwork, nullptr, &info, 1, 1);
  lwork = std::max(1, static_cast<int>(wq));
  std::vector<double> work(lwork);
  dgees_(&jobvs, &sort, SelectNone, &n, T->data(), &n, &sdim, wr.data(), wi.data(), U->data(), &n,
         work.data(), &lwork, nullptr, &info, 1, 1);
  return info == 0;
}

// Kleinman step: N with Ak' N + N Ak = -res (Bartels-Stewart on the real Schur form of Ak).
bool SolveLyapunov(const MatrixXd& Ak, const MatrixXd& res, MatrixXd* N) {
  MatrixXd T, U;
  if (!RealSchur(Ak, &T, &U)) return false;
  MatrixXd C = -(U.transpose() * res * U);
  const int n = static_cast<int>(Ak.rows());
  const int isgn = 1;
  double scale = 1.0;
  int info = 0;
  const char trana = 'T', tranb = 'N';
  dtrsyl_(&trana, &tranb, &isgn, &n, &n, T.data(), &n, T.data(), &n, C.data(), &n, &scale, &info, 1,
          1);
  if (info < 0 || !(scale > 0.0)) return false;
  // info = 1: Ak and -Ak nearly share an eigenvalue; the perturbed solution is still tried and
  // kept only if it lowers the residual.
  const MatrixXd Nf = U * (C / scale) * U.transpose();
  *N = 0.5 * (Nf + Nf.transpose());  // (not in place: Eigen's transpose aliases)
  return N->allFinite();
}

// Hewer step: N with Ak' N Ak - N = -res. Complex Schur Ak = U T U^H turns it into
// T^H Y T - Y = C, Y = U^H N U, C = -U^H res U; column j of Y solves the lower-triangular
// system (T_jj T^H - I) y_j = c_j - T^H sum_{l<j} y_l T_lj (solvable as |T_ii T_jj| < 1).
bool SolveStein(const MatrixXd& Ak, const MatrixXd& res, MatrixXd* N) {
  const Index n = Ak.rows();
  Eigen::ComplexSchur<MatrixXcd> schur(MatrixXcd(Ak.cast<std::complex<double>>()));
  if (schur.info() != Eigen::Success) return false;
  const MatrixXcd& T = schur.matrixT();
  const MatrixXcd& U = schur.matrixU();
  const MatrixXcd C = -(U.adjoint() * res.cast<std::complex<double>>() * U);
  const MatrixXcd Th = T.adjoint();
  MatrixXcd Y(n, n);
  MatrixXcd M(n, n);
  Eigen::VectorXcd rhs(n);
  for (Index j = 0; j < n; ++j) {
    rhs = C.col(j);
    if (j > 0) rhs.noalias() -= Th * (Y.leftCols(j) * T.col(j).head(j));
    M = T(j, j) * Th;
    M.diagonal().array() -= 1.0;
    Y.col(j) = M.triangularView<Eigen::Lower>().solve(rhs);
  }
  const MatrixXd Nr = (U * Y * U.adjoint()).real();
  *N = 0.5 * (Nr + Nr.transpose());
  return N->allFinite();
}

MatrixXd CareGain(const Prepared& p, const Mat& B, const MatrixXd& X) {
  return p.r_llt.solve(B.transpose() * X + p.S.transpose());
}

MatrixXd DareGain(const Prepared& p, const Mat& A, const Mat& B, const MatrixXd& X) {
  const MatrixXd XB = X * B;
  const MatrixXd Rt = p.R + B.transpose() * XB;
  return Rt.ldlt().solve(XB.transpose() * A + p.S.transpose());
}

// Exact line search of Benner & Byers (IEEE TAC 43(1), 1998): with N the Kleinman step,
// Res(X + t N) = (1 - t) Res - t^2 V, V = N G N, so ||Res(X + t N)||_F^2 is the quartic
// f(t) = a (1 - t)^2 - 2 b t^2 (1 - t) + c t^4 (a = ||Res||^2, b = <Res, V>, c = ||V||^2); its
// minimiser in [0, 2] makes the residual fall even from a poor start, where the full step
// (t = 1) can overshoot.
double CareStepLength(const MatrixXd& res, const MatrixXd& V) {
  const double a = res.squaredNorm(), b = (res.array() * V.array()).sum(), c = V.squaredNorm();
  auto f = [&](double t) {
    return a * (1 - t) * (1 - t) - 2 * b * t * t * (1 - t) + c * t * t * t * t;
  };
  auto df = [&](double t) {
    return 4 * c * t * t * t + 6 * b * t * t + (2 * a - 4 * b) * t - 2 * a;
  };
  // f'(0) = -2a < 0: bracket the roots of the cubic f' on a grid, then bisect.
  double best_t = 1.0, best_f = f(1.0);
  if (f(2.0) < best_f) best_t = 2.0, best_f = f(2.0);
  constexpr int kGrid = 64;
  double t0 = 0.0, d0 = df(0.0);
  for (int k = 1; k <= kGrid; ++k) {
    const double t1 = 2.0 * k / kGrid, d1 = df(t1);
    if (d0 < 0.0 && d1 >= 0.0) {  // a minimum of f in [t0, t1]
      double lo = t0, hi = t1;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (df(mid) < 0.0 ? lo : hi) = mid;
      }
      const double t = 0.5 * (lo + hi);
      if (f(t) < best_f) best_t = t, best_f = f(t);
    }
    t0 = t1;
    d0 = d1;
  }
  return best_t;
}

// Newton refinement shared by both equations: `candidate(X, res, &Xn)` proposes the next
// iterate; it is kept only while the relative residual falls, so the result is never worse
// than the Schur solution.
template <typename Residual, typename Candidate>
void Refine(const RiccatiOptions& options, Residual residual, Candidate candidate,
            RiccatiResult* r) {
  MatrixXd res = residual(r->X);
  r->schur_relative_residual = RelativeResidual(res, r->X);
  double rel = r->schur_relative_residual;
  r->newton_steps = 0;
  for (int step = 0; step < options.max_newton_steps; ++step) {
    if (!(rel > options.newton_tolerance)) break;
    MatrixXd Xn;
    if (!candidate(r->X, res, &Xn)) break;
    MatrixXd resn = residual(Xn);
    const double reln = RelativeResidual(resn, Xn);
    if (!(reln < rel)) break;  // no longer falling: keep the better one
    r->X = std::move(Xn);
    res = std::move(resn);
    rel = reln;
    ++r->newton_steps;
  }
  r->relative_residual = rel;
  r->max_abs_residual = res.cwiseAbs().maxCoeff();
}

Eigen::VectorXcd Eigenvalues(const MatrixXd& M) {
  Eigen::EigenSolver<MatrixXd> es(M, /*computeEigenvectors=*/false);
  return es.eigenvalues();
}

MatrixXd Embed(const MatrixXcd& M) {
  const Index r = M.rows(), c = M.cols();
  MatrixXd E(2 * r, 2 * c);
  E << M.real(), -M.imag(), M.imag(), M.real();
  return E;
}

}  // namespace

bool RiccatiOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (max_newton_steps < 0) {
    return fail("max_newton_steps: expected >= 0, got " + std::to_string(max_newton_steps));
  }
  if (!(newton_tolerance >= 0.0) || !std::isfinite(newton_tolerance)) {
    return fail("newton_tolerance: expected a finite value >= 0, got " +
                std::to_string(newton_tolerance));
  }
  return true;
}

MatrixXd CareResidual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S,
                      const Mat& X) {
  MatrixXd P = B.transpose() * X;  // B' X + S'
  if (S.size() > 0) P += S.transpose();
  const MatrixXd RinvP = R.ldlt().solve(P);
  MatrixXd res = A.transpose() * X + X * A + Q;
  res.noalias() -= P.transpose() * RinvP;
  return res;
}

MatrixXd DareResidual(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S,
                      const Mat& X) {
  const MatrixXd XB = X * B;
  MatrixXd P = XB.transpose() * A;  // B' X A + S'
  if (S.size() > 0) P += S.transpose();
  const MatrixXd Rt = R + B.transpose() * XB;
  const MatrixXd RtinvP = Rt.ldlt().solve(P);
  MatrixXd res = A.transpose() * X * A - X + Q;
  res.noalias() -= P.transpose() * RtinvP;
  return res;
}

namespace {

// One attempt at the CARE, with or without balancing; `p` is scaled in place, so it is a copy.
// With `balance`, a Schur solution that does not stabilise is given up at once (Kleinman's
// refinement needs a stabilising start): the unbalanced attempt follows.
RiccatiResult CareBySchur(const Mat& A, const Mat& B, Prepared p, bool balance,
                          const RiccatiOptions& options) {
  const Index n = p.n;
  VectorXd d = VectorXd::Ones(n);
  if (balance) d = BalanceSymplectic(p.F, p.G, p.Hq);

  MatrixXd H(2 * n, 2 * n);
  H << p.F, -p.G, -p.Hq, -p.F.transpose();
  const int n2 = static_cast<int>(2 * n);
  MatrixXd U(n2, n2);
  VectorXd wr(n2), wi(n2);
  std::vector<int> bwork(n2);
  int sdim = 0, info = 0, lwork = -1;
  double wq = 0.0;
  const char jobvs = 'V', sort = 'S';
  dgees_(&jobvs, &sort, SelectOpenLeftHalfPlane, &n2, H.data(), &n2, &sdim, wr.data(), wi.data(),
         U.data(), &n2, &wq, &lwork, bwork.data(), &info, 1, 1);
  lwork = std::max(1, static_cast<int>(wq));
  std::vector<double> work(lwork);
  dgees_(&jobvs, &sort, SelectOpenLeftHalfPlane, &n2, H.data(), &n2, &sdim, wr.data(), wi.data(),
         U.data(), &n2, work.data(), &lwork, bwork.data(), &info, 1, 1);
  if (info > 0 && info <= n2) {
    throw NumericalError("SolveCare: the QR algorithm failed on the Hamiltonian (dgees info " +
                         std::to_string(info) + ")");
  }
  if (info == n2 + 1) {
    throw NumericalError(
        "SolveCare: the stable eigenvalues of the Hamiltonian could not be ordered first "
        "(dgees info n+1: too close to each other)");
  }
  if (sdim != n || info == n2 + 2) {
    throw NumericalError(
        "SolveCare: no stabilising solution: the Hamiltonian has eigenvalues on the imaginary "
        "axis (" +
        std::to_string(sdim) + " of " + std::to_string(n2) + " in the open left half plane, " +
        std::to_string(n) + " needed)");
  }

  RiccatiResult r;
  const MatrixXd Xb = SubspaceSolution(U, n, &r.condition_u11, "SolveCare");
  r.X = d.asDiagonal() * Xb * d.asDiagonal();
  if (balance) {
    r.closed_loop_poles = Eigenvalues(A - B * CareGain(p, B, r.X));
    r.relative_residual = RelativeResidual(CareResidual(A, B, p.Q, p.R, p.S, r.X), r.X);
    CheckStabilising(r, false, "SolveCare");
  }

  auto residual = [&](const MatrixXd& X) { return CareResidual(A, B, p.Q, p.R, p.S, X); };
  auto candidate = [&](const MatrixXd& X, const MatrixXd& res, MatrixXd* Xn) {
    MatrixXd N;
    if (!SolveLyapunov(A - B * CareGain(p, B, X), res, &N)) return false;
    const MatrixXd W = p.r_llt.matrixL().solve(B.transpose() * N);  // V = N G N = W' W
    const double t = CareStepLength(res, W.transpose() * W);
    *Xn = X + t * N;
    return true;
  };
  Refine(options, residual, candidate, &r);
  r.K = CareGain(p, B, r.X);
  r.closed_loop_poles = Eigenvalues(A - B * r.K);
  CheckStabilising(r, false, "SolveCare");
  return r;
}

// One attempt at the DARE, with or without balancing (needs R^-1 to form G: with a singular R
// the data are used as they are).
RiccatiResult DareByQz(const Mat& A, const Mat& B, Prepared p, bool balance,
                       const RiccatiOptions& options) {
  const Index n = p.n, m = p.m;
  VectorXd d = VectorXd::Ones(n);
  if (balance && p.r_definite) d = BalanceSymplectic(p.F, p.G, p.Hq);
  const VectorXd di = d.cwiseInverse();
  // The state x~ = D x: A~ = D A D^-1, B~ = D B, Q~ = D^-1 Q D^-1, S~ = D^-1 S, X = D X~ D.
  const MatrixXd As = d.asDiagonal() * A * di.asDiagonal();
  const MatrixXd Bs = d.asDiagonal() * B;
  const MatrixXd Qs = di.asDiagonal() * p.Q * di.asDiagonal();
  const MatrixXd Ss = di.asDiagonal() * p.S;

  // Extended pencil in (x, costate, u) (Van Dooren 1981), valid for singular R:
  //   He = [A, 0, B; -Q, I, -S; S', 0, R],  Je = [I, 0, 0; 0, A', 0; 0, -B', 0].
  // A QR of the last block column [B; -S; R] and dropping its first m rows removes u, leaving a
  // 2n x 2n pencil L - z M with the same finite eigenvalues and deflating subspaces.
  const Index ne = 2 * n + m;
  MatrixXd He = MatrixXd::Zero(ne, ne), Je = MatrixXd::Zero(ne, ne);
  He.block(0, 0, n, n) = As;
  He.block(0, 2 * n, n, m) = Bs;
  He.block(n, 0, n, n) = -Qs;
  He.block(n, n, n, n).setIdentity();
  He.block(n, 2 * n, n, m) = -Ss;
  He.block(2 * n, 0, m, n) = Ss.transpose();
  He.block(2 * n, 2 * n, m, m) = p.R;
  Je.block(0, 0, n, n).setIdentity();
  Je.block(n, n, n, n) = As.transpose();
  Je.block(2 * n, n, m, n) = -Bs.transpose();
  const Eigen::HouseholderQR<MatrixXd> qr(He.rightCols(m));
  const MatrixXd Hq = qr.householderQ().adjoint() * He.leftCols(2 * n);
  const MatrixXd Jq = qr.householderQ().adjoint() * Je.leftCols(2 * n);
  const int n2 = static_cast<int>(2 * n);
  MatrixXd L = Hq.bottomRows(n2), M = Jq.bottomRows(n2);
  MatrixXd VL(1, 1), VR(n2, n2);
  VectorXd ar(n2), ai(n2), be(n2);
  std::vector<int> bwork(n2);
  int sdim = 0, info = 0, lwork = -1, one = 1;
  double wq = 0.0;
  const char jobvsl = 'N', jobvsr = 'V', sort = 'S';
  dgges_(&jobvsl, &jobvsr, &sort, SelectInsideUnitCircle, &n2, L.data(), &n2, M.data(), &n2, &sdim,
         ar.data(), ai.data(), be.data(), VL.data(), &one, VR.data(), &n2, &wq, &lwork,
         bwork.data(), &info, 1, 1, 1);
  lwork = std::max(1, static_cast<int>(wq));
  std::vector<double> work(lwork);
  dgges_(&jobvsl, &jobvsr, &sort, SelectInsideUnitCircle, &n2, L.data(), &n2, M.data(), &n2, &sdim,
         ar.data(), ai.data(), be.data(), VL.data(), &one, VR.data(), &n2, work.data(), &lwork,
         bwork.data(), &info, 1, 1, 1);
  if ((info > 0 && info <= n2 + 1) || info == n2 + 3) {
    throw NumericalError(
        "SolveDare: the QZ algorithm failed on the symplectic pencil (dgges info " +
        std::to_string(info) + ")");
  }
  if (sdim != n || info == n2 + 2) {
    throw NumericalError(
        "SolveDare: no stabilising solution: the symplectic pencil has eigenvalues on the unit "
        "circle (" +
        std::to_string(sdim) + " of " + std::to_string(n2) + " inside, " + std::to_string(n) +
        " needed)");
  }

  RiccatiResult r;
  const MatrixXd Xb = SubspaceSolution(VR, n, &r.condition_u11, "SolveDare");
  r.X = d.asDiagonal() * Xb * d.asDiagonal();

  auto residual = [&](const MatrixXd& X) { return DareResidual(A, B, p.Q, p.R, p.S, X); };
  auto candidate = [&](const MatrixXd& X, const MatrixXd& res, MatrixXd* Xn) {
    MatrixXd N;
    if (!SolveStein(A - B * DareGain(p, A, B, X), res, &N)) return false;
    *Xn = X + N;
    return true;
  };
  Refine(options, residual, candidate, &r);
  if (Eigen::LLT<MatrixXd>(p.R + B.transpose() * r.X * B).info() != Eigen::Success) {
    throw NumericalError(
        "SolveDare: R + B' X B is not positive definite at the computed X "
        "(R singular and the problem not regular?)");
  }
  r.K = DareGain(p, A, B, r.X);
  r.closed_loop_poles = Eigenvalues(A - B * r.K);
  CheckStabilising(r, true, "SolveDare");
  return r;
}

// Balancing usually makes the subspace better conditioned, but not always: near the limit of
// double precision (||X|| ~ 1e15, U11 with reciprocal condition ~ 1e-17) the balanced subspace
// can tip into an X that does not stabilise while the unbalanced one does. So when the balanced
// attempt fails for numerical reasons or leaves a relative residual above kRetryAbove, the
// unbalanced one is tried too and the better stabilising answer kept; if both fail, the
// balanced attempt's error is the one reported.
constexpr double kRetryAbove = 1e-8;

template <typename Attempt>
RiccatiResult BalancedThenPlain(bool balance, Attempt attempt) {
  if (!balance) return attempt(false);
  std::optional<RiccatiResult> first;
  std::optional<Error> first_error;
  try {
    first = attempt(true);
    first->balanced = true;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kNumerical) throw;
    first_error = e;
  }
  if (first && first->relative_residual <= kRetryAbove) return *first;
  try {
    RiccatiResult second = attempt(false);
    if (!first || second.relative_residual < first->relative_residual) return second;
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kNumerical) throw;
    if (!first) throw *first_error;
  }
  return *first;
}

}  // namespace

RiccatiResult SolveCare(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S,
                        const RiccatiOptions& options) {
  const Prepared p = Prepare(A, B, Q, R, S, options, "SolveCare", false);
  return BalancedThenPlain(options.balance,
                           [&](bool balance) { return CareBySchur(A, B, p, balance, options); });
}

RiccatiResult SolveDare(const Mat& A, const Mat& B, const Mat& Q, const Mat& R, const Mat& S,
                        const RiccatiOptions& options) {
  const Prepared p = Prepare(A, B, Q, R, S, options, "SolveDare", true);
  return BalancedThenPlain(options.balance && p.r_definite,
                           [&](bool balance) { return DareByQz(A, B, p, balance, options); });
}

// The embedding E(M) = [Re M, -Im M; Im M, Re M] is an injective real-algebra homomorphism with
// E(M^H) = E(M)', so E(X) of the complex stabilising X solves the real DARE of (E(A), E(B),
// E(Q), E(R)); spec E(A - B K) = spec(A - B K) u conj(spec(A - B K)) is inside the unit circle,
// so E(X) is a stabilising solution, and by uniqueness of the stabilising solution it is the one
// SolveDare returns. X is read back from the blocks (averaging the two copies of each).
ComplexRiccatiResult SolveDareComplex(const Eigen::Ref<const MatrixXcd>& A,
                                      const Eigen::Ref<const MatrixXcd>& B,
                                      const Eigen::Ref<const MatrixXcd>& Q,
                                      const Eigen::Ref<const MatrixXcd>& R,
                                      const RiccatiOptions& options) {
  const Index n = A.rows(), m = B.cols();
  if (n < 1 || A.cols() != n) {
    throw UsageError("SolveDareComplex: A: expected a non-empty square matrix, got " +
                     ShapeText(A.rows(), A.cols()));
  }
  if (B.rows() != n || B.cols() < 1) {
    throw UsageError("SolveDareComplex: B: expected " + std::to_string(n) +
                     " rows (as A) and >= 1 column, got " + ShapeText(B.rows(), B.cols()));
  }
  if (Q.rows() != n || Q.cols() != n) {
    throw UsageError("SolveDareComplex: Q: expected " + ShapeText(n, n) + " (as A), got " +
                     ShapeText(Q.rows(), Q.cols()));
  }
  if (R.rows() != m || R.cols() != m) {
    throw UsageError("SolveDareComplex: R: expected " + ShapeText(m, m) + " (B has " +
                     std::to_string(m) + " columns), got " + ShapeText(R.rows(), R.cols()));
  }
  auto hermitian = [](const Eigen::Ref<const MatrixXcd>& M, const char* name) {
    const double scale = M.cwiseAbs().maxCoeff();
    if ((M - M.adjoint()).cwiseAbs().maxCoeff() > kSymmetryTol * scale) {
      throw UsageError(std::string("SolveDareComplex: ") + name + ": expected a Hermitian matrix");
    }
  };
  hermitian(Q, "Q");
  hermitian(R, "R");
  const RiccatiResult real = SolveDare(Embed(A), Embed(B), Embed(Q), Embed(R), MatrixXd(), options);
  const MatrixXd& E = real.X;
  ComplexRiccatiResult r;
  const MatrixXd Xr = 0.5 * (E.topLeftCorner(n, n) + E.bottomRightCorner(n, n));
  const MatrixXd Xi = 0.5 * (E.bottomLeftCorner(n, n) - E.topRightCorner(n, n));
  r.X = MatrixXcd(n, n);
  r.X.real() = 0.5 * (Xr + Xr.transpose());
  r.X.imag() = 0.5 * (Xi - Xi.transpose());
  const MatrixXcd XB = r.X * B;
  const MatrixXcd Rt = R + B.adjoint() * XB;
  const MatrixXcd P = XB.adjoint() * A;  // B^H X A
  r.K = Rt.ldlt().solve(P);
  const MatrixXcd res = A.adjoint() * r.X * A - r.X + Q - P.adjoint() * r.K;
  r.relative_residual = res.norm() / std::max(r.X.norm(), std::numeric_limits<double>::min());
  r.max_abs_residual = res.cwiseAbs().maxCoeff();
  return r;
}

}  // namespace vibiso
