#include "vibiso/ident/arx.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::MatrixNear;
using testing::RandomNormal;
using testing::RandomStableArx;

// Noise-free data, Cholesky of the equilibrated Gram: error ~ eps cond(Phi)^2; the test asserts
// cond(Phi) < 300 for its data, so 1e-10 relative leaves a margin of ~10 over eps * 9e4.
constexpr double kNoiseFreeTol = 1e-10;
// Normal equations solved in double: Phi^T e is zero to ~eps * cond(Gram) relative to |Phi||e|.
constexpr double kOrthogonalityTol = 1e-9;
// Closed-form 2x2 Cramer solution vs the library: both O(eps) on well-conditioned data.
constexpr double kCramerTol = 1e-11;
// Simulated data is reproduced by the ARX recursion up to rounding in the recursion itself.
constexpr double kSimulationTol = 1e-10;
// Sums of undamped tones satisfy an AR recursion exactly; cond(Phi) < 100 on this data (asserted),
// so the normal equations lose ~eps cond^2 ~ 1e-12: 1e-9 leaves a wide margin and still fails for
// any wrong coefficient.
constexpr double kArExactTol = 1e-9;

struct Data {
  Eigen::MatrixXd y, u;
};

Data NoiseFree(const ArxModel& model, Eigen::Index n, std::mt19937_64& rng) {
  Data d;
  d.u = RandomNormal(n, model.inputs(), rng);
  d.y = SimulateArx(model, d.u);
  return d;
}

// Data driven by a smooth input, a 0.9995 first-order low-pass of white noise: cond(Phi) > 1e3.
Data SmoothlyDriven(const ArxModel& model, Eigen::Index n, std::mt19937_64& rng) {
  Data d;
  d.u = RandomNormal(n, model.inputs(), rng);
  for (Eigen::Index k = 1; k < n; ++k) d.u.row(k) = 0.9995 * d.u.row(k - 1) + 0.01 * d.u.row(k);
  d.y = SimulateArx(model, d.u);
  return d;
}

// Options for a fit of the given order with the given solver, the rest at their defaults.
ArxOptions ArxOptionsOfOrder(int order, ArxSolver solver = ArxSolver::kAuto) {
  ArxOptions opt;
  opt.order = order;
  opt.solver = solver;
  return opt;
}

double MaxRelError(const ArxModel& a, const ArxModel& b) {
  double worst = 0.0;
  for (int i = 0; i < b.order(); ++i) {
    worst = std::max(worst, (a.alpha[i] - b.alpha[i]).norm() / std::max(1e-300, b.alpha[i].norm()));
    worst = std::max(worst, (a.beta[i] - b.beta[i]).norm() / std::max(1e-300, b.beta[i].norm()));
  }
  return worst;
}

TEST(ArxFit, RecoversNoiseFreeMimoCoefficients) {
  std::mt19937_64 rng(11);
  const ArxModel truth = RandomStableArx(4, 3, 2, 0.9, rng);
  const Data d = NoiseFree(truth, 3000, rng);
  ArxOptions opt = ArxOptionsOfOrder(4, ArxSolver::kCholesky);
  opt.block_rows = 97;  // not a divisor of N - p: exercises the partial last block
  const ArxFit fit = FitArx(d.y, d.u, 1e-3, opt);
  ASSERT_LT(fit.condition, 300.0);
  EXPECT_LT(MaxRelError(fit.model, truth), kNoiseFreeTol);
  EXPECT_LT(fit.residual_rms.maxCoeff(), kNoiseFreeTol * d.y.norm() / std::sqrt(3000.0));
  EXPECT_EQ(fit.equations, 2996);
  EXPECT_EQ(fit.solver_used, ArxSolver::kCholesky);
  EXPECT_EQ(fit.model.dt, 1e-3);
}

