#include "vibiso/ident/okid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

struct EraCore {
  EraResult result;
  Eigen::MatrixXd b_all;  // first columns of S_n^1/2 V_n^T: [B] or [B, K]
};

// ERA on markov[1 .. alpha + beta] (markov[0] is D, copied). `max_order` bounds the automatic
// rule (0 = none). `who` and the option names prefix messages.
EraCore EraImpl(const std::vector<Eigen::MatrixXd>& markov, int alpha, int beta, int order,
                double sv_floor, int max_order, double dt, const std::string& who) {
  const Eigen::Index q = markov[0].rows(), m = markov[0].cols();
  const Eigen::Index rows = alpha * q, cols = beta * m;
  Eigen::MatrixXd h0(rows, cols), h1(rows, cols);
  for (int i = 0; i < alpha; ++i) {
    for (int j = 0; j < beta; ++j) {
      h0.block(i * q, j * m, q, m) = markov[i + j + 1];
      h1.block(i * q, j * m, q, m) = markov[i + j + 2];
    }
  }
  Eigen::BDCSVD<Eigen::MatrixXd> svd(h0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  EraCore core;
  core.result.singular_values = sigma;
  const Eigen::Index n_sigma = sigma.size();
  if (!(sigma(0) > 0.0)) {
    throw NumericalError(who +
                         ": the Hankel matrix of Markov parameters is zero: no response "
                         "from the inputs to the outputs");
  }
  const double floor = sv_floor * sigma(0);
  Eigen::Index signal = 0;  // singular values above the floor
  while (signal < n_sigma && sigma(signal) > floor) ++signal;
  int n = order;
  if (n == 0) {
    Eigen::Index limit = std::min<Eigen::Index>(signal, std::max<Eigen::Index>(1, n_sigma - 1));
    if (max_order > 0) limit = std::min<Eigen::Index>(limit, max_order);
    n = LargestGapOrder(sigma, floor, limit, max_order > 0, &core.result.order_rule);
  } else {
    if (n > std::min(rows, cols)) {
      throw UsageError(who + ": order " + std::to_string(n) + " exceeds the Hankel matrix size " +
                       std::to_string(rows) + " x " + std::to_string(cols) + " (block rows x " +
                       std::to_string(q) + " outputs, block columns x " + std::to_string(m) +
                       " columns); raise the Hankel block counts or lower the order");
    }
    if (n > signal) {
      throw NumericalError(who + ": order " + std::to_string(n) + " exceeds the numerical rank " +
                           std::to_string(signal) +
                           " of the Hankel matrix (singular values above sv_floor " +
                           ShortNumber(sv_floor) + " x sigma_1); lower the order");
    }
    core.result.order_rule = "given";
  }
  core.result.order = n;

  const Eigen::ArrayXd root = sigma.head(n).array().sqrt();
  const Eigen::MatrixXd un = svd.matrixU().leftCols(n), vn = svd.matrixV().leftCols(n);
  // Observability factor U_n S^1/2 and controllability factor S^1/2 V_n^T of H(0).
  const Eigen::MatrixXd obs = un * root.matrix().asDiagonal();
  const Eigen::MatrixXd ctr = root.matrix().asDiagonal() * vn.transpose();
  StateSpace& sys = core.result.model;
  sys.A = root.inverse().matrix().asDiagonal() * (un.transpose() * h1 * vn) *
          root.inverse().matrix().asDiagonal();
  core.b_all = ctr.leftCols(m);
  sys.B = core.b_all;
  sys.C = obs.topRows(q);
  sys.D = markov[0];
  sys.dt = dt;
  return core;
}

void CheckMarkov(const std::vector<Eigen::MatrixXd>& markov, int alpha, int beta,
                 const std::string& who) {
  if (alpha < 1 || beta < 1) {
    throw UsageError(who + ": Hankel block rows and columns must be >= 1, got " +
                     std::to_string(alpha) + " and " + std::to_string(beta));
  }
  const std::size_t need = static_cast<std::size_t>(alpha) + beta + 1;
  if (markov.size() < need) {
    throw UsageError(who + ": " + std::to_string(alpha) + " x " + std::to_string(beta) +
                     " block Hankel matrices need Markov parameters 0 .. " +
                     std::to_string(need - 1) + ", got " + std::to_string(markov.size()));
  }
  if (markov[0].rows() < 1 || markov[0].cols() < 1) {
    throw UsageError(who + ": Markov parameters must be at least 1 x 1, got " +
                     ShapeText(markov[0]));
  }
  for (std::size_t k = 0; k < need; ++k) {
    if (markov[k].rows() != markov[0].rows() || markov[k].cols() != markov[0].cols()) {
      throw UsageError(who + ": Markov parameter " + std::to_string(k) + " is " +
                       ShapeText(markov[k]) + ", parameter 0 is " + ShapeText(markov[0]));
    }
    if (!markov[k].allFinite()) {
      throw UsageError(who + ": Markov parameter " + std::to_string(k) + " is not finite");
    }
  }
}

}  // namespace

