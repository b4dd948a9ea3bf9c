#include "vibiso/ident/tone_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kPi = 3.141592653589793238462643383280;
// Samples per block: the trigonometric recurrence restarts from exact cos/sin at each block's
// first sample (so its rounding drift stays ~ kBlock eps), and each block is one rank update
// (syrk) of the Gram matrix.
constexpr Eigen::Index kBlock = 1024;
// Residual-sidelobe grid spacing, in bins (fs / N): fine enough that some grid point lies
// within 1/8 bin of every sidelobe peak (|sinc| there is >= 0.92 of the peak).
constexpr double kCheckStepBins = 0.25;

// 2 pi (nu tau mod 1), in [-pi, pi], to ~1 ulp of pi for any |nu tau| < 2^52: nu tau is formed
// exactly as p + e (e = fma(nu, tau, -p)) and reduced by its nearest integer before scaling.
// Plain 2 pi nu tau would carry an error of eps |2 pi nu tau| (1e-10 rad at tau = 5e5), which
// changes chaotically with nu and makes the cost noisy at the 1e-13 level Levenberg-Marquardt
// resolves near the optimum of a 1e6-sample record.
double TwoPiFrac(double nu, double tau) {
  const double p = nu * tau;
  const double e = std::fma(nu, tau, -p);
  return kTwoPi * ((p - std::nearbyint(p)) + e);
}

// cos and sin of 2 pi nu_t (k - k_mid) for k = k0 .. k0 + rows - 1 (rows x T each; nu_t = f_t /
// fs, cycles per sample). Exact at k0, then the rotation by 2 pi nu_t per sample: about 6 flops
// per entry instead of a sin/cos pair, with an error of a few ulps times the block length.
void FillTrig(const std::vector<double>& nu, double k_mid, Eigen::Index k0, Eigen::Index rows,
              Eigen::MatrixXd* c, Eigen::MatrixXd* s) {
  for (size_t t = 0; t < nu.size(); ++t) {
    const double theta = TwoPiFrac(nu[t], static_cast<double>(k0) - k_mid);
    double ct = std::cos(theta), st = std::sin(theta);
    const double step = TwoPiFrac(nu[t], 1.0);
    const double cw = std::cos(step), sw = std::sin(step);
    for (Eigen::Index j = 0; j < rows; ++j) {
      (*c)(j, t) = ct;
      (*s)(j, t) = st;
      const double next = ct * cw - st * sw;
      st = st * cw + ct * sw;
      ct = next;
    }
  }
}

// One channel's parameters, in the local column order of its Jacobian:
//   [f_1 .. f_T, a_1, b_1, .., a_T, b_T, (bias)].
struct ChannelParams {
  std::vector<double> nu;  // T: f_t / fs, cycles per sample
  std::vector<double> ab;  // 2 T: a_t, b_t (about the middle sample)
  double bias = 0.0;
};

int LocalColumns(int tones, bool bias) { return 3 * tones + (bias ? 1 : 0); }