TEST(ArxFit, InputDelayAndOrderFixTheOtherBetasAtZero) {
  // arx(na = 3, nb = 2, nk = 4): beta_4, beta_5 estimated, the rest 0; alpha_4, alpha_5 = 0.
  std::mt19937_64 rng(19);
  ArxModel truth = RandomStableArx(5, 2, 2, 0.85, rng);
  for (int i = 3; i < 5; ++i) truth.alpha[i].setZero();
  for (int i = 0; i < 3; ++i) truth.beta[i].setZero();
  const Data d = NoiseFree(truth, 2000, rng);
  ArxOptions opt = ArxOptionsOfOrder(3);
  opt.input_order = 2;
  opt.input_delay = 4;
  const ArxFit fit = FitArx(d.y, d.u, 1e-3, opt);
  ASSERT_EQ(fit.model.order(), 5);  // max(na, nk + nb - 1)
  EXPECT_LT(MaxRelError(fit.model, truth), kNoiseFreeTol);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(fit.model.beta[i].norm(), 0.0) << i;
  for (int i = 3; i < 5; ++i) EXPECT_EQ(fit.model.alpha[i].norm(), 0.0) << i;
  opt.input_delay = 0;
  ExpectErrorNaming([&] { FitArx(d.y, d.u, 1e-3, opt); }, ErrorKind::kUsage, "delay (nk) >= 1");
}

TEST(ArxFit, QrSolverRecoversNoiseFreeMimoCoefficients) {
  std::mt19937_64 rng(12);
  const ArxModel truth = RandomStableArx(3, 2, 3, 0.85, rng);
  const Data d = NoiseFree(truth, 2000, rng);
  ArxOptions opt = ArxOptionsOfOrder(3, ArxSolver::kQr);
  const ArxFit fit = FitArx(d.y, d.u, 0.0, opt);
  EXPECT_LT(MaxRelError(fit.model, truth), kNoiseFreeTol);
}

// Smooth input makes cond(Phi) > 1e3: the normal equations lose ~cond^2 * eps ~ 1e-10 (measured
// 7e-10), QR only ~cond * eps (measured 2e-13).
TEST(ArxFit, QrIsMoreAccurateThanCholeskyOnPoorlyConditionedData) {
  std::mt19937_64 rng(13);
  const ArxModel truth = RandomStableArx(3, 2, 2, 0.9, rng);
  const Data d = SmoothlyDriven(truth, 4000, rng);
  ArxOptions opt = ArxOptionsOfOrder(3, ArxSolver::kCholesky);
  opt.min_rcond = 0.0;
  const ArxFit chol = FitArx(d.y, d.u, 0.0, opt);
  opt.solver = ArxSolver::kQr;
  const ArxFit qr = FitArx(d.y, d.u, 0.0, opt);
  ASSERT_GT(qr.condition, 1e3);
  const double chol_err = MaxRelError(chol.model, truth), qr_err = MaxRelError(qr.model, truth);
  EXPECT_LT(100.0 * qr_err, chol_err);
  EXPECT_LT(qr_err, 1e-11);
}

TEST(ArxFit, AutoSolverFallsBackToQrWhenGramIsPoorlyConditioned) {
  std::mt19937_64 rng(19);
  const ArxModel truth = RandomStableArx(2, 2, 2, 0.9, rng);
  const Data d = SmoothlyDriven(truth, 3000, rng);
  ArxOptions opt = ArxOptionsOfOrder(2);
  opt.min_rcond = 1e-4;  // artificially strict: this data's Gram has rcond ~1e-6
  opt.solver = ArxSolver::kCholesky;
  EXPECT_THROW(FitArx(d.y, d.u, 0.0, opt), Error);
  opt.solver = ArxSolver::kAuto;
  const ArxFit fit = FitArx(d.y, d.u, 0.0, opt);
  EXPECT_EQ(fit.solver_used, ArxSolver::kQr);
  EXPECT_LT(MaxRelError(fit.model, truth), kNoiseFreeTol);
}

