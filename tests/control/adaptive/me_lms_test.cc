#include "vibiso/control/adaptive/me_lms.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "clear_box_test_util.h"
#include "ident/arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::CoefficientsOf;
using testing::ExpectErrorNaming;
using ::testing::HasSubstr;
using testing::MatrixNear;
using testing::RandomNormal;

// Exact cancellation (model exact, residual -> 0): the coefficient error decays geometrically, by
// ~0.98 per sample at a tenth of the bound, so after 20000 samples only rounding is left.
constexpr double kExactCancelTol = 1e-9;
// Residual of an exactly cancelled tone relative to its amplitude after convergence.
constexpr double kResidualTol = 1e-9;
// Bound from a +/-1 reference through a static gain with I = 1: R = g^2 x^2 I exactly (x^2 = 1);
// only the sums' rounding remains.
constexpr double kExactBoundTol = 1e-13;
// Brute-force R (explicit zero-padded regressors) vs the block-Toeplitz assembly: the same
// products summed in another order.
constexpr double kBruteForceTol = 1e-12;
// Sample correlation of 32768 white Gaussian samples vs its expectation: each lag off by
// ~1/sqrt(N) = 0.55 %; lambda_max of a 16-lag Toeplitz moves by a few times that.
constexpr double kWhiteBoundTol = 0.05;
// LMS with white reference and L > M (residual does not vanish): the coefficients wander around
// the Wiener solution with covariance ~ mu J_min (misadjustment); averaged over the last 150000
// samples (~ 300 correlation times of the slowest mode) and compared with the closed form from
// the expectations (the record's own sample statistics differ by ~1/sqrt(N)): observed 8e-4
// (seed 21); 5e-3 leaves a margin of 6 and still fails for a wrong solution.
constexpr double kWienerTol = 5e-3;
// Leaky LMS on a tone: the periodic steady state (ripple at twice the tone) averages over whole
// periods to the leaky solution up to an O(mu) term; mu is 1 % of the bound here (observed
// 2.8e-3; the leak itself moves w by 0.1 to 0.4, so a missing or wrong leak fails).
constexpr double kLeakyTol = 5e-3;

// y(k) = sum_j G_j u(k - j) + y0(k), u from the controller, from rest. Returns y (N x L).
Eigen::MatrixXd RunLoop(const FirModel& plant, const Eigen::MatrixXd& y0, const Eigen::MatrixXd& x,
                        FeedforwardController& controller,
                        const std::function<void(Eigen::Index)>& after_step = nullptr) {
  const Eigen::Index n = y0.rows(), m = plant.taps[0].cols(), j_taps = plant.length();
  Eigen::MatrixXd u_hist = Eigen::MatrixXd::Zero(m, j_taps);  // column (k - j) mod J
  Eigen::MatrixXd y(n, y0.cols());
  Eigen::VectorXd u(m), yk(y0.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    controller.Command(x.row(k).transpose(), u);
    u_hist.col(k % j_taps) = u;
    yk = y0.row(k).transpose();
    for (Eigen::Index j = 0; j < j_taps && j <= k; ++j) {
      yk += plant.taps[j] * u_hist.col((k - j) % j_taps);
    }
    y.row(k) = yk.transpose();
    controller.Observe(yk, u);
    if (after_step) after_step(k);
  }
  return y;
}

FirModel StaticGain(const Eigen::MatrixXd& g, int delay = 0) {
  FirModel fir;
  fir.dt = 1e-3;
  for (int j = 0; j <= delay; ++j) {
    fir.taps.push_back(j == delay ? g : Eigen::MatrixXd::Zero(g.rows(), g.cols()));
  }
  fir.truncation_error = Eigen::MatrixXd::Zero(g.rows(), g.cols());
  return fir;
}

FirModel Scalar(double g, int delay = 0) {
  return StaticGain(Eigen::MatrixXd::Constant(1, 1, g), delay);
}

Eigen::MatrixXd Tone(Eigen::Index n, double w, double amplitude, double phase) {
  Eigen::MatrixXd x(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) x(k, 0) = amplitude * std::cos(w * k + phase);
  return x;
}

// The 2-tap solution of g q^-D (w0 + w1 q^-1) cos(w k) = -A cos(w k + phi).
Eigen::Vector2d CancellingTaps(double g, int delay, double w, double amplitude, double phi) {
  const double ph = phi + delay * w;
  const double w1 = amplitude / g * std::sin(ph) / std::sin(w);
  const double w0 = -amplitude / g * std::cos(ph) - w1 * std::cos(w);
  return {w0, w1};
}

