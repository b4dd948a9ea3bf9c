#include "vibiso/ident/validation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using ::testing::HasSubstr;
using testing::RandomNormal;
using testing::RandomStableArx;

// A perfect model on noise-free data: the prediction error is rounding in the recursion
// (~1e-15 relative per step over a few thousand steps of a stable model), so the fit is 100 %
// to ~1e-12 percentage points; 1e-9 leaves a margin.
constexpr double kPerfectFitTolPct = 1e-9;
// Closed-form fit percentages with noise use population standard deviations; over N = 20000
// samples the ratio sigma_e / sigma_y has a sampling error of ~0.3 / sqrt(N) (0.2 percentage
// points); 1 percentage point is ~5 of those.
constexpr double kClosedFormFitTolPct = 1.0;
// Exact arithmetic cases (a prediction that is a scaled copy of y about its mean).
constexpr double kValidationExactTol = 1e-12;
// AR(1) with coefficient 0.5: r(1) = 0.5 with a sampling SD of ~sqrt((1 - 0.25) / N) = 0.012 for
// N = 5000; 0.05 is ~4 of those.
constexpr double kAr1LagOneTol = 0.05;
// Mean of 200 chi-squared(25) values: SD sqrt(50 / 200) = 0.5; 2 is 4 SD.
constexpr double kLjungBoxMeanTol = 2.0;
// Wilson-Hilferty approximation of the chi-squared 99 % point: within 0.21 % of the exact
// quantile for 2 .. 200 d.o.f. (0.20 % at 5, 0.05 % at 25); 3e-3 relative.
constexpr double kChiSquaredTol = 3e-3;

// Stable discrete state space with spectral radius `radius`.
StateSpace RandomStableStateSpace(Eigen::Index n, Eigen::Index m, Eigen::Index q, double radius,
                                  std::mt19937_64& rng) {
  StateSpace ss;
  ss.A = RandomNormal(n, n, rng);
  ss.A *= radius / ss.A.eigenvalues().cwiseAbs().maxCoeff();
  ss.B = RandomNormal(n, m, rng);
  ss.C = RandomNormal(q, n, rng);
  ss.D = 0.1 * RandomNormal(q, m, rng);
  ss.dt = 1e-3;
  return ss;
}

// y(k) = C x + D u, x(k+1) = A x + B u + w(k) (w: n x N, may be empty), written out here
// independently of vibiso's simulation code.
Eigen::MatrixXd ValidationSimulate(const StateSpace& ss, const Eigen::MatrixXd& u,
                                   Eigen::VectorXd x,
                                   const Eigen::MatrixXd& w = Eigen::MatrixXd()) {
  Eigen::MatrixXd y(u.rows(), ss.C.rows());
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    y.row(k) = (ss.C * x + ss.D * u.row(k).transpose()).transpose();
    x = ss.A * x + ss.B * u.row(k).transpose();
    if (w.size() > 0) x += w.col(k);
  }
  return y;
}

double PopulationSd(const Eigen::VectorXd& x) {
  return std::sqrt((x.array() - x.mean()).square().mean());
}

// ---------------------------------------------------------------------------------------------
// FitPercent

TEST(FitPercent, PerfectPredictionIs100AndTheMeanIs0) {
  std::mt19937_64 rng(1);
  const Eigen::MatrixXd y = RandomNormal(500, 3, rng);
  const Eigen::VectorXd perfect = FitPercent(y, y);
  const Eigen::MatrixXd mean = y.colwise().mean().replicate(500, 1);
  const Eigen::VectorXd zero = FitPercent(y, mean);
  for (Eigen::Index c = 0; c < 3; ++c) {
    EXPECT_EQ(perfect(c), 100.0);
    EXPECT_NEAR(zero(c), 0.0, kValidationExactTol);
  }
}

TEST(FitPercent, HalfwayPredictionScoresFifty) {
  // yhat = mean + 0.5 (y - mean): ||y - yhat|| = 0.5 ||y - mean||, so fit = 50 % exactly.
  std::mt19937_64 rng(2);
  const Eigen::MatrixXd y = RandomNormal(300, 2, rng);
  const Eigen::MatrixXd mean = y.colwise().mean().replicate(300, 1);
  const Eigen::VectorXd fit = FitPercent(y, mean + 0.5 * (y - mean));
  EXPECT_NEAR(fit(0), 50.0, kValidationExactTol);
  EXPECT_NEAR(fit(1), 50.0, kValidationExactTol);
  // Worse than the mean is negative: yhat = mean - (y - mean) scores 100 (1 - 2) = -100.
  EXPECT_NEAR(FitPercent(y, mean - (y - mean))(0), -100.0, kValidationExactTol);
}