// Accumulates, for one channel x (N samples), r^T r into *ssr (r = model - x) and, unless gram is
// null, the Gram matrix of [J | r] (J the N x n Jacobian of the model in the local order) into
// *gram ((n + 1) x (n + 1)). *ssr is computed by the same arithmetic with or without the Gram,
// so the cost Ceres sees at a trial point and at the same point with Jacobians agree to the last
// bit; the Gram's own r^T r (a differently ordered sum) differs by ~1e-13 relative for N = 1e6,
// which Levenberg-Marquardt would read as a cost change and reject its steps near the optimum.
void Accumulate(const double* x, Eigen::Index n_samples, double fs, const ChannelParams& p,
                bool bias, Eigen::MatrixXd* gram, double* ssr) {
  const int tones = static_cast<int>(p.nu.size());
  const int n = LocalColumns(tones, bias);
  const double k_mid = 0.5 * static_cast<double>(n_samples - 1);
  const Eigen::Index block = std::min(kBlock, n_samples);
  Eigen::MatrixXd c(block, tones), s(block, tones);
  Eigen::MatrixXd rows_buf;
  if (gram != nullptr) {
    rows_buf.resize(block, n + 1);
    gram->setZero(n + 1, n + 1);
  }
  double sum_sq = 0.0;
  for (Eigen::Index k0 = 0; k0 < n_samples; k0 += block) {
    const Eigen::Index rows = std::min(block, n_samples - k0);
    FillTrig(p.nu, k_mid, k0, rows, &c, &s);
    double block_sq = 0.0;  // per-block partial sums: rounding ~ eps sqrt(N / block) rather than N
    for (Eigen::Index j = 0; j < rows; ++j) {
      double model = p.bias;
      for (int t = 0; t < tones; ++t) {
        model += p.ab[2 * t] * c(j, t) + p.ab[2 * t + 1] * s(j, t);
      }
      const double r = model - x[k0 + j];
      block_sq += r * r;
      if (gram == nullptr) continue;
      const double dw_df = kTwoPi * (static_cast<double>(k0 + j) - k_mid) / fs;
      for (int t = 0; t < tones; ++t) {
        rows_buf(j, t) = dw_df * (p.ab[2 * t + 1] * c(j, t) - p.ab[2 * t] * s(j, t));
        rows_buf(j, tones + 2 * t) = c(j, t);
        rows_buf(j, tones + 2 * t + 1) = s(j, t);
      }
      if (bias) rows_buf(j, 3 * tones) = 1.0;
      rows_buf(j, n) = r;
    }
    sum_sq += block_sq;
    if (gram != nullptr) {
      gram->selfadjointView<Eigen::Lower>().rankUpdate(rows_buf.topRows(rows).transpose());
    }
  }
  if (gram != nullptr) gram->triangularView<Eigen::StrictlyUpper>() = gram->transpose();
  *ssr = sum_sq;
}

// Symmetric positive (semi)definite G = V L V^T after scaling to unit diagonal (G_s = S G S), so
// the decomposition ignores the very different scales of the frequency and amplitude columns.
struct ScaledEigen {
  Eigen::VectorXd scale;   // S: 1 / sqrt(G_jj) (1 for a zero column)
  Eigen::VectorXd lambda;  // eigenvalues of G_s, ascending
  Eigen::MatrixXd v;       // eigenvectors of G_s
  double floor = 0.0;      // eigenvalues at or below this are treated as zero
};

ScaledEigen DecomposeScaled(const Eigen::MatrixXd& g) {
  ScaledEigen e;
  e.scale = g.diagonal().unaryExpr([](double d) { return d > 0.0 ? 1.0 / std::sqrt(d) : 1.0; });
  const Eigen::MatrixXd gs = e.scale.asDiagonal() * g * e.scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gs);
  e.lambda = solver.eigenvalues();
  e.v = solver.eigenvectors();
  const double largest = e.lambda.size() > 0 ? std::max(e.lambda.maxCoeff(), 0.0) : 0.0;
  e.floor = 64.0 * std::numeric_limits<double>::epsilon() * largest *
            static_cast<double>(std::max<Eigen::Index>(1, g.rows()));
  return e;
}

// Root-sum-square over channels of the single-sinusoid amplitude 2 |sum_k x_c(k) e^(-i w k)| / N
// at each grid frequency nu (cycles/sample), accumulated block by block: one pair of (q x rows) x
// (rows x G) products per block.
class GridSpectrum {
 public:
  GridSpectrum(std::vector<double> nu, Eigen::Index q, Eigen::Index block, double k_mid)
      : nu_(std::move(nu)),
        k_mid_(k_mid),
        re_(Eigen::MatrixXd::Zero(q, static_cast<Eigen::Index>(nu_.size()))),
        im_(re_),
        ec_(block, static_cast<Eigen::Index>(nu_.size())),
        es_(ec_) {}

  void Add(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Index k0) {
    if (nu_.empty()) return;
    FillTrig(nu_, k_mid_, k0, x.rows(), &ec_, &es_);
    re_.noalias() += x.transpose() * ec_.topRows(x.rows());
    im_.noalias() += x.transpose() * es_.topRows(x.rows());
  }

  double Amplitude(size_t i, Eigen::Index n_samples) const {
    const Eigen::Index j = static_cast<Eigen::Index>(i);
    return 2.0 / static_cast<double>(n_samples) *
           std::sqrt(re_.col(j).squaredNorm() + im_.col(j).squaredNorm());
  }

