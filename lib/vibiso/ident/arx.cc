#include "vibiso/ident/arx.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

void CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& x, const std::string& caller,
                 const char* what, const char* prefix) {
  if (const auto e = FirstNonFinite(x)) {
    throw InputError(caller + ": " + what + " channel " + prefix + std::to_string(e->col + 1) +
                     " sample " + std::to_string(e->row) + " is not finite");
  }
}

// The regressor's column groups: where each term starts in phi(k) and how wide it is.
struct Layout {
  std::vector<Eigen::Index> offset, width;
  Eigen::Index columns = 0;
  int first = 0;  // largest lag: first predicted sample
};

Layout MakeLayout(const std::vector<LagTerm>& terms, Eigen::Index q, Eigen::Index m) {
  Layout layout;
  for (const LagTerm& t : terms) {
    assert(t.lag >= 0 && (t.lag >= 1 || t.source == LagTerm::Source::kInput));
    layout.offset.push_back(layout.columns);
    layout.width.push_back(t.source == LagTerm::Source::kOutput ? q : m);
    layout.columns += layout.width.back();
    layout.first = std::max(layout.first, t.lag);
  }
  return layout;
}

// Regressor column j -> channel name, for messages ("y2(k-3)" / "u1(k)").
std::string ColumnName(Eigen::Index j, const std::vector<LagTerm>& terms, const Layout& layout) {
  std::size_t t = 0;
  while (t + 1 < terms.size() && layout.offset[t + 1] <= j) ++t;
  const bool out = terms[t].source == LagTerm::Source::kOutput;
  const std::string lag = terms[t].lag == 0 ? "(k)" : "(k-" + std::to_string(terms[t].lag) + ")";
  return std::string(out ? "y" : "u") + std::to_string(j - layout.offset[t] + 1) + lag;
}

// An all-zero regressor column is the commonest cause of a singular fit (a dead actuator or
// sensor channel); name the channel instead of reporting a bare condition number.
void CheckExcitation(const Eigen::VectorXd& column_sq_norms, const std::vector<LagTerm>& terms,
                     const Layout& layout, const std::string& caller) {
  const double largest = column_sq_norms.maxCoeff();
  for (Eigen::Index j = 0; j < column_sq_norms.size(); ++j) {
    if (!(column_sq_norms(j) > 1e-30 * largest)) {
      const std::string channel = ColumnName(j, terms, layout);
      throw NumericalError(caller + ": singular regressor: no excitation on " +
                           (channel[0] == 'u' ? "input " : "output ") +
                           channel.substr(0, channel.find('(')) + "? (regressor column " + channel +
                           " is zero over the fit window)");
    }
  }
}

// Fills rows [k0, k0 + rows) of the regressor (k = time index of the predicted sample) into
// `block`, column group by column group: each term is one contiguous copy of a slice of y or u.
void FillRegressor(const Eigen::Ref<const Eigen::MatrixXd>& y,
                   const Eigen::Ref<const Eigen::MatrixXd>& u, const std::vector<LagTerm>& terms,
                   const Layout& layout, Eigen::Index k0, Eigen::Index rows,
                   Eigen::MatrixXd* block) {
  for (std::size_t t = 0; t < terms.size(); ++t) {
    if (layout.width[t] == 0) continue;  // inputs of an AR model: u may be 0 x 0
    const auto& source = terms[t].source == LagTerm::Source::kOutput ? y : u;
    block->block(0, layout.offset[t], rows, layout.width[t]) =
        source.middleRows(k0 - terms[t].lag, rows);
  }
}

// The lags of arx(na, nb, nk): outputs 1 .. na, inputs nk .. nk + nb - 1.
struct ArxLags {
  int na = 0, nb = 0, nk = 1;
  int order() const { return std::max(na, nk + nb - 1); }
};

std::vector<LagTerm> ArxTerms(const ArxLags& l) {
  std::vector<LagTerm> terms;
  for (int i = 1; i <= l.na; ++i) terms.push_back({LagTerm::Source::kOutput, i});
  for (int i = l.nk; i < l.nk + l.nb; ++i) terms.push_back({LagTerm::Source::kInput, i});
  return terms;
}

ArxModel Unpack(const Eigen::MatrixXd& theta, const ArxLags& l, Eigen::Index q, Eigen::Index m,
                double dt) {
  ArxModel model;
  model.dt = dt;
  const int p = l.order();
  for (int i = 0; i < p; ++i) {
    model.alpha.push_back(i < l.na ? Eigen::MatrixXd(theta.middleRows(i * q, q).transpose())
                                   : Eigen::MatrixXd::Zero(q, q));
  }
  for (int i = 1; i <= p; ++i) {
    const bool estimated = i >= l.nk && i < l.nk + l.nb;
    model.beta.push_back(
        estimated ? Eigen::MatrixXd(theta.middleRows(l.na * q + (i - l.nk) * m, m).transpose())
                  : Eigen::MatrixXd::Zero(q, m));
  }
  return model;
}