TEST(FitPercent, ConstantChannelIsNaN) {
  Eigen::MatrixXd y(100, 2);
  y.col(0).setConstant(3.0);
  y.col(1).setLinSpaced(100, 0.0, 1.0);
  const Eigen::VectorXd fit = FitPercent(y, y);
  EXPECT_TRUE(std::isnan(fit(0)));
  EXPECT_EQ(fit(1), 100.0);
}

TEST(FitPercent, RejectsShapeMismatchAndEmptyInput) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Ones(10, 2), b = Eigen::MatrixXd::Ones(10, 3);
  ExpectErrorNaming([&] { FitPercent(a, b); }, ErrorKind::kInput, "10 x 3");
  const Eigen::MatrixXd empty(0, 2);
  EXPECT_THROW(FitPercent(empty, empty), Error);
}

// ---------------------------------------------------------------------------------------------
// ResidualWhiteness

TEST(ResidualWhiteness, WhiteNoiseIsWhiteAtTwentyFiveLagsForACheckedSeed) {
  std::mt19937_64 rng(12345);  // checked: all three channels have <= 2 lags outside the band
  const Eigen::MatrixXd e = RandomNormal(5000, 3, rng);
  const Whiteness w = ResidualWhiteness(e, 25);
  EXPECT_EQ(w.lags, 25);
  EXPECT_DOUBLE_EQ(w.band, 2.576 / std::sqrt(5000.0));
  for (Eigen::Index c = 0; c < 3; ++c) {
    EXPECT_TRUE(w.white[c]) << c << ": " << w.outside(c) << " lags outside";
    EXPECT_LT(w.max_abs(c), 1.5 * w.band) << c;
  }
}

TEST(ResidualWhiteness, WhiteNoiseIsRarelyFlaggedOverManySeeds) {
  // Per channel, P(more than ceil(0.25) + 1 = 2 of 25 independent lags outside a 99 % band)
  // = P(Binomial(25, 0.01) > 2) = 0.002, and P(Q > 99 % point) = 0.01: about 2.4 flags expected
  // in 200 channels; more than 8 has probability ~1e-3 (Poisson).
  int flagged = 0;
  double q_sum = 0.0;
  for (int seed = 0; seed < 50; ++seed) {
    std::mt19937_64 rng(500 + seed);
    const Whiteness w = ResidualWhiteness(RandomNormal(2000, 4, rng), 25);
    for (bool white : w.white) flagged += white ? 0 : 1;
    q_sum += w.ljung_box.sum();
  }
  EXPECT_LE(flagged, 8);
  // Q is chi-squared(25) for white noise: mean 25, SD of the mean over 200 channels 0.5.
  EXPECT_NEAR(q_sum / 200.0, 25.0, kLjungBoxMeanTol);
}

TEST(ResidualWhiteness, LimitIsTheChiSquared99PercentPoint) {
  // Exact quantiles from tests/ident/reference/validation_chi2_quantiles.py (run it with
  // python3; equal to scipy.stats.chi2.ppf(0.99, d)): 44.3141 at d = 25, 15.0863 at d = 5.
  EXPECT_NEAR(ResidualWhiteness(Eigen::MatrixXd::Ones(100, 1), 25).ljung_box_limit, 44.3141,
              kChiSquaredTol * 44.3141);
  EXPECT_NEAR(ResidualWhiteness(Eigen::MatrixXd::Ones(100, 1), 5).ljung_box_limit, 15.0863,
              kChiSquaredTol * 15.0863);
}