 private:
  std::vector<double> nu_;
  double k_mid_;
  Eigen::MatrixXd re_, im_, ec_, es_;
};

// Start frequencies moved to the largest single-tone amplitude of the (mean-removed) signal on a
// grid of kCheckStepBins steps within +-scan_bins of each. A start about one bin off sits on the
// null of its tone's Dirichlet kernel, where the least-squares amplitude and with it the
// frequency gradient vanish, and Levenberg-Marquardt wanders off; the grid puts every start
// within 1/8 bin of the main-lobe peak.
std::vector<double> ScanStarts(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                               const std::vector<double>& start_hz, double scan_bins) {
  const Eigen::Index n_samples = s.rows();
  const double bin = fs / static_cast<double>(n_samples);
  const int steps = static_cast<int>(std::floor(scan_bins / kCheckStepBins + 1e-9));
  if (steps < 1) return start_hz;
  std::vector<double> grid_hz, grid_nu;
  std::vector<size_t> owner;
  for (size_t t = 0; t < start_hz.size(); ++t) {
    for (int j = -steps; j <= steps; ++j) {
      const double g = start_hz[t] + j * kCheckStepBins * bin;
      if (!(g > 0.0 && g < 0.5 * fs)) continue;
      grid_hz.push_back(g);
      grid_nu.push_back(g / fs);
      owner.push_back(t);
    }
  }
  const Eigen::Index block = std::min(kBlock, n_samples);
  const Eigen::RowVectorXd mean = s.colwise().mean();
  GridSpectrum spectrum(grid_nu, s.cols(), block, 0.0);
  Eigen::MatrixXd x(block, s.cols());
  for (Eigen::Index k0 = 0; k0 < n_samples; k0 += block) {
    const Eigen::Index rows = std::min(block, n_samples - k0);
    x.topRows(rows) = s.middleRows(k0, rows).rowwise() - mean;
    spectrum.Add(x.topRows(rows), k0);
  }
  std::vector<double> best(start_hz);
  std::vector<double> best_amp(start_hz.size(), -1.0);
  for (size_t i = 0; i < grid_hz.size(); ++i) {
    const double a = spectrum.Amplitude(i, n_samples);
    // Ties (a pure-noise or silent record) keep the grid point nearest the given start.
    if (a > best_amp[owner[i]] * (1.0 + 1e-12) ||
        (a >= best_amp[owner[i]] * (1.0 - 1e-12) &&
         std::abs(grid_hz[i] - start_hz[owner[i]]) <
             std::abs(best[owner[i]] - start_hz[owner[i]]))) {
      best_amp[owner[i]] = a;
      best[owner[i]] = grid_hz[i];
    }
  }
  return best;
}