TEST(ArxFit, LeastSquaresResidualIsOrthogonalToRegressor) {
  std::mt19937_64 rng(14);
  const ArxModel truth = RandomStableArx(2, 2, 2, 0.8, rng);
  Data d = NoiseFree(truth, 1500, rng);
  d.y += 0.3 * RandomNormal(d.y.rows(), d.y.cols(), rng);
  ArxOptions opt = ArxOptionsOfOrder(2);
  const ArxFit fit = FitArx(d.y, d.u, 0.0, opt);
  const Eigen::MatrixXd e = ArxResidual(fit.model, d.y, d.u);
  // Regressor built here row by row, independently of the library's blocked fill.
  const int p = 2;
  Eigen::MatrixXd phi(d.y.rows() - p, 8);
  for (Eigen::Index k = p; k < d.y.rows(); ++k) {
    phi.row(k - p) << d.y.row(k - 1), d.y.row(k - 2), d.u.row(k - 1), d.u.row(k - 2);
  }
  const double scale = phi.norm() * e.norm();
  EXPECT_LT((phi.transpose() * e).cwiseAbs().maxCoeff(), kOrthogonalityTol * scale);
  EXPECT_GT(fit.residual_rms.minCoeff(), 0.2);  // noise is really there
}

TEST(ArxFit, FirstOrderSisoMatchesClosedForm) {
  std::mt19937_64 rng(15);
  const Eigen::Index n = 800;
  Eigen::MatrixXd u = RandomNormal(n, 1, rng), y(n, 1);
  const Eigen::MatrixXd noise = RandomNormal(n, 1, rng);
  y(0, 0) = 0.0;
  for (Eigen::Index k = 1; k < n; ++k)
    y(k, 0) = 0.7 * y(k - 1, 0) + 2.0 * u(k - 1, 0) + 0.5 * noise(k, 0);
  // Normal equations [Syy Syu; Syu Suu] [a; b] = [Sy1y; Sy1u], solved by Cramer's rule.
  double syy = 0, syu = 0, suu = 0, sty = 0, stu = 0;
  for (Eigen::Index k = 1; k < n; ++k) {
    const double yp = y(k - 1, 0), up = u(k - 1, 0), t = y(k, 0);
    syy += yp * yp, syu += yp * up, suu += up * up, sty += t * yp, stu += t * up;
  }
  const double det = syy * suu - syu * syu;
  const double a = (sty * suu - syu * stu) / det, b = (syy * stu - syu * sty) / det;
  ArxOptions opt = ArxOptionsOfOrder(1);
  const ArxFit fit = FitArx(y, u, 0.0, opt);
  EXPECT_NEAR(fit.model.alpha[0](0, 0), a, kCramerTol);
  EXPECT_NEAR(fit.model.beta[0](0, 0), b, kCramerTol);
}

TEST(ArxFit, DeadInputIsReportedByName) {
  std::mt19937_64 rng(16);
  const ArxModel truth = RandomStableArx(2, 2, 3, 0.8, rng);
  Data d = NoiseFree(truth, 500, rng);
  d.u.col(2).setZero();
  ArxOptions opt = ArxOptionsOfOrder(2);
  for (ArxSolver s : {ArxSolver::kCholesky, ArxSolver::kQr}) {
    opt.solver = s;
    ExpectErrorNaming([&] { FitArx(d.y, d.u, 0.0, opt); }, ErrorKind::kNumerical,
                      "no excitation on input u3");
  }
}

TEST(ArxFit, OverParameterisedNoiseFreeFitIsRefusedAsSingular) {
  // A first-order plant fitted with order 3 from noise-free data has a non-unique solution.
  std::mt19937_64 rng(17);
  const ArxModel truth = RandomStableArx(1, 1, 1, 0.5, rng);
  const Data d = NoiseFree(truth, 500, rng);
  ArxOptions opt = ArxOptionsOfOrder(3);
  ExpectErrorNaming([&] { FitArx(d.y, d.u, 0.0, opt); }, ErrorKind::kNumerical,
                    "singular regressor");
}