void CheckLsqOptions(const LaggedLsqOptions& options) {
  if (options.block_rows < 1) {
    throw UsageError(options.caller + ": block_rows must be >= 1, got " +
                     std::to_string(options.block_rows));
  }
  if (!(options.min_rcond >= 0.0 && options.min_rcond < 1.0)) {
    throw UsageError(options.caller + ": min_rcond must be in [0, 1), got " +
                     ShortNumber(options.min_rcond));
  }
}

// Rows of u, accepting 0 x 0 for "no inputs".
bool InputRowsMatch(const Eigen::Ref<const Eigen::MatrixXd>& u, Eigen::Index n) {
  return u.rows() == n || (u.cols() == 0 && u.rows() == 0);
}

}  // namespace

int DefaultArxOrder(const ArxOptions& options, Eigen::Index outputs) {
  if (options.plant_order_bound < 1) {
    throw UsageError(
        "ARX order: order = 0 needs plant_order_bound >= 1 (upper bound on the plant's "
        "state dimension), got " +
        std::to_string(options.plant_order_bound));
  }
  if (options.disturbance_frequency_bound < 0) {
    throw UsageError("ARX order: disturbance_frequency_bound must be >= 0, got " +
                     std::to_string(options.disturbance_frequency_bound));
  }
  assert(outputs >= 1);
  const long long need =
      options.plant_order_bound + 2LL * options.disturbance_frequency_bound + 1;  // eq. (10)
  return static_cast<int>((need + outputs - 1) / outputs);
}

ArxFit FitArx(const Eigen::Ref<const Eigen::MatrixXd>& y,
              const Eigen::Ref<const Eigen::MatrixXd>& u, double dt, const ArxOptions& options) {
  const Eigen::Index n_samples = y.rows(), q = y.cols(), m = u.cols();
  if (q == 0) throw InputError("FitArx: no output channels (y has 0 columns)");
  if (!InputRowsMatch(u, n_samples)) {
    throw InputError("FitArx: y has " + std::to_string(n_samples) + " samples but u has " +
                     std::to_string(u.rows()));
  }
  if (options.order < 0) {
    throw UsageError("ARX order must be >= 1 (or 0 = from eq. 10), got " +
                     std::to_string(options.order));
  }
  LaggedLsqOptions lsq;
  lsq.solver = options.solver;
  lsq.min_rcond = options.min_rcond;
  lsq.block_rows = options.block_rows;
  lsq.caller = "FitArx";
  CheckLsqOptions(lsq);
  if (!(dt >= 0.0) || !std::isfinite(dt)) {
    throw UsageError("FitArx: sample time dt must be >= 0 s and finite, got " + ShortNumber(dt));
  }
  if (options.input_order < 0 || options.input_delay < 1) {
    throw UsageError(
        "FitArx: input order (nb) must be >= 1 or 0 = the ARX order, and the input "
        "delay (nk) >= 1; got nb = " +
        std::to_string(options.input_order) + ", nk = " + std::to_string(options.input_delay));
  }
  ArxLags lags;
  lags.na = options.order > 0 ? options.order : DefaultArxOrder(options, q);
  lags.nb = m == 0 ? 0 : (options.input_order > 0 ? options.input_order : lags.na);
  lags.nk = m == 0 ? 1 : options.input_delay;
  const bool plain = lags.nb == (m == 0 ? 0 : lags.na) && lags.nk == 1;
  const int p = lags.order();
  const Eigen::Index r =
      static_cast<Eigen::Index>(lags.na) * q + static_cast<Eigen::Index>(lags.nb) * m;
  const Eigen::Index equations = n_samples - p;
  if (equations < r) {
    const std::string count = plain ? "p (q + m) = " + std::to_string(p) + " x (" +
                                          std::to_string(q) + " + " + std::to_string(m) + ")"
                                    : "na q + nb m = " + std::to_string(lags.na) + " x " +
                                          std::to_string(q) + " + " + std::to_string(lags.nb) +
                                          " x " + std::to_string(m);
    throw InputError("FitArx: too few samples for ARX order " + std::to_string(p) +
                     ": need N - p >= " + std::to_string(r) + " regressors (" + count +
                     (m == 0 ? ", AR model" : "") + "), i.e. N >= " + std::to_string(r + p) +
                     ", got N = " + std::to_string(n_samples));
  }
  lsq.model =
      (m == 0 ? "AR order " : "ARX order ") + std::to_string(lags.na) +
      (plain ? ""
             : " (nb = " + std::to_string(lags.nb) + ", nk = " + std::to_string(lags.nk) + ")");
  const std::vector<LagTerm> terms = ArxTerms(lags);
  const LaggedLsqFit solved = SolveLaggedLsq(y, u, terms, lsq);

  ArxFit fit;
  fit.equations = solved.equations;
  fit.condition = solved.condition;
  fit.solver_used = solved.solver_used;
  fit.model = Unpack(solved.theta, lags, q, m, dt);
  const Eigen::MatrixXd e = ArxResidual(fit.model, y, u);
  fit.residual_rms =
      (e.colwise().squaredNorm() / static_cast<double>(equations)).cwiseSqrt().transpose();
  return fit;
}

