// Robust convergence under a measured model error (control/batch/robust_convergence.h): the
// per-direction disk (R3) against the true iteration's spectral radius, Hätönen's U + U^H > 0.
#include "vibiso/control/batch/robust_convergence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// Rounding in the eigen-decomposition of a well-conditioned 3 x 3 G L.
constexpr double kRobustTestRoundingTol = 1e-9;

Eigen::MatrixXcd RandomResponse(Eigen::Index q, Eigen::Index m, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXcd g(q, m);
  for (Eigen::Index k = 0; k < g.size(); ++k) g.data()[k] = {normal(gen), normal(gen)};
  return g;
}

LearningGainOptions PhaseLaw(double gamma) {
  LearningGainOptions o;
  o.law = LearningLaw::kPhaseCancellation;
  o.gain = gamma;
  return o;
}

TEST(RobustConvergence, ExactModelIsRobustWithThePhaseLawsMargins) {
  const Eigen::MatrixXcd g = RandomResponse(3, 3, 1);
  const Eigen::MatrixXcd l = LearningGain(g, PhaseLaw(0.5));
  const RobustFrequency r = CheckRobustConvergence(60.0, g, l, g, Eigen::MatrixXd::Zero(3, 3));
  ASSERT_EQ(r.directions.size(), 3u);
  EXPECT_EQ(r.verdict, RobustVerdict::kRobust);
  EXPECT_TRUE(r.hatonen_condition());
  EXPECT_NEAR(r.measured_spectral_radius, 0.5, kRobustTestRoundingTol);
  for (const RobustDirection& d : r.directions) {
    EXPECT_NEAR(std::abs(d.measured_error - 1.0), 0.0, kRobustTestRoundingTol);
    // gamma = 0.5: gain up to 2 / 0.5 = 4 (+300 %), phase up to acos(0.25) = 75.52 degrees.
    EXPECT_NEAR(d.gain_margin_pct, 300.0, 1e-6);
    EXPECT_NEAR(d.phase_margin_deg, std::acos(0.25) * 180 / M_PI, 1e-6);
    EXPECT_NEAR(d.error_radius, 0.0, kRobustTestRoundingTol);
  }
}

// A uniform error G_t = G k e^{i phi} multiplies every lambda_i by k e^{i phi}: the verdict and
// the true iteration's spectral radius must change sides at the stated margin.
TEST(RobustConvergence, VerdictChangesSidesAtThePhaseAndGainMargins) {
  const Eigen::MatrixXcd g = RandomResponse(3, 3, 2);
  const Eigen::MatrixXcd l = LearningGain(g, PhaseLaw(0.5));
  const Eigen::MatrixXd no_se = Eigen::MatrixXd::Zero(3, 3);
  const double phase_margin = std::acos(0.25);
  for (double factor : {0.9, 1.1}) {
    const Eigen::MatrixXcd gt = g * std::polar(1.0, factor * phase_margin);
    const RobustFrequency r = CheckRobustConvergence(60.0, g, l, gt, no_se);
    const double true_radius = AnalyseIteration(gt, l).spectral_radius;
    EXPECT_NEAR(r.measured_spectral_radius, true_radius, kRobustTestRoundingTol);
    if (factor < 1) {
      EXPECT_EQ(r.verdict, RobustVerdict::kRobust);
      EXPECT_LT(true_radius, 1.0);
    } else {
      EXPECT_EQ(r.verdict, RobustVerdict::kNotRobust);
      EXPECT_GT(true_radius, 1.0);
    }
  }
  for (double k : {3.8, 4.2}) {
    const RobustFrequency r = CheckRobustConvergence(60.0, g, l, g * k, no_se);
    EXPECT_EQ(r.verdict, k < 4 ? RobustVerdict::kRobust : RobustVerdict::kNotRobust) << k;
    EXPECT_EQ(AnalyseIteration(g * k, l).spectral_radius < 1.0, k < 4) << k;
  }
}

// Hätönen's G_t = G U with the adjoint law: U + U^H > 0 keeps every direction convergent for a
// small b; a direction turned past 90 degrees breaks (R2) and diverges whatever b.
TEST(RobustConvergence, AdjointLawFollowsHatonensCondition) {
  const Eigen::MatrixXcd g = RandomResponse(3, 3, 3);
  LearningGainOptions o;
  o.law = LearningLaw::kAdjoint;
  const double smax = Eigen::JacobiSVD<Eigen::MatrixXcd>(g).singularValues()(0);
  o.adjoint_gain = 0.05 / (smax * smax);
  const Eigen::MatrixXcd l = LearningGain(g, o);
  const Eigen::MatrixXd no_se = Eigen::MatrixXd::Zero(3, 3);
  Eigen::MatrixXcd u = Eigen::MatrixXcd::Identity(3, 3);
  u(0, 0) = std::polar(1.3, 1.2);  // 69 degrees
  u(1, 2) = 0.2;
  const RobustFrequency in = CheckRobustConvergence(60.0, g, l, g * u, no_se);
  EXPECT_TRUE(in.hatonen_condition());
  EXPECT_LT(in.measured_spectral_radius, 1.0);
  u(0, 0) = std::polar(1.0, 1.9);  // 109 degrees
  const RobustFrequency out = CheckRobustConvergence(60.0, g, l, g * u, no_se);
  EXPECT_FALSE(out.hatonen_condition());
  EXPECT_GT(out.measured_spectral_radius, 1.0);
  EXPECT_EQ(out.verdict, RobustVerdict::kNotRobust);
}

TEST(RobustConvergence, ALargeStandardErrorMakesTheVerdictUncertain) {
  const Eigen::MatrixXcd g = RandomResponse(2, 2, 4);
  const Eigen::MatrixXcd l = LearningGain(g, PhaseLaw(0.5));
  const Eigen::MatrixXd se = Eigen::MatrixXd::Constant(2, 2, 0.3 * g.cwiseAbs().maxCoeff());
  const Eigen::MatrixXcd gt = g * std::polar(1.0, 0.95 * std::acos(0.25));
  const RobustFrequency r = CheckRobustConvergence(60.0, g, l, gt, se);
  EXPECT_EQ(r.verdict, RobustVerdict::kUncertain);
  for (const RobustDirection& d : r.directions) EXPECT_GT(d.error_radius, 0.0);
  EXPECT_NE(DescribeRobustDirection(r.directions[0]).find("uncertain"), std::string::npos);
}

TEST(RobustConvergence, RefusesShapesThatDisagree) {
  const Eigen::MatrixXcd g = RandomResponse(2, 2, 5);
  EXPECT_THROW(
      CheckRobustConvergence(60.0, g, g, RandomResponse(3, 2, 6), Eigen::MatrixXd::Zero(2, 2)),
      Error);
}

}  // namespace
}  // namespace vibiso