TEST(ArxFit, TooFewSamplesForOrderIsAnInputErrorWithTheNumbers) {
  const Eigen::MatrixXd y = Eigen::MatrixXd::Ones(20, 2), u = Eigen::MatrixXd::Ones(20, 2);
  ArxOptions opt = ArxOptionsOfOrder(5);  // r = 20 regressors, N - p = 15 equations
  ExpectErrorNaming([&] { FitArx(y, u, 0.0, opt); }, ErrorKind::kInput, "N >= 25, got N = 20");
}

TEST(ArxFit, MismatchedLengthsAndNonFiniteValuesAreInputErrors) {
  ArxOptions opt = ArxOptionsOfOrder(1);
  Eigen::MatrixXd y = Eigen::MatrixXd::Ones(50, 1), u = Eigen::MatrixXd::Ones(49, 1);
  EXPECT_THROW(FitArx(y, u, 0.0, opt), Error);
  u = Eigen::MatrixXd::Ones(50, 1);
  u(7, 0) = std::nan("");
  ExpectErrorNaming([&] { FitArx(y, u, 0.0, opt); }, ErrorKind::kInput, "u1 sample 7");
}

// y(k) = sin(w1 k) + 0.5 cos(w2 k + 0.3): the AR(4) polynomial is the product of the tones'
// annihilators (1 - 2 cos(w1) z^-1 + z^-2)(1 - 2 cos(w2) z^-1 + z^-2), written out by hand here.
TEST(ArFit, RecoversAnnihilatorOfTwoTonesWithoutInputs) {
  const double w1 = 0.31, w2 = 1.17;
  const Eigen::Index n = 600;
  Eigen::MatrixXd y(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) y(k, 0) = std::sin(w1 * k) + 0.5 * std::cos(w2 * k + 0.3);
  const double c1 = 2.0 * std::cos(w1), c2 = 2.0 * std::cos(w2);
  // (1 - c1 z^-1 + z^-2)(1 - c2 z^-1 + z^-2) = 1 - (c1 + c2) z^-1 + (2 + c1 c2) z^-2
  //                                           - (c1 + c2) z^-3 + z^-4; alpha_i = -coefficient.
  const double expected[4] = {c1 + c2, -(2.0 + c1 * c2), c1 + c2, -1.0};
  ArxOptions opt = ArxOptionsOfOrder(4);
  const ArxFit fit = FitArx(y, Eigen::MatrixXd(), 0.0, opt);  // 0 x 0: no inputs
  ASSERT_LT(fit.condition, 100.0);
  ASSERT_EQ(fit.model.order(), 4);
  EXPECT_EQ(fit.model.inputs(), 0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(fit.model.alpha[i](0, 0), expected[i], kArExactTol) << "alpha_" << i + 1;
    EXPECT_EQ(fit.model.beta[i].rows(), 1);
    EXPECT_EQ(fit.model.beta[i].cols(), 0);
  }
  EXPECT_LT(fit.residual_rms(0), kArExactTol);
}

// Free response y(k) = C A^k x0 of an undamped 4-state system (two rotations) with q = 2: the
// MIMO AR(2) solves C A^2 = alpha_1 C A + alpha_2 C, i.e. [alpha_1 alpha_2] = C A^2 [C A; C]^-1.
TEST(ArFit, RecoversMimoArFromFreeResponse) {
  std::mt19937_64 rng(21);
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  const double w1 = 0.4, w2 = 1.3;
  a.block<2, 2>(0, 0) << std::cos(w1), std::sin(w1), -std::sin(w1), std::cos(w1);
  a.block<2, 2>(2, 2) << std::cos(w2), std::sin(w2), -std::sin(w2), std::cos(w2);
  const Eigen::MatrixXd c = RandomNormal(2, 4, rng);
  Eigen::Vector4d x = RandomNormal(4, 1, rng);
  const Eigen::Index n = 500;
  Eigen::MatrixXd y(n, 2);
  for (Eigen::Index k = 0; k < n; ++k, x = a * x) y.row(k) = (c * x).transpose();
  Eigen::Matrix4d obs;
  obs << c * a, c;
  const Eigen::MatrixXd expected = c * a * a * obs.inverse();  // 2 x 4 = [alpha_1 alpha_2]
  ArxOptions opt = ArxOptionsOfOrder(2);
  const ArxFit fit = FitArx(y, Eigen::MatrixXd(n, 0), 0.0, opt);
  ASSERT_LT(fit.condition, 100.0);
  EXPECT_TRUE(MatrixNear(fit.model.alpha[0], expected.leftCols(2), kArExactTol));
  EXPECT_TRUE(MatrixNear(fit.model.alpha[1], expected.rightCols(2), kArExactTol));
}