Eigen::MatrixXd ArxResidual(const ArxModel& model, const Eigen::Ref<const Eigen::MatrixXd>& y,
                            const Eigen::Ref<const Eigen::MatrixXd>& u) {
  const int p = model.order();
  const Eigen::Index m = model.inputs();
  if (p < 1 || y.cols() != model.outputs() || u.cols() != m || !InputRowsMatch(u, y.rows()) ||
      y.rows() < p) {
    throw InputError("ArxResidual: data (y " + ShapeText(y) + ", u " + ShapeText(u) +
                     ") does not fit an ARX model of order " + std::to_string(p) + " with " +
                     std::to_string(model.outputs()) + " outputs and " + std::to_string(m) +
                     " inputs");
  }
  const Eigen::Index rows = y.rows() - p;
  Eigen::MatrixXd e = y.middleRows(p, rows);
  for (int i = 0; i < p; ++i) {
    e.noalias() -= y.middleRows(p - 1 - i, rows) * model.alpha[i].transpose();
    if (m > 0) e.noalias() -= u.middleRows(p - 1 - i, rows) * model.beta[i].transpose();
  }
  return e;
}

Eigen::MatrixXd SimulateArx(const ArxModel& model, const Eigen::Ref<const Eigen::MatrixXd>& u) {
  const int p = model.order();
  if (p < 1 || u.cols() != model.inputs()) {
    throw InputError("SimulateArx: u has " + std::to_string(u.cols()) +
                     " columns, model of order " + std::to_string(p) + " has " +
                     std::to_string(model.inputs()) + " inputs");
  }
  const Eigen::Index n = u.rows(), q = model.outputs();
  // Samples as columns so each y(k) and u(k) is contiguous in the per-sample loop.
  const Eigen::MatrixXd ut = u.transpose();
  Eigen::MatrixXd yt = Eigen::MatrixXd::Zero(q, n);
  if (model.inputs() == 0) return yt.transpose();  // AR model from rest stays at rest
  for (Eigen::Index k = 0; k < n; ++k) {
    for (int i = 0; i < p && i < k; ++i) {
      yt.col(k).noalias() += model.alpha[i] * yt.col(k - 1 - i);
      yt.col(k).noalias() += model.beta[i] * ut.col(k - 1 - i);
    }
  }
  return yt.transpose();
}

Eigen::Index LaggedRegressorColumns(const std::vector<LagTerm>& terms, Eigen::Index q,
                                    Eigen::Index m) {
  return MakeLayout(terms, q, m).columns;
}