// Two taps at a tenth of the bound: the toy plants here respond within a few samples.
MeLmsOptions TwoTaps() {
  MeLmsOptions o;
  o.taps = 2;
  o.mu_fraction = 0.1;
  return o;
}

struct ToneCase {
  double g = 2.0, w = 2 * testing::kPi * 0.1, amplitude = 1.5, phi = 0.7;
  int delay = 0;
  Eigen::Index n = 20000;
};

void ExpectExactCancellation(const ToneCase& c) {
  const Eigen::MatrixXd x = Tone(c.n, c.w, 1.0, 0.0);
  const Eigen::MatrixXd d = Tone(c.n, c.w, c.amplitude, c.phi);
  const FirModel plant = Scalar(c.g, c.delay);
  auto lms = MakeMultipleErrorLms(plant, x, TwoTaps());
  const Eigen::MatrixXd y = RunLoop(plant, d, x, *lms);
  EXPECT_TRUE(MatrixNear(CoefficientsOf(*lms),
                         CancellingTaps(c.g, c.delay, c.w, c.amplitude, c.phi), kExactCancelTol));
  EXPECT_LT(y.bottomRows(100).cwiseAbs().maxCoeff(), kResidualTol * c.amplitude);
}

TEST(MultipleErrorLms, ToneThroughStaticGainConvergesToTheCancellingTaps) {
  ExpectExactCancellation(ToneCase{});
}

TEST(MultipleErrorLms, ToneThroughPureDelayConvergesToTheCancellingTaps) {
  ToneCase c;
  c.delay = 3;
  c.phi = -2.0;
  ExpectExactCancellation(c);
}

// Wiener solution -R^{-1} p for a unit white reference, plant taps c_lmj and disturbance
// d_l(k) = sum_n p_ln x(k - n), in the coefficient order m I + i (r = 1).
Eigen::VectorXd WienerSolution(const FirModel& plant, const Eigen::MatrixXd& dist_fir, int taps) {
  const Eigen::Index l_n = plant.taps[0].rows(), m_n = plant.taps[0].cols();
  const Eigen::Index j_n = plant.length();
  const Eigen::Index dim = m_n * taps;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(dim);
  for (Eigen::Index l = 0; l < l_n; ++l) {
    for (Eigen::Index m = 0; m < m_n; ++m) {
      for (int i = 0; i < taps; ++i) {
        // E[d_l(k) r_lm(k-i)] = sum_j c_lmj p_l,(i+j)
        for (Eigen::Index j = 0; j < j_n; ++j) {
          if (i + j < dist_fir.cols()) p(m * taps + i) += plant.taps[j](l, m) * dist_fir(l, i + j);
        }
        for (Eigen::Index mp = 0; mp < m_n; ++mp) {
          for (int ip = 0; ip < taps; ++ip) {
            // E[r_lm(k-i) r_lm'(k-i')] = sum_j c_lmj c_lm'(j+i-i')
            for (Eigen::Index j = 0; j < j_n; ++j) {
              const Eigen::Index jp = j + i - ip;
              if (jp >= 0 && jp < j_n) {
                r(m * taps + i, mp * taps + ip) += plant.taps[j](l, m) * plant.taps[jp](l, mp);
              }
            }
          }
        }
      }
    }
  }
  return -r.ldlt().solve(p);
}

TEST(MultipleErrorLms, MoreSensorsThanActuatorsConvergesToTheWienerSolution) {
  std::mt19937_64 rng(21);
  const Eigen::Index l_n = 3, m_n = 2, n = 300000;
  const int taps = 4;
  FirModel plant;
  plant.dt = 1e-3;
  for (int j = 0; j < 3; ++j) plant.taps.push_back(RandomNormal(l_n, m_n, rng));
  const Eigen::MatrixXd dist_fir = RandomNormal(l_n, 3, rng);  // d_l = sum_n p_ln x(k - n)
  const Eigen::MatrixXd x = RandomNormal(n, 1, rng);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, l_n);
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index t = 0; t < dist_fir.cols() && t <= k; ++t) {
      d.row(k) += dist_fir.col(t).transpose() * x(k - t, 0);
    }
  }
  MeLmsOptions o;
  o.taps = taps;
  o.mu_fraction = 0.02;
  auto lms = MakeMultipleErrorLms(plant, x, o);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(lms->CoefficientCount());
  Eigen::VectorXd w(lms->CoefficientCount());
  const Eigen::Index from = n - 150000;
  RunLoop(plant, d, x, *lms, [&](Eigen::Index k) {
    if (k < from) return;
    lms->Coefficients(w);
    mean += w;
  });
  mean /= static_cast<double>(n - from);
  const Eigen::VectorXd wiener = WienerSolution(plant, dist_fir, taps);
  EXPECT_TRUE(MatrixNear(mean, wiener, kWienerTol)) << mean.transpose() << "\n"
                                                    << wiener.transpose();
}