TEST(ResidualWhiteness, FlagsAr1ResidualWithCoefficientOneHalf) {
  std::mt19937_64 rng(7);
  const Eigen::MatrixXd v = RandomNormal(5000, 1, rng);
  Eigen::MatrixXd e(5000, 1);
  e(0, 0) = v(0, 0);
  for (Eigen::Index k = 1; k < 5000; ++k) e(k, 0) = 0.5 * e(k - 1, 0) + v(k, 0);
  const Whiteness w = ResidualWhiteness(e, 25);
  EXPECT_FALSE(w.white[0]);
  // r(tau) = 0.5^tau: lags 1 .. 4 exceed the band 0.036 (0.5^4 = 0.0625, 0.5^5 = 0.031).
  EXPECT_GE(w.outside(0), 4);
  EXPECT_NEAR(w.max_abs(0), 0.5, kAr1LagOneTol);
}

TEST(ResidualWhiteness, ZeroResidualIsWhite) {
  const Whiteness w = ResidualWhiteness(Eigen::MatrixXd::Zero(100, 2), 10);
  EXPECT_TRUE(w.white[0]);
  EXPECT_TRUE(w.white[1]);
  EXPECT_EQ(w.max_abs(0), 0.0);
}

TEST(ResidualWhiteness, RejectsLagsOutsideOneToN) {
  const Eigen::MatrixXd e = Eigen::MatrixXd::Ones(50, 1);
  for (int lags : {0, -1, 50, 51}) {
    ExpectErrorNaming([&] { ResidualWhiteness(e, lags); }, ErrorKind::kUsage, "whiteness_lags");
  }
}

// ---------------------------------------------------------------------------------------------
// ValidateArx

TEST(ValidateArx, PerfectModelOnNoiseFreeDataFits100PercentBothWays) {
  std::mt19937_64 rng(21);
  const ArxModel model = RandomStableArx(3, 2, 2, 0.9, rng);
  const Eigen::MatrixXd u = RandomNormal(3000, 2, rng);
  const Eigen::MatrixXd y = SimulateArx(model, u);
  const Validation v = ValidateArx(model, y, u);
  EXPECT_EQ(v.first_sample, 3);
  for (Eigen::Index c = 0; c < 2; ++c) {
    EXPECT_NEAR(v.one_step_fit_pct(c), 100.0, kPerfectFitTolPct) << c;
    EXPECT_NEAR(v.free_run_fit_pct(c), 100.0, kPerfectFitTolPct) << c;
  }
  EXPECT_EQ(v.whiteness.lags, 25);
}

TEST(ValidateArx, NotesNameThePredictionAndTheInitialCondition) {
  std::mt19937_64 rng(22);
  const ArxModel model = RandomStableArx(4, 1, 1, 0.8, rng);
  const Eigen::MatrixXd u = RandomNormal(400, 1, rng);
  const Validation v = ValidateArx(model, SimulateArx(model, u), u);
  EXPECT_THAT(v.one_step_note, HasSubstr("one-step"));
  EXPECT_THAT(v.free_run_note, HasSubstr("free-run"));
  EXPECT_THAT(v.free_run_note, HasSubstr("initial condition"));
  EXPECT_THAT(v.free_run_note, HasSubstr("first p = 4 samples"));
  EXPECT_THAT(v.free_run_note, HasSubstr("k = 4 .. 399"));
}

TEST(ValidateArx, ArModelWithoutInputsFits100PercentFromItsFirstSamples) {
  // y(k) = 2 r cos(w) y(k-1) - r^2 y(k-2): a slowly decaying oscillation from y(0), y(1). The
  // free run only reproduces it if it is seeded with the measured first p samples.
  const double r = 0.999, w = 0.3;
  ArxModel model;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, 2.0 * r * std::cos(w)),
                 Eigen::MatrixXd::Constant(1, 1, -r * r)};
  Eigen::MatrixXd y(2000, 1);
  y(0, 0) = 1.0;
  y(1, 0) = 0.2;
  for (Eigen::Index k = 2; k < 2000; ++k) {
    y(k, 0) = model.alpha[0](0, 0) * y(k - 1, 0) + model.alpha[1](0, 0) * y(k - 2, 0);
  }
  const Eigen::MatrixXd u(2000, 0);
  const Validation v = ValidateArx(model, y, u);
  EXPECT_NEAR(v.one_step_fit_pct(0), 100.0, kPerfectFitTolPct);
  EXPECT_NEAR(v.free_run_fit_pct(0), 100.0, kPerfectFitTolPct);
  EXPECT_THAT(v.free_run_note, HasSubstr("no inputs"));
  // The same with the inputs given as p matrices 1 x 0.
  model.beta.assign(2, Eigen::MatrixXd(1, 0));
  EXPECT_NEAR(ValidateArx(model, y, u).free_run_fit_pct(0), 100.0, kPerfectFitTolPct);
}