// The residual block of one channel (all N samples) as Ceres sees it. Ceres' dense solvers hold
// the whole Jacobian (N q x P doubles: 13 GB for a 1e6-sample, 12-channel, 5-tone log) and even
// its block-sparse one holds N q (3 T + 2) doubles, so the block does not hand Ceres its N
// residuals. It hands an equivalent n + 1 (n = local columns) residual vector instead: with the
// Gram matrix [J r]^T [J r] = [G g; g^T r^T r] factored as G = Rt^T Rt (Rt = L^1/2 V^T S^-1 from
// the scaled eigen-decomposition) and z = Rt^-T g, the block returns residuals [z; rho] with
// rho^2 = r^T r - z^T z and Jacobian [Rt; 0]. Then ||[z; rho]||^2 = r^T r (the cost), Rt^T Rt =
// J^T J and Rt^T z = J^T r, so every quantity Levenberg-Marquardt uses (cost, gradient, Gauss-
// Newton matrix, its diagonal for the damping, the model cost change) is exactly that of the full
// problem: Ceres iterates as on the N q residuals, for memory O(kBlock n) and N n^2 / 2 flops.
// A residual-only evaluation (Ceres' trial points) returns [||r||, 0, ..].
class ChannelCost final : public ceres::CostFunction {
 public:
  ChannelCost(const double* x, Eigen::Index n_samples, double fs, int tones, bool bias)
      : x_(x), n_samples_(n_samples), fs_(fs), tones_(tones), bias_(bias) {
    set_num_residuals(LocalColumns(tones, bias) + 1);
    std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
    for (int t = 0; t < tones; ++t) sizes->push_back(1);
    for (int t = 0; t < tones; ++t) sizes->push_back(2);
    if (bias) sizes->push_back(1);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    ChannelParams p;
    p.nu.resize(tones_);
    p.ab.resize(2 * tones_);
    for (int t = 0; t < tones_; ++t) {
      p.nu[t] = parameters[t][0] / fs_;
      p.ab[2 * t] = parameters[tones_ + t][0];
      p.ab[2 * t + 1] = parameters[tones_ + t][1];
    }
    if (bias_) p.bias = parameters[2 * tones_][0];
    const int n = LocalColumns(tones_, bias_);
    if (jacobians == nullptr) {
      double ssr = 0.0;
      Accumulate(x_, n_samples_, fs_, p, bias_, nullptr, &ssr);
      residuals[0] = std::sqrt(ssr);
      std::fill(residuals + 1, residuals + n + 1, 0.0);
      return std::isfinite(ssr);
    }
    Eigen::MatrixXd gram;
    double ssr = 0.0;
    Accumulate(x_, n_samples_, fs_, p, bias_, &gram, &ssr);
    if (!gram.allFinite()) return false;
    const ScaledEigen e = DecomposeScaled(gram.topLeftCorner(n, n));
    const Eigen::VectorXd sg = e.scale.asDiagonal() * gram.col(n).head(n);
    // Rows of Rt are sqrt(lambda_i) v_i^T S^-1; z_i = v_i^T S g / sqrt(lambda_i). Directions
    // with lambda_i at rounding level (e.g. the frequency column of a channel where the tone
    // is absent) carry no information and are dropped: their rows are zero.
    Eigen::MatrixXd rt = Eigen::MatrixXd::Zero(n + 1, n);
    double zz = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!(e.lambda(i) > e.floor)) {
        residuals[i] = 0.0;
        continue;
      }
      const double root = std::sqrt(e.lambda(i));
      residuals[i] = e.v.col(i).dot(sg) / root;
      zz += residuals[i] * residuals[i];
      rt.row(i) = root * e.v.col(i).transpose().cwiseQuotient(e.scale.transpose());
    }
    residuals[n] = std::sqrt(std::max(0.0, ssr - zz));
    // Scatter Rt's columns into the blocks' row-major Jacobians.
    for (int b = 0; b < static_cast<int>(parameter_block_sizes().size()); ++b) {
      if (jacobians[b] == nullptr) continue;
      const int size = parameter_block_sizes()[b];
      const int col0 = b < tones_ ? b : (b < 2 * tones_ ? tones_ + 2 * (b - tones_) : 3 * tones_);
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j < size; ++j) jacobians[b][i * size + j] = rt(i, col0 + j);
      }
    }
    return true;
  }

 private:
  const double* x_;
  Eigen::Index n_samples_;
  double fs_;
  int tones_;
  bool bias_;
};

void CheckInputs(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                 const std::vector<double>& start_hz, const ToneFitOptions& o) {
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    throw UsageError("FitTones: sample rate fs must be > 0 Hz and finite, got " +
                     ShortNumber(fs, 10));
  }
  if (start_hz.empty()) throw UsageError("FitTones: start_hz is empty: need >= 1 start frequency");
  for (size_t t = 0; t < start_hz.size(); ++t) {
    if (!(start_hz[t] > 0.0 && start_hz[t] < 0.5 * fs)) {
      throw UsageError("FitTones: start_hz[" + std::to_string(t) +
                       "] = " + ShortNumber(start_hz[t], 10) + " Hz is outside (0, fs/2) = (0, " +
                       ShortNumber(0.5 * fs, 10) + ") Hz");
    }
  }
  if (o.max_iterations < 1) {
    throw UsageError("FitTones: max_iterations must be >= 1, got " +
                     std::to_string(o.max_iterations));
  }
  const std::pair<const char*, double> positive[] = {{"function_tolerance", o.function_tolerance},
                                                     {"gradient_tolerance", o.gradient_tolerance},
                                                     {"parameter_tolerance", o.parameter_tolerance},
                                                     {"max_shift_bins", o.max_shift_bins}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw UsageError(std::string("FitTones: ") + name + " must be > 0 and finite, got " +
                       ShortNumber(value, 10));
    }
  }
  if (!(o.start_scan_bins >= 0.0) || !std::isfinite(o.start_scan_bins)) {
    throw UsageError("FitTones: start_scan_bins must be >= 0 and finite, got " +
                     ShortNumber(o.start_scan_bins, 10));
  }
  const Eigen::Index q = s.cols(), n_samples = s.rows();
  if (q == 0) throw InputError("FitTones: signal has no channels (0 columns)");
  const long long tones = static_cast<long long>(start_hz.size());
  const long long params = tones + q * (2 * tones + (o.fit_bias ? 1 : 0));
  if (static_cast<long long>(n_samples) * q <= params) {
    throw InputError("FitTones: too few samples: N q = " + std::to_string(n_samples) + " x " +
                     std::to_string(q) + " must exceed the " + std::to_string(params) +
                     " parameters (T + q (2 T" + (o.fit_bias ? " + 1" : "") +
                     ") with T = " + std::to_string(tones) + " tones)");
  }
  for (Eigen::Index c = 0; c < q; ++c) {
    for (Eigen::Index k = 0; k < n_samples; ++k) {
      if (!std::isfinite(s(k, c))) {
        throw InputError("FitTones: signal channel " + std::to_string(c + 1) + " sample " +
                         std::to_string(k) + " is not finite");
      }
    }
  }
}