Eigen::MatrixXd RandomSigns(Eigen::Index n, Eigen::Index cols, std::mt19937_64& rng) {
  std::bernoulli_distribution coin(0.5);
  Eigen::MatrixXd x(n, cols);
  for (Eigen::Index c = 0; c < cols; ++c)
    for (Eigen::Index k = 0; k < n; ++k) x(k, c) = coin(rng) ? 1.0 : -1.0;
  return x;
}

TEST(EstimateLmsStepBound, BinaryReferenceThroughStaticGainIsGainSquared) {
  std::mt19937_64 rng(2);
  const double g = 1.7;
  const FirModel plant = StaticGain(g * Eigen::MatrixXd::Identity(2, 2));
  const LmsStepBound b = EstimateLmsStepBound(plant, RandomSigns(5000, 1, rng), 1);
  EXPECT_NEAR(b.lambda_max, g * g, kExactBoundTol);
  EXPECT_NEAR(b.trace, 2 * g * g, kExactBoundTol);  // M I g^2
  EXPECT_NEAR(b.mu_max_eigen, 1 / (g * g), kExactBoundTol);
  EXPECT_EQ(b.samples_used, 5000);
}

TEST(EstimateLmsStepBound, WhiteReferenceThroughTwoTapFirMatchesTridiagonalToeplitz) {
  // r = x(k) + a x(k-1): autocorrelation 1 + a^2 at lag 0, a at lag 1, so R is the I x I
  // tridiagonal Toeplitz matrix with eigenvalues 1 + a^2 + 2 a cos(k pi / (I + 1)).
  std::mt19937_64 rng(9);
  const double a = 0.6;
  const int taps = 16;
  FirModel plant = Scalar(1.0);
  plant.taps.push_back(Eigen::MatrixXd::Constant(1, 1, a));
  const LmsStepBound b = EstimateLmsStepBound(plant, RandomNormal(32768, 1, rng), taps);
  const double lambda = 1 + a * a + 2 * a * std::cos(testing::kPi / (taps + 1));
  EXPECT_NEAR(b.lambda_max, lambda, kWhiteBoundTol * lambda);
  EXPECT_NEAR(b.trace, taps * (1 + a * a), kWhiteBoundTol * taps * (1 + a * a));
  EXPECT_EQ(b.samples_used, 32767);  // first J - 1 = 1 output skipped
}

TEST(EstimateLmsStepBound, EqualsBruteForceRegressorCorrelation) {
  std::mt19937_64 rng(13);
  const Eigen::Index l_n = 2, m_n = 2, r_n = 2, j_n = 3, n = 200;
  const int taps = 4;
  FirModel plant;
  for (int j = 0; j < j_n; ++j) plant.taps.push_back(RandomNormal(l_n, m_n, rng));
  const Eigen::MatrixXd x = RandomNormal(n, r_n, rng);
  const LmsStepBound b = EstimateLmsStepBound(plant, x, taps);

  // v_{l,m,rho}(k) for k = J-1 .. N-1 (the used samples), zero outside them.
  const Eigen::Index s = n - (j_n - 1);
  auto v = [&](Eigen::Index l, Eigen::Index m, Eigen::Index rho, Eigen::Index k) {
    if (k < 0 || k >= s) return 0.0;
    double sum = 0;
    for (Eigen::Index j = 0; j < j_n; ++j) sum += plant.taps[j](l, m) * x(k + j_n - 1 - j, rho);
    return sum;
  };
  const Eigen::Index dim = m_n * r_n * taps;
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd reg(dim);
  for (Eigen::Index k = 0; k < s + taps - 1; ++k) {
    for (Eigen::Index l = 0; l < l_n; ++l) {
      for (Eigen::Index m = 0; m < m_n; ++m)
        for (Eigen::Index rho = 0; rho < r_n; ++rho)
          for (int i = 0; i < taps; ++i) reg((m * r_n + rho) * taps + i) = v(l, m, rho, k - i);
      r += reg * reg.transpose();
    }
  }
  r /= static_cast<double>(s);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(r);
  EXPECT_NEAR(b.lambda_max, eig.eigenvalues().maxCoeff(), kBruteForceTol * b.lambda_max);
  EXPECT_NEAR(b.trace, r.trace(), kBruteForceTol * b.trace);
  EXPECT_LE(b.mu_max_trace, b.mu_max_eigen);
}