int LargestGapOrder(const Eigen::VectorXd& sigma, double floor, Eigen::Index limit, bool bounded,
                    std::string* rule_text) {
  // Gaps to a successor below the floor count as reaching the floor: an exactly rank-deficient
  // Hankel matrix (noise-free data) gives a finite, dominant gap at its rank.
  const Eigen::Index n_sigma = sigma.size();
  double best_gap = -1.0;
  bool floored = false;
  int n = 1;
  for (Eigen::Index i = 0; i < limit; ++i) {
    const bool below = !(i + 1 < n_sigma && sigma(i + 1) > floor);
    const double gap = std::log10(sigma(i) / (below ? floor : sigma(i + 1)));
    if (gap > best_gap) {
      best_gap = gap;
      floored = below;
      n = static_cast<int>(i + 1);
    }
  }
  std::ostringstream rule;
  rule.precision(3);
  rule << "largest gap log10(sigma_" << n << " / sigma_" << n + 1 << ") = " << best_gap
       << (floored ? " (sigma_" + std::to_string(n + 1) + " at or below the floor: gap to it)"
                   : std::string())
       << " among sigma_1..sigma_" << limit << " (above sv_floor " << floor / sigma(0)
       << " x sigma_1" << (bounded ? ", at most --plant-order" : "") << ")";
  *rule_text = rule.str();
  return n;
}

EraResult Era(const std::vector<Eigen::MatrixXd>& markov, int block_rows, int block_cols, int order,
              double sv_floor, double dt) {
  const std::string who = "Era";
  if (markov.empty()) throw UsageError("Era: no Markov parameters");
  CheckMarkov(markov, block_rows, block_cols, who);
  if (order < 0)
    throw UsageError("Era: order must be >= 0 (0 = automatic), got " + ShortNumber(order));
  if (!(sv_floor > 0.0 && sv_floor < 1.0)) {
    throw UsageError("Era: sv_floor must be in (0, 1), got " + ShortNumber(sv_floor));
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw UsageError("Era: sample time dt must be > 0 s and finite, got " + ShortNumber(dt));
  }
  return EraImpl(markov, block_rows, block_cols, order, sv_floor, 0, dt, who).result;
}