TEST(ValidateArx, OutputNoiseGivesClosedFormFitPercentages) {
  // SISO ARX, white input, white output noise e of SD sigma_e added to the simulated output.
  // Free run (true model): y - yhat -> e after the seed transient, so
  //   fit = 100 (1 - sigma_e / sigma_y),  sigma_y^2 = var(y_true) + sigma_e^2.
  // One-step: the ARX residual of y_true + e is e(k) - sum alpha_i e(k-i), of SD
  //   sigma_e sqrt(1 + sum alpha_i^2), so fit = 100 (1 - sigma_e sqrt(1 + sum alpha_i^2) /
  //   sigma_y).
  ArxModel model;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, 1.2), Eigen::MatrixXd::Constant(1, 1, -0.5)};
  model.beta = {Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 0.4)};
  std::mt19937_64 rng(31);
  const Eigen::Index n = 20000;
  const Eigen::MatrixXd u = RandomNormal(n, 1, rng);
  const Eigen::MatrixXd y_true = SimulateArx(model, u);
  const double sigma_e = 0.5;
  const Eigen::MatrixXd y = y_true + sigma_e * RandomNormal(n, 1, rng);
  const double sd_true = PopulationSd(y_true.col(0));
  const double sigma_y = std::sqrt(sd_true * sd_true + sigma_e * sigma_e);
  const Validation v = ValidateArx(model, y, u);
  EXPECT_NEAR(v.free_run_fit_pct(0), 100.0 * (1.0 - sigma_e / sigma_y), kClosedFormFitTolPct);
  const double ma = std::sqrt(1.0 + 1.2 * 1.2 + 0.5 * 0.5);
  EXPECT_NEAR(v.one_step_fit_pct(0), 100.0 * (1.0 - sigma_e * ma / sigma_y), kClosedFormFitTolPct);
  // That residual is an MA(2), not white: r(1) = (-1.2 - 1.2 x 0.5) / 2.69 = -0.67 and
  // r(2) = 0.5 / 2.69 = 0.19; only those two lags are outside the band, which the lag count
  // allows, so it is the Ljung-Box Q (~ N 0.48) that flags it.
  EXPECT_EQ(v.whiteness.outside(0), 2);
  EXPECT_NEAR(v.whiteness.max_abs(0), 1.8 / 2.69, kAr1LagOneTol);
  EXPECT_GT(v.whiteness.ljung_box(0), 100.0 * v.whiteness.ljung_box_limit);
  EXPECT_FALSE(v.whiteness.white[0]);
}

TEST(ValidateArx, EquationErrorResidualIsWhite) {
  // Noise entering as e(k) in eq. (9) itself: the one-step residual of the true model is e.
  ArxModel model;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, 0.7)};
  model.beta = {Eigen::MatrixXd::Constant(1, 1, 1.0)};
  std::mt19937_64 rng(41);
  const Eigen::Index n = 5000;
  const Eigen::MatrixXd u = RandomNormal(n, 1, rng), e = RandomNormal(n, 1, rng);
  Eigen::MatrixXd y(n, 1);
  y(0, 0) = e(0, 0);
  for (Eigen::Index k = 1; k < n; ++k) y(k, 0) = 0.7 * y(k - 1, 0) + u(k - 1, 0) + e(k, 0);
  const Validation v = ValidateArx(model, y, u);
  EXPECT_TRUE(v.whiteness.white[0]) << v.whiteness.outside(0) << " lags outside";
}