TEST(EstimateLmsStepBound, RejectsZeroReferenceAndShortRecord) {
  const FirModel plant = Scalar(1.0, 2);  // J = 3
  ExpectErrorNaming([&] { EstimateLmsStepBound(plant, Eigen::MatrixXd::Zero(100, 1), 4); },
                    ErrorKind::kInput, "filtered reference is zero");
  // A record of 5 samples; the bound needs J - 1 + I = 6.
  ExpectErrorNaming([&] { EstimateLmsStepBound(plant, Eigen::MatrixXd::Ones(5, 1), 4); },
                    ErrorKind::kInput, "at least J - 1 + I = 6");
  EXPECT_THROW(EstimateLmsStepBound(plant, Eigen::MatrixXd::Ones(100, 1), 0), Error);
}

// +/-1 reference, identity-gain plant, I = 1, cancellable disturbance d = c x: the error obeys
// e(k+1) = (1 - 2 mu g^2) e(k) exactly, so eq. (7)'s bound 1 / lambda_max is sharp.
double ErrorGrowth(double mu_over_bound) {
  std::mt19937_64 rng(4);
  const double g = 1.3;
  const FirModel plant = StaticGain(g * Eigen::MatrixXd::Identity(2, 2));
  const Eigen::MatrixXd x = RandomSigns(400, 1, rng);
  Eigen::MatrixXd d(400, 2);
  d.col(0) = 0.8 * x.col(0);
  d.col(1) = -0.3 * x.col(0);
  MeLmsOptions o;
  o.taps = 1;
  const LmsStepBound b = EstimateLmsStepBound(plant, x, 1);
  MultipleErrorLms lms(plant, 1, o, mu_over_bound * b.mu_max_eigen);
  const Eigen::MatrixXd y = RunLoop(plant, d, x, lms);
  return y.bottomRows(50).norm() / y.topRows(50).norm();
}

TEST(MultipleErrorLms, StepAboveTheBoundDiverges) { EXPECT_GT(ErrorGrowth(1.05), 1e6); }

TEST(MultipleErrorLms, StepBelowTheBoundConverges) { EXPECT_LT(ErrorGrowth(0.95), 1e-6); }

TEST(MultipleErrorLms, WrongSignModelMakesTheErrorGrow) {
  const ToneCase c;
  const Eigen::MatrixXd x = Tone(3000, c.w, 1.0, 0.0), d = Tone(3000, c.w, c.amplitude, c.phi);
  auto lms = MakeMultipleErrorLms(Scalar(-c.g), x, TwoTaps());
  const Eigen::MatrixXd y = RunLoop(Scalar(c.g), d, x, *lms);
  EXPECT_GT(y.bottomRows(500).norm(), 100 * y.topRows(500).norm());
}

TEST(MultipleErrorLms, ReportsUnhealthyOnceCoefficientsAreNotFinite) {
  const ToneCase c;
  const Eigen::Index n = 200000;
  const Eigen::MatrixXd x = Tone(n, c.w, 1.0, 0.0), d = Tone(n, c.w, c.amplitude, c.phi);
  auto lms = MakeMultipleErrorLms(Scalar(-c.g), x, TwoTaps());
  Eigen::Index unhealthy_at = -1;
  bool finite_while_healthy = true;
  std::string why;
  RunLoop(Scalar(c.g), d, x, *lms, [&](Eigen::Index k) {
    if (unhealthy_at >= 0) return;
    const bool healthy = lms->Healthy(&why);
    if (!healthy) unhealthy_at = k;
    if (healthy && !CoefficientsOf(*lms).allFinite()) finite_while_healthy = false;
  });
  ASSERT_GE(unhealthy_at, 0) << "never unhealthy";
  EXPECT_TRUE(finite_while_healthy);
  EXPECT_THAT(why, HasSubstr("not finite"));
}