TEST(ArFit, ResidualAndSimulationAcceptModelsWithoutInputs) {
  ArxModel model;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, 1.8), Eigen::MatrixXd::Constant(1, 1, -1.0)};
  model.beta = {Eigen::MatrixXd(1, 0), Eigen::MatrixXd(1, 0)};
  // y(k) = 1.8 y(k-1) - y(k-2) is solved by cos(w k) with 2 cos(w) = 1.8.
  const double w = std::acos(0.9);
  Eigen::MatrixXd y(50, 1);
  for (Eigen::Index k = 0; k < 50; ++k) y(k, 0) = std::cos(w * k);
  const Eigen::MatrixXd e = ArxResidual(model, y, Eigen::MatrixXd());
  ASSERT_EQ(e.rows(), 48);
  EXPECT_LT(e.cwiseAbs().maxCoeff(), kSimulationTol);
  EXPECT_LT(ArxResidual(model, y, Eigen::MatrixXd(50, 0)).cwiseAbs().maxCoeff(), kSimulationTol);
  EXPECT_THROW(ArxResidual(model, y, Eigen::MatrixXd(49, 0)), Error);
  const Eigen::MatrixXd rest = SimulateArx(model, Eigen::MatrixXd(30, 0));
  EXPECT_EQ(rest.rows(), 30);
  EXPECT_EQ(rest.cols(), 1);
  EXPECT_EQ(rest.cwiseAbs().maxCoeff(), 0.0);  // no input, zero initial conditions
}

TEST(ArFit, TooFewSamplesMessageCountsOutputsOnly) {
  const Eigen::MatrixXd y = Eigen::MatrixXd::Ones(12, 2);
  ArxOptions opt = ArxOptionsOfOrder(5);  // r = p q = 10 regressors need N - p >= 10, i.e. N >= 15
  ExpectErrorNaming([&] { FitArx(y, Eigen::MatrixXd(), 0.0, opt); }, ErrorKind::kInput, "AR model",
                    "N >= 15, got N = 12");
}

TEST(ArxOrder, DefaultFollowsEquation10) {
  ArxOptions opt;
  opt.plant_order_bound = 6;
  opt.disturbance_frequency_bound = 2;
  EXPECT_EQ(DefaultArxOrder(opt, 3), 4);  // (6 + 4 + 1) / 3 = 3.67 -> 4
  EXPECT_EQ(DefaultArxOrder(opt, 11), 1);
  EXPECT_EQ(DefaultArxOrder(opt, 1), 11);
}

TEST(ArxOrder, ZeroOrderWithoutBoundsIsAUsageError) {
  ArxOptions opt;
  ExpectErrorNaming([&] { DefaultArxOrder(opt, 2); }, ErrorKind::kUsage, "plant_order_bound");
}

TEST(ArxSimulate, NoiseFreeDataHasZeroOneStepResidual) {
  std::mt19937_64 rng(18);
  const ArxModel truth = RandomStableArx(3, 2, 2, 0.9, rng);
  const Data d = NoiseFree(truth, 400, rng);
  const Eigen::MatrixXd e = ArxResidual(truth, d.y, d.u);
  EXPECT_TRUE(MatrixNear(e, Eigen::MatrixXd::Zero(e.rows(), e.cols()), kSimulationTol));
  EXPECT_GT(d.y.norm(), 1.0);
}

}  // namespace
}  // namespace vibiso
