#include "vibiso/ident/subspace.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/okid.h"

namespace vibiso {
namespace {

using Indices = std::vector<Eigen::Index>;

constexpr const char* kSubspaceWho = "n4sid";

// Rows of the Gram for lags [lag0, lag1) and channels [c0, c0 + count) of z = [u; y] (d channels
// per lag), lag-major so that a block of outputs is ordered like Gamma_s.
Indices LagChannels(int lag0, int lag1, Eigen::Index c0, Eigen::Index count, Eigen::Index d) {
  Indices idx;
  for (int t = lag0; t < lag1; ++t) {
    for (Eigen::Index c = 0; c < count; ++c) idx.push_back(t * d + c0 + c);
  }
  return idx;
}

Indices Concat(const Indices& a, const Indices& b) {
  Indices r = a;
  r.insert(r.end(), b.begin(), b.end());
  return r;
}

// G = H H^T for the block Hankel matrix of 2 s block rows and nc columns of z (N x d rows). The
// first block row costs 2 s products of nc-long columns; every other block follows exactly from
// the shift recursion of the header (the two sums differ by one leading and one trailing column).
Eigen::MatrixXd HankelGram(const Eigen::MatrixXd& z, int lags, Eigen::Index nc) {
  const Eigen::Index d = z.cols();
  Eigen::MatrixXd g(lags * d, lags * d);
  const auto z0 = z.middleRows(0, nc);
  for (int j = 0; j < lags; ++j) {
    g.block(0, j * d, d, d).noalias() = z0.transpose() * z.middleRows(j, nc);
  }
  for (int i = 1; i < lags; ++i) {
    for (int j = i; j < lags; ++j) {
      g.block(i * d, j * d, d, d) = g.block((i - 1) * d, (j - 1) * d, d, d) -
                                    z.row(i - 1).transpose() * z.row(j - 1) +
                                    z.row(i - 1 + nc).transpose() * z.row(j - 1 + nc);
    }
  }
  for (int i = 0; i < lags; ++i) {
    for (int j = 0; j < i; ++j) {
      g.block(i * d, j * d, d, d) = g.block(j * d, i * d, d, d).transpose();
    }
  }
  return g;
}

struct Projection {
  Eigen::MatrixXd coefficient;  // L_p: |out| x |past|
  Eigen::MatrixXd weighted;     // Sigma_{out past|f} V_r Lambda_r^-1/2 (M sqrt(Nc) of step 2)
  int rank = 0;                 // eigen-directions of Sigma_{past past|f} kept
  double input_condition = 0.0;
};

// Oblique projection of the `out` rows along the `f` rows onto the `past` rows (step 1).
Projection Oblique(const Eigen::MatrixXd& g, const Indices& f, const Indices& past,
                   const Indices& out, double rank_tol) {
  const Eigen::MatrixXd sff = g(f, f);
  Eigen::LLT<Eigen::MatrixXd> llt(sff);
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sff, Eigen::EigenvaluesOnly).eigenvalues();
  // A relative eigenvalue of 1e-14 is a data direction at 1e-7 of the largest: the inputs do
  // not excite the 2 s lags independently (a constant or too slow input, or too few samples).
  if (llt.info() != Eigen::Success || !(ev(0) > 1e-14 * ev(ev.size() - 1))) {
    throw InputError(std::string(kSubspaceWho) +
                     ": the inputs are not persistently exciting over 2 x --block-rows lags "
                     "(their lagged covariance is singular); lower --block-rows or use a "
                     "richer input");
  }
  Projection p;
  p.input_condition = std::sqrt(ev(ev.size() - 1) / ev(0));
  const Eigen::MatrixXd sfp = g(f, past), sfo = g(f, out);
  const Eigen::MatrixXd spp = g(past, past) - sfp.transpose() * llt.solve(sfp);
  const Eigen::MatrixXd sop = g(out, past) - sfo.transpose() * llt.solve(sfp);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(spp);
  const Eigen::VectorXd& lam = eig.eigenvalues();  // ascending
  const double top = lam(lam.size() - 1);
  Eigen::Index first = 0;
  while (first < lam.size() && !(lam(first) > rank_tol * top)) ++first;
  const Eigen::Index r = lam.size() - first;
  p.rank = static_cast<int>(r);
  const Eigen::MatrixXd vr = eig.eigenvectors().rightCols(r);
  const Eigen::ArrayXd lr = lam.tail(r).array();
  const Eigen::MatrixXd sv = sop * vr;
  p.weighted = sv * lr.rsqrt().matrix().asDiagonal();
  p.coefficient = sv * lr.inverse().matrix().asDiagonal() * vr.transpose();
  return p;
}

// Largest-gap order rule (okid.h rule 4), with the same wording in the rule text.
int ChooseOrder(const Eigen::VectorXd& sigma, double sv_floor, int max_order, int bound,
                std::string* rule_text) {
  const double floor = sv_floor * sigma(0);
  const Eigen::Index n_sigma = sigma.size();
  Eigen::Index signal = 0;
  while (signal < n_sigma && sigma(signal) > floor) ++signal;
  const Eigen::Index limit = std::min<Eigen::Index>(signal, max_order);
  return LargestGapOrder(sigma, floor, limit, bound > 0, rule_text);
}

// Residual cross-covariance E[(o1 - T1 r1)(o2 - T2 r2)^T] from the Gram s of all rows.
Eigen::MatrixXd ResidualCov(const Eigen::MatrixXd& s, const Indices& o1, const Indices& r1,
                            const Eigen::MatrixXd& t1, const Indices& o2, const Indices& r2,
                            const Eigen::MatrixXd& t2) {
  return s(o1, o2) - t1 * s(r1, o2) - s(o1, r2) * t2.transpose() + t1 * s(r1, r2) * t2.transpose();
}

struct OutputErrorFit {
  Eigen::MatrixXd B, D;
  Eigen::VectorXd x0;
  double condition = 0.0;
};

// y(k) = C A^k x0 + sum_{t<k} C A^(k-1-t) B u(t) + D u(k) is linear in (vec B, vec D, x0). The
// regressor of vec B at k is C Z(k), Z(k+1) = A Z(k) + u(k)^T (x) I_n (n x n m); rows are
// accumulated into the normal equations a chunk at a time, so memory is O(chunk q p).
OutputErrorFit FitInputMatrices(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c,
                                const Eigen::Ref<const Eigen::MatrixXd>& u,
                                const Eigen::Ref<const Eigen::MatrixXd>& y, bool feedthrough) {
  const Eigen::Index n = a.rows(), m = u.cols(), q = y.cols(), n_samples = y.rows();
  const Eigen::Index nb = n * m, nd = feedthrough ? q * m : 0, p = nb + nd + n;
  constexpr Eigen::Index kChunk = 256;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p);
  Eigen::MatrixXd phi(kChunk * q, p);
  Eigen::VectorXd target(kChunk * q);
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(n, nb), az(n, nb);
  Eigen::MatrixXd cak = c, next(q, n);
  for (Eigen::Index k0 = 0; k0 < n_samples; k0 += kChunk) {
    const Eigen::Index len = std::min(kChunk, n_samples - k0);
    phi.setZero();
    for (Eigen::Index t = 0; t < len; ++t) {
      const Eigen::Index k = k0 + t;
      phi.block(t * q, 0, q, nb).noalias() = c * z;
      for (Eigen::Index j = 0; feedthrough && j < m; ++j) {
        for (Eigen::Index i = 0; i < q; ++i) phi(t * q + i, nb + j * q + i) = u(k, j);
      }
      phi.block(t * q, nb + nd, q, n) = cak;
      target.segment(t * q, q) = y.row(k).transpose();
      az.noalias() = a * z;
      z = az;
      for (Eigen::Index j = 0; j < m; ++j) z.block(0, j * n, n, n).diagonal().array() += u(k, j);
      next.noalias() = cak * a;
      cak = next;
    }
    const auto rows = phi.topRows(len * q);
    normal.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
    rhs.noalias() += rows.transpose() * target.head(len * q);
  }
  normal = normal.selfadjointView<Eigen::Lower>();
  // Jacobi scaling: the x0 columns decay and the B columns grow with the plant's gain.
  Eigen::VectorXd scale = normal.diagonal().cwiseSqrt();
  for (Eigen::Index i = 0; i < p; ++i) scale(i) = scale(i) > 0.0 ? 1.0 / scale(i) : 1.0;
  const Eigen::MatrixXd scaled = scale.asDiagonal() * normal * scale.asDiagonal();
  const Eigen::VectorXd ev =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scaled, Eigen::EigenvaluesOnly).eigenvalues();
  OutputErrorFit fit;
  // cond^2 of the regressor above 1e26 (cond 1e13): B and D are not determined by the data.
  if (!(ev(0) > 1e-26 * ev(p - 1))) {
    throw NumericalError(std::string(kSubspaceWho) +
                         ": B and D are not determined by the data at this --model-order (the "
                         "output-error regressor is singular); lower --model-order");
  }
  fit.condition = std::sqrt(ev(p - 1) / ev(0));
  const Eigen::VectorXd theta = scale.asDiagonal() * scaled.ldlt().solve(scale.asDiagonal() * rhs);
  fit.B = Eigen::Map<const Eigen::MatrixXd>(theta.data(), n, m);
  fit.D = feedthrough ? Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(theta.data() + nb, q, m))
                      : Eigen::MatrixXd::Zero(q, m);
  fit.x0 = theta.tail(n);
  return fit;
}