TEST(MultipleErrorLms, LeakageConvergesToTheRegularisedSolution) {
  // w_gamma = -(R + gamma I)^{-1} p with R = g^2/2 [1 cos w; cos w 1], p_i = g A/2 cos(phi + i w).
  const ToneCase c;
  const double gamma = 0.5;
  const Eigen::Index n = 60000;
  const Eigen::MatrixXd x = Tone(n, c.w, 1.0, 0.0), d = Tone(n, c.w, c.amplitude, c.phi);
  MeLmsOptions o = TwoTaps();
  o.leakage = gamma;
  o.mu_fraction = 0.01;
  auto lms = MakeMultipleErrorLms(Scalar(c.g), x, o);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  const Eigen::Index from = n - 10000;  // 1000 periods of the tone (10 samples each)
  RunLoop(Scalar(c.g), d, x, *lms, [&](Eigen::Index k) {
    if (k >= from) mean += CoefficientsOf(*lms);
  });
  mean /= static_cast<double>(n - from);
  Eigen::Matrix2d r;
  r << 1, std::cos(c.w), std::cos(c.w), 1;
  r *= c.g * c.g / 2;
  const Eigen::Vector2d p(c.g * c.amplitude / 2 * std::cos(c.phi),
                          c.g * c.amplitude / 2 * std::cos(c.phi + c.w));
  const Eigen::Vector2d leaky = -(r + gamma * Eigen::Matrix2d::Identity()).ldlt().solve(p);
  EXPECT_TRUE(MatrixNear(mean, leaky, kLeakyTol))
      << mean.transpose() << " vs " << leaky.transpose();
  EXPECT_LT(leaky.norm(), CancellingTaps(c.g, 0, c.w, c.amplitude, c.phi).norm());
}

TEST(MultipleErrorLms, NormalizedConvergesWhateverTheReferenceLevel) {
  const ToneCase c;
  const double level = 1000.0;  // a plain mu chosen for a unit reference would diverge here
  const Eigen::MatrixXd x = Tone(c.n, c.w, level, 0.0), d = Tone(c.n, c.w, c.amplitude, c.phi);
  MeLmsOptions o = TwoTaps();
  o.normalized = true;
  o.normalized_mu = 0.5;
  auto lms = MakeMultipleErrorLms(Scalar(c.g), x, o);
  EXPECT_EQ(lms->mu(), 0.5);
  RunLoop(Scalar(c.g), d, x, *lms);
  EXPECT_TRUE(MatrixNear(CoefficientsOf(*lms) * level,
                         CancellingTaps(c.g, 0, c.w, c.amplitude, c.phi), kExactCancelTol));
}

TEST(MultipleErrorLms, FirstUpdatesFollowEquationSixInTheDocumentedOrder) {
  // Two steps by hand: w(1) = -2 mu sum_l eps_l(0) r_l(0), u(1) = W(1) x-window, w(2) likewise,
  // with r_{lm,rho}(k) = sum_j G_j(l,m) x_rho(k-j). Checks the coefficient order (m r + rho) I + i.
  std::mt19937_64 rng(17);
  const Eigen::Index l_n = 2, m_n = 3, r_n = 2;
  const int taps = 3;
  FirModel plant;
  for (int j = 0; j < 2; ++j) plant.taps.push_back(RandomNormal(l_n, m_n, rng));
  const double mu = 0.01;
  MeLmsOptions o;
  o.taps = taps;
  MultipleErrorLms lms(plant, r_n, o, mu);
  const Eigen::MatrixXd x = RandomNormal(2, r_n, rng), eps = RandomNormal(2, l_n, rng);

  auto filtered = [&](Eigen::Index l, Eigen::Index m, Eigen::Index rho, Eigen::Index k) {
    double s = 0;
    for (Eigen::Index j = 0; j < 2; ++j)
      if (k - j >= 0) s += plant.taps[j](l, m) * x(k - j, rho);
    return s;
  };
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m_n * r_n * taps);
  Eigen::VectorXd u(m_n);
  for (Eigen::Index k = 0; k < 2; ++k) {
    lms.Command(x.row(k).transpose(), u);
    Eigen::VectorXd u_expected = Eigen::VectorXd::Zero(m_n);
    for (Eigen::Index m = 0; m < m_n; ++m)
      for (Eigen::Index rho = 0; rho < r_n; ++rho)
        for (int i = 0; i <= k; ++i) u_expected(m) += w((m * r_n + rho) * taps + i) * x(k - i, rho);
    EXPECT_TRUE(MatrixNear(u, u_expected, 1e-15)) << "step " << k;
    lms.Observe(eps.row(k).transpose(), u);
    for (Eigen::Index m = 0; m < m_n; ++m)
      for (Eigen::Index rho = 0; rho < r_n; ++rho)
        for (int i = 0; i < taps; ++i)
          for (Eigen::Index l = 0; l < l_n; ++l)
            w((m * r_n + rho) * taps + i) -= 2 * mu * eps(k, l) * filtered(l, m, rho, k - i);
    EXPECT_TRUE(MatrixNear(CoefficientsOf(lms), w, 1e-15)) << "step " << k;
  }
}