LaggedLsqFit SolveLaggedLsq(const Eigen::Ref<const Eigen::MatrixXd>& y,
                            const Eigen::Ref<const Eigen::MatrixXd>& u,
                            const std::vector<LagTerm>& terms, const LaggedLsqOptions& options) {
  const Eigen::Index n_samples = y.rows(), q = y.cols(), m = u.cols();
  const Layout layout = MakeLayout(terms, q, m);
  const Eigen::Index r = layout.columns;
  const int first = layout.first;
  const Eigen::Index equations = n_samples - first;
  assert(q >= 1 && r >= 1 && first >= 1 && equations >= r);
  assert(m == 0 || u.rows() == n_samples);
  const std::string& who = options.caller;
  CheckLsqOptions(options);
  CheckFinite(y, who, "output", "y");
  CheckFinite(u, who, "input", "u");

  LaggedLsqFit fit;
  fit.theta.resize(r, q);
  fit.equations = equations;
  bool use_qr = options.solver == ArxSolver::kQr;
  if (!use_qr) {
    // Gram G = Phi^T Phi and cross product Phi^T Y, streamed over blocks of regressor rows built
    // in one reused buffer: memory is O(r^2 + block r), independent of N, and the work is in
    // level-3 products (rankUpdate = syrk on the lower triangle only).
    const Eigen::Index block_rows = std::min<Eigen::Index>(options.block_rows, equations);
    Eigen::MatrixXd block(block_rows, r);
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(r, r);
    Eigen::MatrixXd cross = Eigen::MatrixXd::Zero(r, q);
    for (Eigen::Index k0 = first; k0 < n_samples; k0 += block_rows) {
      const Eigen::Index rows = std::min(block_rows, n_samples - k0);
      FillRegressor(y, u, terms, layout, k0, rows, &block);
      const auto b = block.topRows(rows);
      gram.selfadjointView<Eigen::Lower>().rankUpdate(b.transpose());
      cross.noalias() += b.transpose() * y.middleRows(k0, rows);
    }
    const Eigen::VectorXd diag = gram.diagonal();
    CheckExcitation(diag, terms, layout, who);
    // Equilibrate (unit diagonal) so the condition estimate ignores channel units and scaling.
    const Eigen::VectorXd scale = diag.cwiseSqrt().cwiseInverse();
    gram.triangularView<Eigen::StrictlyUpper>() = gram.transpose();
    const Eigen::MatrixXd scaled = scale.asDiagonal() * gram * scale.asDiagonal();
    Eigen::LLT<Eigen::MatrixXd> llt(scaled);
    const double rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    const bool singular = !(rcond >= options.min_rcond) || rcond == 0.0;
    if (singular && options.solver == ArxSolver::kAuto) {
      use_qr = true;
    } else if (singular) {
      throw NumericalError(who + ": singular regressor for " + options.model +
                           " (reciprocal condition of the Gram matrix " + ShortNumber(rcond) +
                           " < " + ShortNumber(options.min_rcond) +
                           "): inputs not persistently exciting or order higher than the data "
                           "support; lower the order or use the QR solver");
    } else {
      fit.theta = scale.asDiagonal() * llt.solve(scale.asDiagonal() * cross);
      fit.condition = std::sqrt(1.0 / rcond);
      fit.solver_used = ArxSolver::kCholesky;
    }
  }
  if (use_qr) {
    Eigen::MatrixXd phi(equations, r);
    FillRegressor(y, u, terms, layout, first, equations, &phi);
    CheckExcitation(phi.colwise().squaredNorm().transpose(), terms, layout, who);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(phi);
    if (qr.rank() < r) {
      throw NumericalError(who + ": singular regressor for " + options.model + " (numerical rank " +
                           std::to_string(qr.rank()) + " of " + std::to_string(r) +
                           " regressors): lower the order or add excitation");
    }
    fit.theta = qr.solve(y.middleRows(first, equations));
    const auto& R = qr.matrixR();
    fit.condition = std::abs(R(0, 0)) / std::abs(R(r - 1, r - 1));
    fit.solver_used = ArxSolver::kQr;
  }
  return fit;
}

Eigen::MatrixXd LaggedResidual(const Eigen::Ref<const Eigen::MatrixXd>& y,
                               const Eigen::Ref<const Eigen::MatrixXd>& u,
                               const std::vector<LagTerm>& terms,
                               const Eigen::Ref<const Eigen::MatrixXd>& theta) {
  const Layout layout = MakeLayout(terms, y.cols(), u.cols());
  assert(theta.rows() == layout.columns && theta.cols() == y.cols());
  const Eigen::Index rows = y.rows() - layout.first;
  assert(rows >= 0);
  Eigen::MatrixXd e = y.middleRows(layout.first, rows);
  for (std::size_t t = 0; t < terms.size(); ++t) {
    if (layout.width[t] == 0) continue;
    const auto& source = terms[t].source == LagTerm::Source::kOutput ? y : u;
    e.noalias() -= source.middleRows(layout.first - terms[t].lag, rows) *
                   theta.middleRows(layout.offset[t], layout.width[t]);
  }
  return e;
}

Eigen::MatrixXcd ArxFrequencyResponse(const ArxModel& model, double f_hz) {
  const Eigen::Index q = model.outputs(), m = model.inputs();
  if (m < 1 || model.order() < 1) {
    throw InputError("ArxFrequencyResponse: the ARX model has no inputs (or no terms)");
  }
  if (!(model.dt > 0)) throw InputError("ArxFrequencyResponse: the ARX model's dt is not set");
  const std::complex<double> zinv = std::polar(1.0, -2.0 * M_PI * f_hz * model.dt);
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Identity(q, q);
  Eigen::MatrixXcd b = Eigen::MatrixXcd::Zero(q, m);
  std::complex<double> zk = 1.0;
  for (int i = 0; i < model.order(); ++i) {
    zk *= zinv;
    a -= zk * model.alpha[static_cast<size_t>(i)].cast<std::complex<double>>();
    b += zk * model.beta[static_cast<size_t>(i)].cast<std::complex<double>>();
  }
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(a);
  const double rcond = lu.rcond();
  if (!(rcond > 1e-13)) {
    throw NumericalError("ArxFrequencyResponse: I - sum alpha_i z^-i is singular at " +
                         std::to_string(f_hz) + " Hz (reciprocal condition " +
                         std::to_string(rcond) + "): a pole on the unit circle");
  }
  return lu.solve(b);
}

}  // namespace vibiso