TEST(ValidateArx, RejectsDataThatDoesNotFitTheModel) {
  std::mt19937_64 rng(23);
  const ArxModel model = RandomStableArx(2, 2, 1, 0.8, rng);
  const Eigen::MatrixXd u = RandomNormal(100, 1, rng);
  const Eigen::MatrixXd y = SimulateArx(model, u);
  const auto kind_of = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::kOutput;  // "no throw" marker
  };
  EXPECT_EQ(kind_of([&] { ValidateArx(model, y.leftCols(1), u); }), ErrorKind::kInput);
  EXPECT_EQ(kind_of([&] { ValidateArx(model, y, RandomNormal(100, 2, rng)); }), ErrorKind::kInput);
  EXPECT_EQ(kind_of([&] { ValidateArx(model, y, u.topRows(99)); }), ErrorKind::kInput);
  EXPECT_EQ(kind_of([&] { ValidateArx(model, y, u, 98); }), ErrorKind::kUsage);
  Eigen::MatrixXd bad = y;
  bad(50, 1) = std::nan("");
  EXPECT_EQ(kind_of([&] { ValidateArx(model, bad, u); }), ErrorKind::kInput);
}

// ---------------------------------------------------------------------------------------------
// ValidateStateSpace

TEST(ValidateStateSpace, PerfectModelOnNoiseFreeDataFits100PercentBothWays) {
  std::mt19937_64 rng(51);
  const StateSpace ss = RandomStableStateSpace(4, 2, 2, 0.9, rng);
  const Eigen::MatrixXd u = RandomNormal(2000, 2, rng);
  const Eigen::MatrixXd y = ValidationSimulate(ss, u, Eigen::VectorXd::Zero(4));
  const Eigen::MatrixXd K = 0.1 * RandomNormal(4, 2, rng);  // any gain: zero innovation
  const Validation v = ValidateStateSpace(ss, K, y, u);
  EXPECT_EQ(v.first_sample, 0);
  for (Eigen::Index c = 0; c < 2; ++c) {
    EXPECT_NEAR(v.one_step_fit_pct(c), 100.0, kPerfectFitTolPct) << c;
    EXPECT_NEAR(v.free_run_fit_pct(c), 100.0, kPerfectFitTolPct) << c;
  }
}

TEST(ValidateStateSpace, FreeRunRecoversANonzeroInitialStateByLeastSquares) {
  std::mt19937_64 rng(52);
  const StateSpace ss = RandomStableStateSpace(5, 1, 2, 0.95, rng);
  const Eigen::MatrixXd u = RandomNormal(1500, 1, rng);
  const Eigen::VectorXd x0 = 3.0 * RandomNormal(5, 1, rng);
  const Eigen::MatrixXd y = ValidationSimulate(ss, u, x0);
  const Validation v = ValidateStateSpace(ss, Eigen::MatrixXd(), y, u);
  EXPECT_NEAR(v.free_run_fit_pct(0), 100.0, kPerfectFitTolPct);
  EXPECT_NEAR(v.free_run_fit_pct(1), 100.0, kPerfectFitTolPct);
  EXPECT_THAT(v.free_run_note, HasSubstr("first M = min(N, 10 n) = 50 samples"));
  EXPECT_THAT(v.free_run_note, HasSubstr("x(0)"));
  // Without K the one-step prediction is the free run.
  EXPECT_EQ(v.one_step_fit_pct, v.free_run_fit_pct);
  EXPECT_THAT(v.one_step_note, HasSubstr("K empty"));
}

TEST(ValidateStateSpace, ObserverStartedAtZeroRecoversFromANonzeroInitialState) {
  // One-step from xhat(0) = 0 with A - K C deadbeat-ish stable: the start-up error decays, so the
  // fit is high but below 100 %, and the note says where the observer started.
  std::mt19937_64 rng(53);
  const StateSpace ss = RandomStableStateSpace(3, 1, 3, 0.9, rng);
  const Eigen::MatrixXd u = RandomNormal(1000, 1, rng);
  const Eigen::MatrixXd y = ValidationSimulate(ss, u, Eigen::VectorXd::Constant(3, 5.0));
  // C is 3 x 3 (invertible): K = A C^-1 makes A - K C = 0, the state is known after one sample.
  const Eigen::MatrixXd K = ss.A * ss.C.inverse();
  const Validation v = ValidateStateSpace(ss, K, y, u);
  EXPECT_THAT(v.one_step_note, HasSubstr("xhat(0) = 0"));
  for (Eigen::Index c = 0; c < 3; ++c) {
    EXPECT_LT(v.one_step_fit_pct(c), 100.0 - 1e-6) << c;  // sample 0 is mispredicted
    EXPECT_GT(v.one_step_fit_pct(c), 50.0) << c;
    EXPECT_NEAR(v.free_run_fit_pct(c), 100.0, kPerfectFitTolPct) << c;
  }
}