// Riccati difference equation from P = 0 until P stops changing (relative 1e-12) or 20000
// steps; the predictor gain of the last P. Its convergence rate is rho(A - K C)^2 per step.
Eigen::MatrixXd KalmanGain(const Eigen::MatrixXd& a, const Eigen::MatrixXd& c,
                           const Eigen::MatrixXd& q, const Eigen::MatrixXd& s,
                           const Eigen::MatrixXd& r, int* iterations) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(a.rows(), a.rows());
  Eigen::MatrixXd k;
  int it = 0;
  for (; it < 20000; ++it) {
    const Eigen::MatrixXd cross = a * p * c.transpose() + s;
    const Eigen::LLT<Eigen::MatrixXd> inn(c * p * c.transpose() + r);
    k = inn.solve(cross.transpose()).transpose();
    Eigen::MatrixXd next = a * p * a.transpose() + q - k * cross.transpose();
    next = 0.5 * (next + next.transpose()).eval();
    const double change = (next - p).norm(), size = next.norm();
    p = std::move(next);
    if (change <= 1e-12 * size) break;
  }
  *iterations = it + 1;
  const Eigen::MatrixXd cross = a * p * c.transpose() + s;
  return (c * p * c.transpose() + r).llt().solve(cross.transpose()).transpose();
}