// Least-squares [a_1 b_1 .. a_T b_T (bias)] per channel (columns of the result) at fixed
// frequencies: the design matrix is common to every channel, so one Gram, q right-hand sides.
Eigen::MatrixXd LinearStart(const Eigen::Ref<const Eigen::MatrixXd>& s,
                            const std::vector<double>& nu, bool bias) {
  const Eigen::Index n_samples = s.rows();
  const int tones = static_cast<int>(nu.size());
  const int cols = 2 * tones + (bias ? 1 : 0);
  const double k_mid = 0.5 * static_cast<double>(n_samples - 1);
  const Eigen::Index block = std::min(kBlock, n_samples);
  Eigen::MatrixXd c(block, tones), sn(block, tones), x(block, cols);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(cols, cols);
  Eigen::MatrixXd cross = Eigen::MatrixXd::Zero(cols, s.cols());
  for (Eigen::Index k0 = 0; k0 < n_samples; k0 += block) {
    const Eigen::Index rows = std::min(block, n_samples - k0);
    FillTrig(nu, k_mid, k0, rows, &c, &sn);
    for (int t = 0; t < tones; ++t) {
      x.col(2 * t).head(rows) = c.col(t).head(rows);
      x.col(2 * t + 1).head(rows) = sn.col(t).head(rows);
    }
    if (bias) x.col(2 * tones).setOnes();
    const auto xb = x.topRows(rows);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(xb.transpose());
    cross.noalias() += xb.transpose() * s.middleRows(k0, rows);
  }
  gram.triangularView<Eigen::StrictlyUpper>() = gram.transpose();
  // Pseudo-inverse: two equal start frequencies make the design singular; the minimum-norm
  // start splits the tone between them and the separation test reports it.
  const ScaledEigen e = DecomposeScaled(gram);
  Eigen::MatrixXd coef = Eigen::MatrixXd::Zero(cols, s.cols());
  const Eigen::MatrixXd sc = e.scale.asDiagonal() * cross;
  for (int i = 0; i < cols; ++i) {
    if (e.lambda(i) > e.floor) coef += e.v.col(i) * (e.v.col(i).transpose() * sc) / e.lambda(i);
  }
  return e.scale.asDiagonal() * coef;
}

double WrapPhase(double phi) {
  double r = std::remainder(phi, kTwoPi);  // [-pi, pi]
  if (r <= -kPi) r += kTwoPi;
  return r;
}

}  // namespace