TEST(ValidateStateSpace, KalmanPredictorBeatsFreeRunAndHasWhiteInnovations) {
  // x(k+1) = A x + B u + w, y = C x + v: the steady-state Kalman predictor's innovations are
  // white (the orthogonality principle), and it predicts better than the free run, which sees
  // none of the process noise.
  std::mt19937_64 rng(54);
  const StateSpace ss = RandomStableStateSpace(2, 1, 1, 0.97, rng);
  const Eigen::Index n = 8000;
  const double q_w = 0.5, r_v = 0.1;
  const Eigen::MatrixXd u = RandomNormal(n, 1, rng);
  const Eigen::MatrixXd w = std::sqrt(q_w) * RandomNormal(2, n, rng);
  const Eigen::MatrixXd y = ValidationSimulate(ss, u, Eigen::VectorXd::Zero(2), w) +
                            std::sqrt(r_v) * RandomNormal(n, 1, rng);
  // Predictor-form Riccati iteration to its fixed point.
  Eigen::MatrixXd p = Eigen::MatrixXd::Identity(2, 2), K;
  const Eigen::MatrixXd qm = q_w * Eigen::MatrixXd::Identity(2, 2);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::MatrixXd s = ss.C * p * ss.C.transpose() + Eigen::MatrixXd::Constant(1, 1, r_v);
    K = ss.A * p * ss.C.transpose() * s.inverse();
    p = ss.A * p * ss.A.transpose() + qm - K * s * K.transpose();
  }
  const Validation v = ValidateStateSpace(ss, K, y, u);
  EXPECT_GT(v.one_step_fit_pct(0), v.free_run_fit_pct(0) + 5.0);
  EXPECT_TRUE(v.whiteness.white[0]) << v.whiteness.outside(0) << " lags outside";
  // The free-run error is coloured (it is the plant's response to w).
  EXPECT_FALSE(ValidateStateSpace(ss, Eigen::MatrixXd(), y, u).whiteness.white[0]);
}

TEST(ValidateStateSpace, OutputNoiseGivesClosedFormFreeRunFit) {
  std::mt19937_64 rng(55);
  const StateSpace ss = RandomStableStateSpace(4, 2, 2, 0.9, rng);
  const Eigen::Index n = 20000;
  const Eigen::MatrixXd u = RandomNormal(n, 2, rng);
  const Eigen::MatrixXd y_true = ValidationSimulate(ss, u, Eigen::VectorXd::Zero(4));
  const double sigma_e = 0.4;
  const Eigen::MatrixXd y = y_true + sigma_e * RandomNormal(n, 2, rng);
  const Validation v = ValidateStateSpace(ss, Eigen::MatrixXd(), y, u);
  for (Eigen::Index c = 0; c < 2; ++c) {
    const double sd_true = PopulationSd(y_true.col(c));
    const double sigma_y = std::sqrt(sd_true * sd_true + sigma_e * sigma_e);
    EXPECT_NEAR(v.free_run_fit_pct(c), 100.0 * (1.0 - sigma_e / sigma_y), kClosedFormFitTolPct)
        << c;
  }
}

TEST(ValidateStateSpace, RejectsContinuousModelAndMisshapenGain) {
  std::mt19937_64 rng(56);
  StateSpace ss = RandomStableStateSpace(3, 1, 2, 0.9, rng);
  const Eigen::MatrixXd u = RandomNormal(100, 1, rng);
  const Eigen::MatrixXd y = ValidationSimulate(ss, u, Eigen::VectorXd::Zero(3));
  ExpectErrorNaming([&] { ValidateStateSpace(ss, Eigen::MatrixXd::Zero(2, 3), y, u); },
                    ErrorKind::kInput, "K is 2 x 3, expected 3 x 2");
  EXPECT_THROW(ValidateStateSpace(ss, Eigen::MatrixXd(), y.leftCols(1), u), Error);
  ss.dt = 0.0;
  ExpectErrorNaming([&] { ValidateStateSpace(ss, Eigen::MatrixXd(), y, u); }, ErrorKind::kUsage,
                    "continuous");
}

}  // namespace
}  // namespace vibiso