TEST(MultipleErrorLms, FrozenKeepsTheCoefficients) {
  const ToneCase c;
  const Eigen::MatrixXd x = Tone(500, c.w, 1.0, 0.0), d = Tone(500, c.w, c.amplitude, c.phi);
  auto lms = MakeMultipleErrorLms(Scalar(c.g), x, TwoTaps());
  RunLoop(Scalar(c.g), d.topRows(100), x.topRows(100), *lms);
  const Eigen::VectorXd before = CoefficientsOf(*lms);
  lms->Freeze(true);
  RunLoop(Scalar(c.g), d, x, *lms);
  EXPECT_TRUE(MatrixNear(CoefficientsOf(*lms), before, 0.0));
  EXPECT_GT(before.norm(), 0.0);
}

TEST(MakeMultipleErrorLms, StepIsTheFractionOfTheEigenvalueBound) {
  std::mt19937_64 rng(8);
  const Eigen::MatrixXd x = RandomNormal(4000, 1, rng);
  const FirModel plant = Scalar(2.0, 1);
  MeLmsOptions o;
  o.taps = 8;
  o.mu_fraction = 0.25;
  auto lms = MakeMultipleErrorLms(plant, x, o);
  const LmsStepBound b = EstimateLmsStepBound(plant, x, 8);
  EXPECT_DOUBLE_EQ(lms->mu(), 0.25 * b.mu_max_eigen);
  const std::string text = lms->Describe();
  EXPECT_THAT(text, HasSubstr("melms"));
  EXPECT_THAT(text, HasSubstr("1/lambda_max"));
  EXPECT_THAT(text, HasSubstr("I = 8"));
  o.mu = 1e-3;
  EXPECT_EQ(MakeMultipleErrorLms(plant, x, o)->mu(), 1e-3);
}

TEST(MeLmsOptions, InvalidOptionsNameTheOption) {
  struct Case {
    std::function<void(MeLmsOptions&)> set;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](MeLmsOptions& o) { o.taps = 0; }, "taps must be >= 1"},
      {[](MeLmsOptions& o) { o.mu = -1; }, "mu must be >= 0"},
      {[](MeLmsOptions& o) { o.mu_fraction = 1.0; }, "mu_fraction must be in (0, 1)"},
      {[](MeLmsOptions& o) { o.leakage = -0.1; }, "leakage must be >= 0"},
      {[](MeLmsOptions& o) { o.normalized_mu = 2.0; }, "normalized_mu must be in (0, 2)"},
      {[](MeLmsOptions& o) { o.delta = 0.0; }, "delta must be > 0"},
      {[](MeLmsOptions& o) { o.bound_samples = 0; }, "bound_samples must be >= 1"},
      {[](MeLmsOptions& o) {
         o.mu = 1.0;
         o.leakage = 0.5;
       },
       "2 mu leakage must be < 1"},
  };
  for (const Case& c : cases) {
    MeLmsOptions o;
    c.set(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << c.expected;
    EXPECT_THAT(why, HasSubstr(c.expected));
    EXPECT_THAT(why, HasSubstr("melms option"));
    try {
      o.Validate();
      ADD_FAILURE() << "no throw for " << c.expected;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    }
  }
  std::string why;
  EXPECT_TRUE(MeLmsOptions{}.IsValid(&why)) << why;
}

TEST(MultipleErrorLms, ConstructorRejectsBadStepReferencesAndModel) {
  const FirModel plant = Scalar(1.0);
  EXPECT_THROW(MultipleErrorLms(plant, 1, MeLmsOptions{}, 0.0), Error);
  EXPECT_THROW(MultipleErrorLms(plant, 0, MeLmsOptions{}, 1e-3), Error);
  MeLmsOptions normalized;
  normalized.normalized = true;
  EXPECT_THROW(MultipleErrorLms(plant, 1, normalized, 2.5), Error);
  FirModel ragged = Scalar(1.0, 1);
  ragged.taps[1] = Eigen::MatrixXd::Zero(2, 1);
  ExpectErrorNaming([&] { MultipleErrorLms(ragged, 1, MeLmsOptions{}, 1e-3); }, ErrorKind::kInput,
                    "tap 1");
}

}  // namespace
}  // namespace vibiso