// Sum of squared one-step errors of the predictor xhat(k+1) = A xhat + B u + K (y - C xhat - D u)
// from xhat(0) = 0 (infinite when it diverges).
double PredictorSse(const StateSpace& sys, const Eigen::MatrixXd& k,
                    const Eigen::Ref<const Eigen::MatrixXd>& u,
                    const Eigen::Ref<const Eigen::MatrixXd>& y) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
  double sse = 0.0;
  for (Eigen::Index t = 0; t < y.rows(); ++t) {
    const Eigen::VectorXd e = y.row(t).transpose() - sys.C * x - sys.D * u.row(t).transpose();
    sse += e.squaredNorm();
    x = (sys.A * x + sys.B * u.row(t).transpose() + k * e).eval();
  }
  return std::isfinite(sse) ? sse : std::numeric_limits<double>::infinity();
}

void CheckChannels(const Eigen::Ref<const Eigen::MatrixXd>& x, const char* what) {
  if (const auto bad = FirstNonFinite(x)) {
    throw InputError(std::string(kSubspaceWho) + ": " + what + " sample " +
                     std::to_string(bad->row) + " of column " + std::to_string(bad->col) +
                     " is not finite");
  }
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const double lo = x.col(c).minCoeff(), hi = x.col(c).maxCoeff();
    if (!(hi - lo > 1e-12 * std::max(std::abs(lo), std::abs(hi)))) {
      throw InputError(std::string(kSubspaceWho) + ": " + what + " column " + std::to_string(c) +
                       " is constant (" + ShortNumber(lo) +
                       "); subspace identification needs every channel to vary");
    }
  }
}

}  // namespace