OkidResult IdentifyOkid(const Eigen::Ref<const Eigen::MatrixXd>& y,
                        const Eigen::Ref<const Eigen::MatrixXd>& u, double dt,
                        const OkidOptions& options) {
  const std::string who = "IdentifyOkid";
  const Eigen::Index n_samples = y.rows(), q = y.cols(), m = u.cols();
  if (q == 0) throw InputError(who + ": no output channels (y has 0 columns)");
  if (m == 0) {
    throw InputError(who +
                     ": OKID needs input channels: u has 0 columns (for an output-only "
                     "record use the AR fit, FitArx with no inputs)");
  }
  if (u.rows() != n_samples) {
    throw InputError(who + ": y has " + std::to_string(n_samples) + " samples but u has " +
                     std::to_string(u.rows()));
  }
  // Options.
  const auto usage = [&](const std::string& field, const std::string& expected, double got) {
    throw UsageError(who + ": option " + field + " must be " + expected + ", got " +
                     ShortNumber(got));
  };
  if (options.observer_order < 0)
    usage("observer_order", ">= 1 (0 = automatic)", options.observer_order);
  if (options.plant_order_bound < 0) usage("plant_order_bound", ">= 0", options.plant_order_bound);
  if (options.order < 0) usage("order", ">= 1 (0 = automatic)", options.order);
  if (options.hankel_rows < 0) usage("hankel_rows", ">= 1 (0 = automatic)", options.hankel_rows);
  if (options.hankel_cols < 0) usage("hankel_cols", ">= 1 (0 = automatic)", options.hankel_cols);
  if (!(options.sv_floor > 0.0 && options.sv_floor < 1.0))
    usage("sv_floor", "in (0, 1)", options.sv_floor);
  if (!(options.min_rcond >= 0.0 && options.min_rcond < 1.0))
    usage("min_rcond", "in [0, 1)", options.min_rcond);
  if (!(dt > 0.0) || !std::isfinite(dt)) usage("dt (sample time, s)", "> 0 and finite", dt);
  const bool needs_bound =
      options.observer_order == 0 || options.hankel_rows == 0 || options.hankel_cols == 0;
  if (needs_bound && options.plant_order_bound < 1) {
    throw UsageError(who +
                     ": option plant_order_bound must be >= 1 when observer_order, "
                     "hankel_rows or hankel_cols is automatic (0), got " +
                     std::to_string(options.plant_order_bound));
  }
  const long long bound = options.plant_order_bound;
  const int p = options.observer_order > 0 ? options.observer_order
                                           : static_cast<int>((4 * bound + q - 1) / q);
  const int hankel_default = std::max<int>(p, static_cast<int>((2 * bound + q - 1) / q)) + 1;
  const int alpha = options.hankel_rows > 0 ? options.hankel_rows : hankel_default;
  const int beta = options.hankel_cols > 0 ? options.hankel_cols : hankel_default;
  if (options.order > 0 && (options.order > alpha * q || options.order > beta * (m + q))) {
    throw UsageError(who + ": option order " + std::to_string(options.order) +
                     " is larger than the Hankel matrix supports: needs hankel_rows x q = " +
                     std::to_string(alpha) + " x " + std::to_string(q) +
                     " and hankel_cols x (m + q) = " + std::to_string(beta) + " x " +
                     std::to_string(m + q) +
                     " both >= order; raise hankel_rows/hankel_cols or lower order");
  }

  // Step 1: observer Markov parameters by lagged least squares.
  std::vector<LagTerm> terms;
  if (options.estimate_feedthrough) terms.push_back({LagTerm::Source::kInput, 0});
  for (int i = 1; i <= p; ++i) {
    terms.push_back({LagTerm::Source::kInput, i});
    terms.push_back({LagTerm::Source::kOutput, i});
  }
  const Eigen::Index r = LaggedRegressorColumns(terms, q, m);
  if (n_samples - p < r) {
    throw InputError(who + ": too few samples for observer order " + std::to_string(p) +
                     ": need N - p >= " + std::to_string(r) + " regressors (" +
                     (options.estimate_feedthrough ? "m + " : "") +
                     "p (m + q) with m = " + std::to_string(m) + ", q = " + std::to_string(q) +
                     "), i.e. N >= " + std::to_string(r + p) +
                     ", got N = " + std::to_string(n_samples));
  }
  LaggedLsqOptions lsq;
  lsq.solver = options.solver;
  lsq.min_rcond = options.min_rcond;
  lsq.caller = who;
  lsq.model = "observer order " + std::to_string(p) + " (option observer_order)";
  const LaggedLsqFit solved = SolveLaggedLsq(y, u, terms, lsq);

  OkidResult result;
  result.observer_order = p;
  result.hankel_rows = alpha;
  result.hankel_cols = beta;
  result.condition = solved.condition;
  result.equations = solved.equations;
  result.solver_used = solved.solver_used;
  const Eigen::MatrixXd e = LaggedResidual(y, u, terms, solved.theta);
  result.residual_rms =
      (e.colwise().squaredNorm() / static_cast<double>(e.rows())).cwiseSqrt().transpose();
  const Eigen::Index d_rows = options.estimate_feedthrough ? m : 0;
  result.feedthrough = options.estimate_feedthrough
                           ? Eigen::MatrixXd(solved.theta.topRows(m).transpose())
                           : Eigen::MatrixXd::Zero(q, m);
  for (int i = 0; i < p; ++i) {
    result.observer_markov.push_back(
        solved.theta.middleRows(d_rows + i * (m + q), m + q).transpose());
  }

  // Step 2: system and observer-gain Markov parameters (impulse responses of the regression).
  const int last = alpha + beta;
  result.markov.assign(last + 1, Eigen::MatrixXd());
  result.gain_markov.assign(last, Eigen::MatrixXd());
  result.markov[0] = result.feedthrough;
  for (int k = 1; k <= last; ++k) {
    Eigen::MatrixXd yk = k <= p ? Eigen::MatrixXd(result.observer_markov[k - 1].leftCols(m))
                                : Eigen::MatrixXd::Zero(q, m);
    Eigen::MatrixXd gk = k <= p ? Eigen::MatrixXd(result.observer_markov[k - 1].rightCols(q))
                                : Eigen::MatrixXd::Zero(q, q);
    for (int i = 1; i <= std::min(k, p); ++i) {
      const auto g = result.observer_markov[i - 1].rightCols(q);
      yk.noalias() += g * result.markov[k - i];
      if (i < k) gk.noalias() += g * result.gain_markov[k - i - 1];
    }
    result.markov[k] = yk;
    result.gain_markov[k - 1] = gk;
  }

  // Step 3: ERA on [Y_k, Y^K_k].
  std::vector<Eigen::MatrixXd> combined(last + 1);
  combined[0] = Eigen::MatrixXd::Zero(q, m + q);
  combined[0].leftCols(m) = result.feedthrough;
  for (int k = 1; k <= last; ++k) {
    combined[k].resize(q, m + q);
    combined[k] << result.markov[k], result.gain_markov[k - 1];
  }
  EraCore core = EraImpl(combined, alpha, beta, options.order, options.sv_floor,
                         options.plant_order_bound, dt, who);
  result.model = core.result.model;
  result.observer_gain = core.b_all.rightCols(q);
  result.model.B = core.b_all.leftCols(m);
  result.model.D = result.feedthrough;
  result.singular_values = core.result.singular_values;
  result.order = core.result.order;
  result.order_rule = core.result.order_rule;
  result.observer_spectral_radius =
      (result.model.A - result.observer_gain * result.model.C).eigenvalues().cwiseAbs().maxCoeff();
  return result;
}

}  // namespace vibiso