ToneFitResult FitTones(const Eigen::Ref<const Eigen::MatrixXd>& s, double fs,
                       const std::vector<double>& start_hz, const ToneFitOptions& options) {
  CheckInputs(s, fs, start_hz, options);
  const Eigen::Index n_samples = s.rows(), q = s.cols();
  const int tones = static_cast<int>(start_hz.size());
  const bool bias = options.fit_bias;
  const int per_channel = 2 * tones + (bias ? 1 : 0);  // linear parameters of one channel
  const Eigen::Index n_params = tones + q * per_channel;
  const double bin = fs / static_cast<double>(n_samples);
  const double k_mid = 0.5 * static_cast<double>(n_samples - 1);

  // Parameter storage; Ceres keeps pointers into these, so they are sized once.
  std::vector<double> freq = ScanStarts(s, fs, start_hz, options.start_scan_bins);
  std::vector<double> ab(static_cast<size_t>(2 * tones * q));  // (t, c) -> 2 (t q + c)
  std::vector<double> bias_v(static_cast<size_t>(q), 0.0);
  {
    std::vector<double> nu(tones);
    for (int t = 0; t < tones; ++t) nu[t] = freq[t] / fs;
    const Eigen::MatrixXd coef = LinearStart(s, nu, bias);
    for (Eigen::Index c = 0; c < q; ++c) {
      for (int t = 0; t < tones; ++t) {
        ab[2 * (t * q + c)] = coef(2 * t, c);
        ab[2 * (t * q + c) + 1] = coef(2 * t + 1, c);
      }
      if (bias) bias_v[c] = coef(2 * tones, c);
    }
  }

  ceres::Problem problem;
  const double* data = s.data();
  for (Eigen::Index c = 0; c < q; ++c) {
    std::vector<double*> blocks;
    for (int t = 0; t < tones; ++t) blocks.push_back(&freq[t]);
    for (int t = 0; t < tones; ++t) blocks.push_back(&ab[2 * (t * q + c)]);
    if (bias) blocks.push_back(&bias_v[c]);
    problem.AddResidualBlock(
        new ChannelCost(data + c * s.outerStride(), n_samples, fs, tones, bias), nullptr, blocks);
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // The compressed problem has q (3 T + 2) residuals and T + q (2 T + 1) parameters (a few
  // hundred at most): dense QR of that Jacobian costs microseconds and, unlike the normal
  // equations, does not square its condition number (frequency and amplitude columns differ by
  // ~N in scale before Ceres' Jacobi scaling).
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  ToneFitResult result;
  result.fs = fs;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) +
                       ": " + summary.message;
  std::replace(result.termination.begin(), result.termination.end(), '\n', ' ');

  // Final pass at the solution: per-channel Gram of [J r] (assembled into the global J^T J for
  // the covariance) and the residual's spectrum near each tone (the sidelobe test).
  std::vector<double> nu(tones);
  for (int t = 0; t < tones; ++t) nu[t] = freq[t] / fs;
  const int steps = static_cast<int>(std::ceil(options.max_shift_bins / kCheckStepBins - 1e-9));
  std::vector<double> check_nu;
  std::vector<int> check_tone;
  for (int t = 0; t < tones; ++t) {
    for (int j = -steps; j <= steps; ++j) {
      const double g = freq[t] + j * kCheckStepBins * bin;
      if (j == 0 || !(g > 0.0 && g < 0.5 * fs)) continue;
      check_nu.push_back(g / fs);
      check_tone.push_back(t);
    }
  }
  const int n_local = LocalColumns(tones, bias);
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(n_params, n_params);
  Eigen::VectorXd ssr(q);
  const auto global = [&](Eigen::Index c, int j) -> Eigen::Index {
    return j < tones ? j : tones + c * per_channel + (j - tones);
  };
  Eigen::MatrixXd gram;
  for (Eigen::Index c = 0; c < q; ++c) {
    ChannelParams p;
    p.nu = nu;
    p.ab.resize(2 * tones);
    for (int t = 0; t < tones; ++t) {
      p.ab[2 * t] = ab[2 * (t * q + c)];
      p.ab[2 * t + 1] = ab[2 * (t * q + c) + 1];
    }
    p.bias = bias ? bias_v[c] : 0.0;
    Accumulate(data + c * s.outerStride(), n_samples, fs, p, bias, &gram, &ssr(c));
    for (int i = 0; i < n_local; ++i) {
      for (int j = 0; j < n_local; ++j) jtj(global(c, i), global(c, j)) += gram(i, j);
    }
  }
  // Residual spectrum on the check grid, all channels at once.
  const Eigen::Index block = std::min(kBlock, n_samples);
  GridSpectrum spectrum(check_nu, q, block, k_mid);
  {
    Eigen::MatrixXd c(block, tones), sn(block, tones), resid(block, q);
    for (Eigen::Index k0 = 0; k0 < n_samples && !check_nu.empty(); k0 += block) {
      const Eigen::Index rows = std::min(block, n_samples - k0);
      FillTrig(nu, k_mid, k0, rows, &c, &sn);
      for (Eigen::Index ch = 0; ch < q; ++ch) {
        for (Eigen::Index j = 0; j < rows; ++j) {
          double model = bias ? bias_v[ch] : 0.0;
          for (int t = 0; t < tones; ++t) {
            model += ab[2 * (t * q + ch)] * c(j, t) + ab[2 * (t * q + ch) + 1] * sn(j, t);
          }
          resid(j, ch) = s(k0 + j, ch) - model;
        }
      }
      spectrum.Add(resid.topRows(rows), k0);
    }
  }
  result.residual_rms = (ssr / static_cast<double>(n_samples)).cwiseSqrt();

  // Covariance sigma^2 (J^T J)^-1 by Cholesky of the unit-diagonal scaled J^T J.
  const double dof = static_cast<double>(n_samples * q - n_params);
  const double sigma2 = ssr.sum() / dof;
  Eigen::MatrixXd cov =
      Eigen::MatrixXd::Constant(n_params, n_params, std::numeric_limits<double>::quiet_NaN());
  {
    const Eigen::VectorXd scale =
        jtj.diagonal().unaryExpr([](double d) { return d > 0.0 ? 1.0 / std::sqrt(d) : 0.0; });
    Eigen::LLT<Eigen::MatrixXd> llt(scale.asDiagonal() * jtj * scale.asDiagonal());
    if (llt.info() == Eigen::Success && (scale.array() > 0.0).all() && llt.rcond() > 1e-15) {
      cov = sigma2 * scale.asDiagonal() * llt.solve(Eigen::MatrixXd::Identity(n_params, n_params)) *
            scale.asDiagonal();
    }
  }

  result.converged = summary.termination_type == ceres::CONVERGENCE;
  const double margin = options.max_shift_bins * bin;
  for (int t = 0; t < tones; ++t) {
    ToneEstimate est;
    est.start_hz = start_hz[t];
    est.frequency_hz = freq[t];
    est.frequency_se_hz = std::sqrt(cov(t, t));
    est.amplitude.resize(q);
    est.amplitude_se.resize(q);
    est.phase_rad.resize(q);
    est.phase_se_rad.resize(q);
    // phi_0 = atan2(-b, a) - w k_mid: d phi_0 / d f = -2 pi k_mid / fs.
    const double dphi_df = -kTwoPi * k_mid / fs;
    for (Eigen::Index c = 0; c < q; ++c) {
      const double a = ab[2 * (t * q + c)], b = ab[2 * (t * q + c) + 1];
      const double amp = std::hypot(a, b);
      const Eigen::Index ia = tones + c * per_channel + 2 * t;
      const Eigen::Index idx[3] = {t, ia, ia + 1};
      Eigen::Matrix3d sub;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) sub(i, j) = cov(idx[i], idx[j]);
      const Eigen::Vector3d g_amp(0.0, a / amp, b / amp);
      const Eigen::Vector3d g_phase(dphi_df, b / (amp * amp), -a / (amp * amp));
      est.amplitude(c) = amp;
      est.phase_rad(c) = WrapPhase(std::atan2(-b, a) - TwoPiFrac(nu[t], k_mid));
      est.amplitude_se(c) = std::sqrt(g_amp.dot(sub * g_amp));
      est.phase_se_rad(c) = std::sqrt(g_phase.dot(sub * g_phase));
    }
    // Sidelobe test: largest residual sinusoid near the tone against the fitted tone.
    double worst = 0.0;
    for (size_t i = 0; i < check_tone.size(); ++i) {
      if (check_tone[i] == t) worst = std::max(worst, spectrum.Amplitude(i, n_samples));
    }
    const double fitted = est.amplitude.norm();
    est.nearby_residual_ratio =
        fitted > 0.0 ? worst / fitted : std::numeric_limits<double>::infinity();
    bool ok = std::abs(freq[t] - start_hz[t]) <= margin && freq[t] > margin &&
              freq[t] < 0.5 * fs - margin && est.nearby_residual_ratio < 1.0 &&
              std::isfinite(freq[t]);
    for (int u = 0; u < tones; ++u) {
      if (u != t && std::abs(freq[t] - freq[u]) < margin) ok = false;
    }
    est.converged = ok;
    result.converged = result.converged && ok;
    result.tones.push_back(std::move(est));
  }
  result.bias = Eigen::VectorXd::Zero(q);
  result.bias_se = Eigen::VectorXd::Zero(q);
  if (bias) {
    for (Eigen::Index c = 0; c < q; ++c) {
      const Eigen::Index i = tones + c * per_channel + 2 * tones;
      result.bias(c) = bias_v[c];
      result.bias_se(c) = std::sqrt(cov(i, i));
    }
  }
  return result;
}