SubspaceResult IdentifySubspace(const Eigen::Ref<const Eigen::MatrixXd>& u,
                                const Eigen::Ref<const Eigen::MatrixXd>& y, double dt,
                                const SubspaceOptions& o) {
  const std::string who = kSubspaceWho;
  const int s = o.block_rows;
  if (s < 2) throw UsageError(who + ": --block-rows must be >= 2, got " + std::to_string(s));
  if (o.order < 0) throw UsageError(who + ": --model-order must be >= 0 (0 = automatic)");
  if (o.plant_order_bound < 0) throw UsageError(who + ": --plant-order must be >= 0");
  if (!(o.sv_floor > 0.0 && o.sv_floor < 1.0) || !(o.rank_tol > 0.0 && o.rank_tol < 1.0)) {
    throw UsageError(who + ": sv_floor and rank_tol must be in (0, 1)");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw UsageError(who + ": sample time must be > 0 s, got " + ShortNumber(dt));
  }
  const Eigen::Index n_samples = y.rows(), m = u.cols(), q = y.cols();
  if (m < 1) throw InputError(who + ": subspace identification needs input channels, got none");
  if (q < 1) throw InputError(who + ": subspace identification needs output channels, got none");
  if (u.rows() != n_samples) {
    throw InputError(who + ": inputs have " + std::to_string(u.rows()) + " samples, outputs " +
                     std::to_string(n_samples));
  }
  const Eigen::Index d = m + q;
  const Eigen::Index need = 2 * s + 2 * s * d;
  if (n_samples < need) {
    throw InputError(who + ": " + std::to_string(n_samples) + " samples are too few for " +
                     "--block-rows " + std::to_string(s) + " with " + std::to_string(m) +
                     " inputs and " + std::to_string(q) + " outputs (need >= 2 s (1 + m + q) = " +
                     std::to_string(need) + "); lower --block-rows or use a longer record");
  }
  const Eigen::Index max_order = (s - 1) * q;
  if (o.order > max_order) {
    throw UsageError(who + ": --model-order " + std::to_string(o.order) +
                     " exceeds (--block-rows - 1) x outputs = " + std::to_string(max_order) +
                     "; raise --block-rows or lower --model-order");
  }
  CheckChannels(u, "input");
  CheckChannels(y, "output");

  Eigen::MatrixXd z(n_samples, d);
  z << u, y;
  const Eigen::Index nc = n_samples - 2 * s + 1;
  const Eigen::MatrixXd g = HankelGram(z, 2 * s, nc) / static_cast<double>(nc);

  // Step 1-2: projection at lag s, SVD of the weighted projection.
  const Indices uf = LagChannels(s, 2 * s, 0, m, d), yf = LagChannels(s, 2 * s, m, q, d);
  const Indices wp = Concat(LagChannels(0, s, 0, m, d), LagChannels(0, s, m, q, d));
  const Projection p0 = Oblique(g, uf, wp, yf, o.rank_tol);
  Eigen::BDCSVD<Eigen::MatrixXd> svd(p0.weighted, Eigen::ComputeThinU);
  SubspaceResult r;
  r.block_rows = s;
  r.columns = nc;
  r.past_rank = p0.rank;
  r.input_condition = p0.input_condition;
  r.singular_values = svd.singularValues();
  const Eigen::VectorXd& sigma = r.singular_values;
  if (!(sigma.size() > 0 && sigma(0) > 0.0)) {
    throw NumericalError(who + ": the projected outputs are zero: no response to the inputs");
  }
  int n = o.order;
  if (n == 0) {
    // Without a bound, only the first half of the s q singular values: the spectrum's tail
    // drops at the dimension limit (on the centred CD-player arm, s = 15, the largest gap was
    // sigma_28 / sigma_29 and B, D were then not determined), which is no model order.
    const Eigen::Index unbounded = std::min<Eigen::Index>(max_order, s * q / 2);
    const int bound = static_cast<int>(o.plant_order_bound > 0
                                           ? std::min<Eigen::Index>(o.plant_order_bound, max_order)
                                           : std::max<Eigen::Index>(1, unbounded));
    n = ChooseOrder(sigma, o.sv_floor, std::min<int>(bound, static_cast<int>(sigma.size())),
                    o.plant_order_bound, &r.order_rule);
  } else {
    if (n > sigma.size() || !(sigma(n - 1) > o.sv_floor * sigma(0))) {
      throw NumericalError(who + ": --model-order " + std::to_string(n) +
                           " exceeds the numerical rank of the projected data (singular values "
                           "above sv_floor x sigma_1); lower --model-order");
    }
    r.order_rule = "given";
  }
  r.order = n;

  // Step 3: Gamma_s and the two state sequences as maps of the Gram's rows.
  const Eigen::ArrayXd root = sigma.head(n).array().sqrt();
  const Eigen::MatrixXd un = svd.matrixU().leftCols(n);
  const Eigen::MatrixXd gamma = un * root.matrix().asDiagonal();
  const Eigen::MatrixXd gamma_pinv = root.inverse().matrix().asDiagonal() * un.transpose();
  const Eigen::MatrixXd gamma_short = gamma.topRows((s - 1) * q);
  const Eigen::MatrixXd gamma_short_pinv =
      gamma_short.completeOrthogonalDecomposition().pseudoInverse();
  const Indices uf1 = LagChannels(s + 1, 2 * s, 0, m, d), yf1 = LagChannels(s + 1, 2 * s, m, q, d);
  const Indices wp1 = Concat(LagChannels(0, s + 1, 0, m, d), LagChannels(0, s + 1, m, q, d));
  const Projection p1 = Oblique(g, uf1, wp1, yf1, o.rank_tol);

  const Eigen::Index total = 2 * s * d;
  const Eigen::Index rows = 2 * n + m + q;
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(rows, total);
  const Eigen::MatrixXd x0 = gamma_pinv * p0.coefficient, x1 = gamma_short_pinv * p1.coefficient;
  for (std::size_t k = 0; k < wp.size(); ++k) t.block(0, wp[k], n, 1) = x0.col(k);
  for (Eigen::Index c = 0; c < m; ++c) t(n + c, s * d + c) = 1.0;
  for (std::size_t k = 0; k < wp1.size(); ++k) t.block(n + m, wp1[k], n, 1) = x1.col(k);
  for (Eigen::Index c = 0; c < q; ++c) t(2 * n + m + c, s * d + m + c) = 1.0;
  const Eigen::MatrixXd cov = t * g * t.transpose();

  // Step 4: [X_{s+1}; Y_s] on [X_s; U_s].
  Indices xs, us, xs1, ys;
  for (int i = 0; i < n; ++i) xs.push_back(i);
  for (Eigen::Index c = 0; c < m; ++c) us.push_back(n + c);
  for (int i = 0; i < n; ++i) xs1.push_back(n + m + i);
  for (Eigen::Index c = 0; c < q; ++c) ys.push_back(2 * n + m + c);
  const Indices xu = Concat(xs, us);
  const Indices& ry = o.estimate_feedthrough ? xu : xs;
  // A and C from the shift invariance of Gamma_s (MOESP): Gamma_{s-1} A = Gamma_s without its
  // first block row, C = its first block row. Unlike A from the state regression this does not
  // depend on the states' accuracy, which the finite-s bias degrades on coloured inputs.
  StateSpace& sys = r.model;
  sys.dt = dt;
  sys.A = gamma_short_pinv * gamma.bottomRows((s - 1) * q);
  sys.C = gamma.topRows(q);
  // B, D and x(0) by output-error least squares with A and C fixed (step 4).
  const OutputErrorFit oe = FitInputMatrices(sys.A, sys.C, u, y, o.estimate_feedthrough);
  sys.B = oe.B;
  sys.D = oe.D;
  r.initial_state = oe.x0;
  r.regressor_condition = oe.condition;
  Eigen::MatrixXd theta_x(n, n + m), theta_y(q, ry.size());
  theta_x << sys.A, sys.B;
  theta_y.leftCols(n) = sys.C;
  if (o.estimate_feedthrough) theta_y.rightCols(m) = sys.D;

  // Step 5: residual covariances Q, S, R, then the steady Kalman predictor gain from the
  // Riccati equation P = A P A^T + Q - (A P C^T + S)(C P C^T + R)^-1 (A P C^T + S)^T,
  // K = (A P C^T + S)(C P C^T + R)^-1 (the book's Algorithm 2, step 5). P = 0 solves it when the
  // states are exact Kalman states (Q = K R K^T, S = K R); the finite-s states are not, and
  // K = S R^-1 alone then leaves correlated, too large innovations.
  const Eigen::MatrixXd q_ww = ResidualCov(cov, xs1, xu, theta_x, xs1, xu, theta_x);
  const Eigen::MatrixXd s_wv = ResidualCov(cov, xs1, xu, theta_x, ys, ry, theta_y);
  Eigen::MatrixXd r_vv = ResidualCov(cov, ys, ry, theta_y, ys, ry, theta_y);
  r_vv = 0.5 * (r_vv + r_vv.transpose()).eval();
  r.noise_covariance = r_vv;
  const double out_var = cov(ys, ys).diagonal().maxCoeff();
  const Eigen::VectorXd r_eig =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r_vv, Eigen::EigenvaluesOnly).eigenvalues();
  r.observer_gain = Eigen::MatrixXd::Zero(n, q);
  // Noise-free data give R ~ 0 (rounding, below 1e-10 of the output variance): no innovation,
  // no gain (the predictor is the free run).
  r.gain_method = "none (no innovation)";
  if (r_eig(0) > 1e-10 * out_var) {
    const Eigen::MatrixXd k_riccati =
        KalmanGain(sys.A, sys.C, q_ww, s_wv, r_vv, &r.riccati_iterations);
    const double sse_riccati = PredictorSse(sys, k_riccati, u, y);
    r.observer_gain = k_riccati;
    r.gain_method = "riccati";
    // Second candidate (Hannan-Rissanen): innovations e^ from an AR(s) fit of the free-run
    // residual eps = H(q) e, then eps - e^ = C (qI - A)^-1 K e^ is linear in K for the known A,
    // C. It has no finite-s state bias; the one with the smaller one-step error is kept.
    try {
      Eigen::VectorXd x = oe.x0;
      Eigen::MatrixXd eps(n_samples, q);
      for (Eigen::Index k = 0; k < n_samples; ++k) {
        eps.row(k) = (y.row(k).transpose() - sys.C * x - sys.D * u.row(k).transpose()).transpose();
        x = (sys.A * x + sys.B * u.row(k).transpose()).eval();
      }
      ArxOptions ao;
      ao.order = s;
      const Eigen::MatrixXd none(n_samples, 0);
      const ArxFit ar = FitArx(eps, none, dt, ao);
      const Eigen::MatrixXd e_hat = ArxResidual(ar.model, eps, none);
      const Eigen::MatrixXd coloured = eps.bottomRows(e_hat.rows()) - e_hat;
      const OutputErrorFit kf = FitInputMatrices(sys.A, sys.C, e_hat, coloured, false);
      const double radius = (sys.A - kf.B * sys.C).eigenvalues().cwiseAbs().maxCoeff();
      if (radius < 1.0 && PredictorSse(sys, kf.B, u, y) < sse_riccati) {
        r.observer_gain = kf.B;
        r.gain_method = "prewhitened";
      }
    } catch (const Error& e) {
      // The AR or gain regression is singular: keep the Riccati gain.
      if (e.kind() != ErrorKind::kNumerical) throw;
    }
  }
  r.observer_spectral_radius =
      n > 0 ? (sys.A - r.observer_gain * sys.C).eigenvalues().cwiseAbs().maxCoeff() : 0.0;
  return r;
}

}  // namespace vibiso
