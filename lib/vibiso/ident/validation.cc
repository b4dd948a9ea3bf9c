#include "vibiso/ident/validation.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr double kWhiteBand99 = 2.576;  // two-sided 99 % point of the standard normal
constexpr double kUpper99 = 2.326348;   // one-sided 99 % point of the standard normal

// 99 % point of chi-squared with d degrees of freedom, Wilson-Hilferty cube-root normal
// approximation: within 0.21 % of the exact quantile for d >= 2 (0.74 % low at d = 1); the tail
// probability at it is 0.99 .. 1.03 % for every d.
double ChiSquared99(int d) {
  const double a = 2.0 / (9.0 * d);
  const double t = 1.0 - a + kUpper99 * std::sqrt(a);
  return d * t * t * t;
}

void CheckLags(int lags, Eigen::Index n, const char* who) {
  if (lags < 1 || lags >= n) {
    throw UsageError(std::string(who) + ": whiteness_lags must be in [1, N) = [1, " +
                     std::to_string(n) + "), got " + std::to_string(lags));
  }
}

// The model with p beta matrices of shape q x m even when an AR model was given with none.
ArxModel WithInputs(const ArxModel& model, Eigen::Index m) {
  ArxModel full = model;
  if (full.beta.empty())
    full.beta.assign(model.alpha.size(), Eigen::MatrixXd::Zero(model.outputs(), m));
  return full;
}

// The limit above which a free-run sample has diverged (see Validation::free_run_diverged_at).
double DivergenceLimit(const Eigen::Ref<const Eigen::MatrixXd>& y) {
  const double scale = y.size() > 0 ? y.cwiseAbs().maxCoeff() : 0.0;
  return kDivergedFactor * (scale > 0.0 ? scale : 1.0);
}

bool Diverged(const Eigen::Ref<const Eigen::VectorXd>& sample, double limit) {
  // Written so that NaN counts as diverged.
  return !(sample.cwiseAbs().maxCoeff() <= limit);
}