Eigen::MatrixXd EvaluateTones(const ToneFitResult& fit, Eigen::Index n) {
  if (!(fit.fs > 0.0))
    throw UsageError("EvaluateTones: fit.fs must be > 0 Hz, got " + ShortNumber(fit.fs, 10));
  if (n < 0) throw UsageError("EvaluateTones: sample count must be >= 0, got " + std::to_string(n));
  const Eigen::Index q = fit.bias.size();
  for (const ToneEstimate& t : fit.tones) {
    if (t.amplitude.size() != q || t.phase_rad.size() != q) {
      throw InputError("EvaluateTones: tone at " + ShortNumber(t.frequency_hz, 10) + " Hz has " +
                       std::to_string(t.amplitude.size()) + " amplitudes, bias has " +
                       std::to_string(q) + " channels");
    }
  }
  Eigen::MatrixXd out = fit.bias.transpose().replicate(n, 1);
  for (const ToneEstimate& t : fit.tones) {
    const double nu = t.frequency_hz / fit.fs;
    // A cos(w k + phi) = (A cos phi) cos(w k) - (A sin phi) sin(w k): one exact cos/sin per
    // sample, shared by the channels.
    const Eigen::ArrayXd ac = t.amplitude.array() * t.phase_rad.array().cos();
    const Eigen::ArrayXd as = t.amplitude.array() * t.phase_rad.array().sin();
    for (Eigen::Index k = 0; k < n; ++k) {
      const double theta = TwoPiFrac(nu, static_cast<double>(k));
      const double ck = std::cos(theta), sk = std::sin(theta);
      for (Eigen::Index c = 0; c < q; ++c) out(k, c) += ac(c) * ck - as(c) * sk;
    }
  }
  return out;
}