// The fit over a prediction that stopped at `at` (-1 = ran to the end): NaN for every output
// when it stopped.
Eigen::VectorXd FreeRunFit(const Eigen::Ref<const Eigen::MatrixXd>& y,
                           const Eigen::Ref<const Eigen::MatrixXd>& yhat, Eigen::Index at) {
  if (at < 0) return FitPercent(y, yhat);
  return Eigen::VectorXd::Constant(y.cols(), std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

Eigen::VectorXd FitPercent(const Eigen::Ref<const Eigen::MatrixXd>& y,
                           const Eigen::Ref<const Eigen::MatrixXd>& yhat) {
  if (y.rows() != yhat.rows() || y.cols() != yhat.cols()) {
    throw InputError("FitPercent: measured y is " + ShapeText(y.rows(), y.cols()) +
                     " but prediction is " + ShapeText(yhat.rows(), yhat.cols()));
  }
  if (y.rows() == 0) throw InputError("FitPercent: no samples (n = 0)");
  Eigen::VectorXd fit(y.cols());
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    const double spread = (y.col(c).array() - y.col(c).mean()).matrix().norm();
    const double error = (y.col(c) - yhat.col(c)).norm();
    fit(c) =
        spread > 0.0 ? 100.0 * (1.0 - error / spread) : std::numeric_limits<double>::quiet_NaN();
  }
  return fit;
}

Whiteness ResidualWhiteness(const Eigen::Ref<const Eigen::MatrixXd>& residual, int lags) {
  const Eigen::Index n = residual.rows(), q = residual.cols();
  CheckLags(lags, n, "ResidualWhiteness");
  Whiteness w;
  w.lags = lags;
  w.band = kWhiteBand99 / std::sqrt(static_cast<double>(n));
  w.max_abs = Eigen::VectorXd::Zero(q);
  w.outside = Eigen::VectorXi::Zero(q);
  w.ljung_box = Eigen::VectorXd::Zero(q);
  w.ljung_box_limit = ChiSquared99(lags);
  w.white.assign(static_cast<size_t>(q), true);
  w.autocorrelation = Eigen::MatrixXd::Zero(lags, q);
  const double nd = static_cast<double>(n);
  const int allowed = static_cast<int>(std::ceil(0.01 * lags)) + 1;
  for (Eigen::Index c = 0; c < q; ++c) {
    const auto e = residual.col(c);
    const double r0 = e.squaredNorm();
    // An identically zero residual has no measurable correlation: r = 0, white.
    if (!(r0 > 0.0)) continue;
    for (int tau = 1; tau <= lags; ++tau) {
      const double r = e.head(n - tau).dot(e.tail(n - tau)) / r0;
      w.autocorrelation(tau - 1, c) = r;
      w.max_abs(c) = std::max(w.max_abs(c), std::abs(r));
      if (std::abs(r) > w.band) ++w.outside(c);
      w.ljung_box(c) += r * r / (nd - tau);
    }
    w.ljung_box(c) *= nd * (nd + 2.0);
    w.white[c] = w.outside(c) <= allowed && w.ljung_box(c) <= w.ljung_box_limit;
  }
  return w;
}

Validation ValidateArx(const ArxModel& model, const Eigen::Ref<const Eigen::MatrixXd>& y,
                       const Eigen::Ref<const Eigen::MatrixXd>& u, int whiteness_lags) {
  const int p = model.order();
  const Eigen::Index n = y.rows(), q = y.cols(), m = u.cols();
  if (p < 1) throw InputError("ValidateArx: model has no coefficients (order 0)");
  for (int i = 0; i < p; ++i) {
    if (model.alpha[i].rows() != q || model.alpha[i].cols() != q) {
      throw InputError("ValidateArx: alpha_" + std::to_string(i + 1) + " is " +
                       ShapeText(model.alpha[i].rows(), model.alpha[i].cols()) + ", expected " +
                       ShapeText(q, q) + " for y with " + std::to_string(q) + " outputs");
    }
  }
  if (!(model.beta.empty() && m == 0) && static_cast<int>(model.beta.size()) != p) {
    throw InputError("ValidateArx: model has " + std::to_string(model.beta.size()) +
                     " beta matrices, expected " + std::to_string(p));
  }
  for (size_t i = 0; i < model.beta.size(); ++i) {
    if (model.beta[i].rows() != q || model.beta[i].cols() != m) {
      throw InputError("ValidateArx: beta_" + std::to_string(i + 1) + " is " +
                       ShapeText(model.beta[i].rows(), model.beta[i].cols()) + ", expected " +
                       ShapeText(q, m) + " for u with " + std::to_string(m) + " inputs");
    }
  }
  if (u.rows() != n) {
    throw InputError("ValidateArx: y has " + std::to_string(n) + " samples but u has " +
                     std::to_string(u.rows()));
  }
  if (n <= p) {
    throw InputError("ValidateArx: need more than p = " + std::to_string(p) +
                     " samples, got N = " + std::to_string(n));
  }
  CheckLags(whiteness_lags, n - p, "ValidateArx");
  if (!y.allFinite() || !u.allFinite())
    throw InputError("ValidateArx: y or u has a non-finite value");
  const ArxModel full = WithInputs(model, m);

  Validation v;
  v.first_sample = p;
  const Eigen::MatrixXd e = ArxResidual(full, y, u);
  const auto y_fit = y.bottomRows(n - p);
  v.one_step_fit_pct = FitPercent(y_fit, y_fit - e);
  v.one_step_note =
      "one-step: yhat(k) = sum alpha_i y(k-i) + sum beta_i u(k-i) from measured y and u up to k-1 "
      "(ARX residual), k = " +
      std::to_string(p) + " .. " + std::to_string(n - 1);
  v.whiteness = ResidualWhiteness(e, whiteness_lags);

  // Free run with samples as columns, so each y(k) and u(k) is contiguous in the recursion.
  Eigen::MatrixXd ys(q, n);
  ys.leftCols(p) = y.topRows(p).transpose();
  const Eigen::MatrixXd ut = u.transpose();
  const double limit = DivergenceLimit(y);
  for (Eigen::Index k = p; k < n; ++k) {
    ys.col(k).setZero();
    for (int i = 0; i < p; ++i) {
      ys.col(k).noalias() += full.alpha[i] * ys.col(k - 1 - i);
      if (m > 0) ys.col(k).noalias() += full.beta[i] * ut.col(k - 1 - i);
    }
    if (Diverged(ys.col(k), limit)) {
      v.free_run_diverged_at = k;
      break;
    }
  }
  if (v.free_run_diverged_at >= 0) {
    // The recursion stopped there; the samples after it were never computed.
    ys.rightCols(n - v.free_run_diverged_at).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  v.free_run = ys.rightCols(n - p).transpose();
  v.free_run_fit_pct = FreeRunFit(y_fit, v.free_run, v.free_run_diverged_at);
  v.free_run_note = std::string("free-run: ") +
                    (m > 0 ? "ARX recursion driven by u alone"
                           : "free response of the AR recursion (no inputs)") +
                    ", initial condition y(k) = measured y(k) for k = 0 .. " +
                    std::to_string(p - 1) + " (the first p = " + std::to_string(p) +
                    " samples), then the model's own outputs; fit over k = " + std::to_string(p) +
                    " .. " + std::to_string(n - 1);
  return v;
}

Validation ValidateStateSpace(const StateSpace& model, const Eigen::Ref<const Eigen::MatrixXd>& K,
                              const Eigen::Ref<const Eigen::MatrixXd>& y,
                              const Eigen::Ref<const Eigen::MatrixXd>& u, int whiteness_lags) {
  model.Validate("ValidateStateSpace: model");
  if (model.continuous()) {
    throw UsageError("ValidateStateSpace: model is continuous (dt = 0); discretise it first");
  }
  const Eigen::Index nx = model.states(), m = model.inputs(), q = model.outputs();
  const Eigen::Index n = y.rows();
  if (y.cols() != q || u.cols() != m || u.rows() != n) {
    throw InputError("ValidateStateSpace: data (y " + ShapeText(y.rows(), y.cols()) + ", u " +
                     ShapeText(u.rows(), u.cols()) + ") does not fit a model with " +
                     std::to_string(q) + " outputs and " + std::to_string(m) + " inputs");
  }
  const bool observer = K.size() > 0;
  if (observer && (K.rows() != nx || K.cols() != q)) {
    throw InputError("ValidateStateSpace: observer gain K is " + ShapeText(K.rows(), K.cols()) +
                     ", expected " + ShapeText(nx, q) + " (states x outputs) or empty");
  }
  if (n == 0) throw InputError("ValidateStateSpace: no samples (N = 0)");
  CheckLags(whiteness_lags, n, "ValidateStateSpace");
  if (!y.allFinite() || !u.allFinite()) {
    throw InputError("ValidateStateSpace: y or u has a non-finite value");
  }

  // Samples as columns for contiguous per-sample access.
  const Eigen::MatrixXd yt = y.transpose(), ut = u.transpose();
  Validation v;
  v.first_sample = 0;

  // Free run. x(0) from least squares on the first M samples: y(k) - y_forced(k) = C A^k x(0),
  // with y_forced the response to u from x = 0. M = min(N, 10 n) keeps the stacked observability
  // matrix (M q x n) small and A^k well scaled for a stable model, while giving every observable
  // direction many equations.
  const Eigen::Index window = std::min<Eigen::Index>(n, 10 * nx);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nx);
  if (nx > 0 && window > 0) {
    Eigen::MatrixXd obs(window * q, nx);
    Eigen::VectorXd rhs(window * q);
    Eigen::MatrixXd cak = model.C;
    Eigen::VectorXd xf = Eigen::VectorXd::Zero(nx);
    for (Eigen::Index k = 0; k < window; ++k) {
      obs.middleRows(k * q, q) = cak;
      rhs.segment(k * q, q) = yt.col(k) - model.C * xf - model.D * ut.col(k);
      xf = model.A * xf + model.B * ut.col(k);
      cak = cak * model.A;
    }
    // Minimum-norm solution: unobservable directions of x(0) do not affect y and are set to 0.
    x0 = obs.completeOrthogonalDecomposition().solve(rhs);
  }
  Eigen::MatrixXd free_run = Eigen::MatrixXd::Zero(q, n);
  {
    const double limit = DivergenceLimit(y);
    Eigen::VectorXd x = x0, next(nx);
    for (Eigen::Index k = 0; k < n; ++k) {
      free_run.col(k).noalias() = model.C * x;
      free_run.col(k).noalias() += model.D * ut.col(k);
      if (Diverged(free_run.col(k), limit)) {
        v.free_run_diverged_at = k;
        break;
      }
      next.noalias() = model.A * x;
      next.noalias() += model.B * ut.col(k);
      x.swap(next);
    }
  }
  v.free_run = free_run.transpose();
  // The simulation stopped there (free_run keeps zeros, which the one-step fallback below uses).
  if (v.free_run_diverged_at >= 0) {
    v.free_run.bottomRows(n - v.free_run_diverged_at)
        .setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  v.free_run_fit_pct = FreeRunFit(y, v.free_run, v.free_run_diverged_at);
  v.free_run_note =
      "free-run: simulation driven by u alone from x(0) fitted by least squares to the first M = "
      "min(N, 10 n) = " +
      std::to_string(window) + " samples of y (n = " + std::to_string(nx) +
      " states; minimum-norm, |x(0)| = " + std::to_string(x0.norm()) + "); fit over k = 0 .. " +
      std::to_string(n - 1);

  Eigen::MatrixXd one_step = Eigen::MatrixXd::Zero(q, n);
  if (observer) {
    const double limit = DivergenceLimit(y);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(nx), next(nx), innov(q);
    for (Eigen::Index k = 0; k < n; ++k) {
      one_step.col(k).noalias() = model.C * x;
      one_step.col(k).noalias() += model.D * ut.col(k);
      if (Diverged(one_step.col(k), limit)) {
        v.one_step_diverged_at = k;
        break;
      }
      innov = yt.col(k) - one_step.col(k);
      next.noalias() = model.A * x;
      next.noalias() += model.B * ut.col(k);
      next.noalias() += K * innov;
      x.swap(next);
    }
    v.one_step_note =
        "one-step: observer xhat(k+1) = A xhat + B u + K (y - C xhat - D u) from xhat(0) = 0, "
        "yhat(k) = C xhat(k) + D u(k) from y up to k-1; fit over k = 0 .. " +
        std::to_string(n - 1);
  } else {
    one_step = free_run;
    v.one_step_note =
        "one-step: no observer gain (K empty), so the one-step prediction is the free run (x(0) by "
        "least squares, see free-run); fit over k = 0 .. " +
        std::to_string(n - 1);
  }
  if (!observer) v.one_step_diverged_at = v.free_run_diverged_at;
  v.one_step_fit_pct = FreeRunFit(y, one_step.transpose(), v.one_step_diverged_at);
  v.whiteness = ResidualWhiteness(y - one_step.transpose(), whiteness_lags);
  return v;
}

}  // namespace vibiso