std::string ToneFitResult::BriefReport() const {
  std::ostringstream o;
  const Eigen::Index q = bias.size();
  o << "Tone fit: " << tones.size() << " tone(s), " << q << " channel(s) at " << fs << " Hz; "
    << (converged ? "converged" : "NOT converged") << " after " << iterations << " iteration(s) ("
    << termination << ")\n";
  o << std::setprecision(9);
  for (size_t t = 0; t < tones.size(); ++t) {
    const ToneEstimate& e = tones[t];
    o << "  tone " << t + 1 << ": " << std::fixed << std::setprecision(6) << e.frequency_hz
      << " +- " << std::scientific << std::setprecision(2) << e.frequency_se_hz << " Hz (start "
      << std::fixed << std::setprecision(6) << e.start_hz << ")"
      << (e.converged ? "" : "  NOT converged") << "\n";
    for (Eigen::Index c = 0; c < q; ++c) {
      o << "    ch" << c + 1 << ": amplitude " << std::defaultfloat << std::setprecision(6)
        << e.amplitude(c) << " +- " << std::setprecision(2) << e.amplitude_se(c) << ", phase "
        << std::fixed << std::setprecision(4) << e.phase_rad(c) << " +- " << std::defaultfloat
        << std::setprecision(2) << e.phase_se_rad(c) << " rad\n";
    }
  }
  o << std::defaultfloat << std::setprecision(6) << "  bias:";
  for (Eigen::Index c = 0; c < q; ++c) o << " " << bias(c) << " +- " << bias_se(c);
  o << "\n  residual rms:";
  for (Eigen::Index c = 0; c < q; ++c) o << " " << residual_rms(c);
  o << "\n";
  return o.str();
}

}  // namespace vibiso
