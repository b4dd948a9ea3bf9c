// The digital implementation of an LQR + preview design (control/lq/lqff_implementation.h):
// the zero-order hold against closed forms, the feedforward gains on w, and the sampled-loop
// check, which must refuse a continuous design sampled too slowly.
#include "vibiso/control/lq/lqff_implementation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "vibiso/control/lq/lq_preview.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::MatrixNear;

// A scaled-and-squared Pade matrix exponential of an O(1) block: a few ulps of O(1) entries.
constexpr double kExponentialTol = 1e-13;
// Sums of two or three O(1) products.
constexpr double kImplementationExactish = 1e-15;

TEST(SampleLqffModel, MatchesTheClosedFormOfADoubleIntegrator) {
  // x'' = u + 2 w: Ad = [1 dt; 0 1], Bd = [dt^2/2; dt], Ed = 2 Bd (w held like u).
  const double dt = 0.02;
  const Eigen::Matrix2d A{{0.0, 1.0}, {0.0, 0.0}};
  const Eigen::Vector2d B(0.0, 1.0);
  const Eigen::Vector2d E(0.0, 2.0);
  const SampledLqffModel s = SampleLqffModel(A, B, E, dt);
  EXPECT_EQ(s.dt, dt);
  EXPECT_TRUE(MatrixNear(s.Ad, Eigen::Matrix2d{{1.0, dt}, {0.0, 1.0}}, kExponentialTol));
  EXPECT_TRUE(MatrixNear(s.Bd, Eigen::Vector2d(dt * dt / 2, dt), kExponentialTol));
  EXPECT_TRUE(MatrixNear(s.Ed, Eigen::Vector2d(dt * dt, 2 * dt), kExponentialTol));
}

TEST(SampleLqffModel, MatchesTheClosedFormOfAFirstOrderLag) {
  // x' = -a x + u - 3 w: Ad = e^{-a dt}, Bd = (1 - e^{-a dt}) / a, Ed = -3 Bd.
  const double a = 4.0, dt = 0.1;
  const SampledLqffModel s =
      SampleLqffModel(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, 1.0),
                      Eigen::MatrixXd::Constant(1, 1, -3.0), dt);
  const double ad = std::exp(-a * dt);
  EXPECT_NEAR(s.Ad(0, 0), ad, kExponentialTol);
  EXPECT_NEAR(s.Bd(0, 0), (1 - ad) / a, kExponentialTol);
  EXPECT_NEAR(s.Ed(0, 0), -3 * (1 - ad) / a, kExponentialTol);
}

TEST(SampleLqffModel, RefusesABadSampleTimeOrShapes) {
  const Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  const Eigen::Vector2d B(0.0, 1.0);
  ExpectErrorNaming([&] { SampleLqffModel(A, B, B, 0.0); }, ErrorKind::kUsage, "dt");
  ExpectErrorNaming([&] { SampleLqffModel(A, B, Eigen::Vector3d::Zero(), 0.1); }, ErrorKind::kUsage,
                    "E must be 2 x d");
  ExpectErrorNaming([&] { SampleLqffModel(A, Eigen::Vector3d::Zero(), B, 0.1); }, ErrorKind::kUsage,
                    "B must be 2 x m");
}

TEST(FeedforwardOnDisturbance, IsEachPreviewGainTimesE) {
  const std::vector<Eigen::MatrixXd> kf = {Eigen::RowVector2d(1.0, 2.0),
                                           Eigen::RowVector2d(3.0, 4.0)};
  const Eigen::VectorXd g = FeedforwardOnDisturbance(kf, Eigen::Vector2d(0.5, -1.0));
  EXPECT_TRUE(MatrixNear(g, Eigen::Vector2d(-1.5, -2.5), kImplementationExactish));
  ExpectErrorNaming([&] { FeedforwardOnDisturbance(kf, Eigen::Vector3d::Ones()); },
                    ErrorKind::kUsage, "Kf_0 must be 1 x 3");
}

TEST(CheckSampledLoop, GivesThePolesOfTheSampledFeedback) {
  // Ad - Bd K = [0.9 0.1; 0 0.5] - [0; 1] [0 0.3] = [0.9 0.1; 0 0.2]: poles 0.9 and 0.2.
  const Eigen::Matrix2d Ad{{0.9, 0.1}, {0.0, 0.5}};
  const SampledLoop loop =
      CheckSampledLoop(Ad, Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(0.0, 0.3), 50.0);
  ASSERT_EQ(loop.poles.size(), 2);
  Eigen::VectorXd re = loop.poles.real();
  std::sort(re.data(), re.data() + re.size());
  EXPECT_TRUE(MatrixNear(re, Eigen::Vector2d(0.2, 0.9), kImplementationExactish));
  EXPECT_EQ(loop.poles.imag().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(loop.spectral_radius, 0.9, kImplementationExactish);
}

// The integrator x' = u with W1 = 100, W3 = 1 has the CARE gain K = 10 (P = 10); sampled at dt it
// runs x(k+1) = (1 - 10 dt) x(k): stable at 50 Hz (z = 0.8), unstable at 4 Hz (z = -1.5).
TEST(CheckSampledLoop, RefusesAContinuousDesignSampledTooSlowly) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, 1), B = Eigen::MatrixXd::Ones(1, 1);
  const LqPreviewDesign d =
      DesignLqPreview(A, B, Eigen::MatrixXd::Constant(1, 1, 100.0), Eigen::MatrixXd::Ones(1, 1));
  ASSERT_NEAR(d.lqr.K(0, 0), 10.0, 1e-9);
  for (double fs : {50.0, 4.0}) {
    const SampledLqffModel s = SampleLqffModel(A, B, B, 1.0 / fs);
    if (fs == 50.0) {
      EXPECT_NEAR(CheckSampledLoop(s.Ad, s.Bd, d.lqr.K, fs).spectral_radius, 0.8, 1e-9);
    } else {
      ExpectErrorNaming([&] { CheckSampledLoop(s.Ad, s.Bd, d.lqr.K, fs); }, ErrorKind::kNumerical,
                        "the continuous design sampled at 4 Hz is unstable (largest |z| = 1.5)");
    }
  }
}

TEST(CheckSampledLoop, RefusesALoopOnTheUnitCircle) {
  // A pure sampled integrator without feedback: |z| = 1 is not stable.
  ExpectErrorNaming(
      [] {
        CheckSampledLoop(Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                         Eigen::MatrixXd::Zero(1, 1), 10.0);
      },
      ErrorKind::kNumerical, "largest |z| = 1)");
  ExpectErrorNaming(
      [] {
        CheckSampledLoop(Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
                         Eigen::MatrixXd::Zero(2, 1), 10.0);
      },
      ErrorKind::kUsage, "K m x n");
}

}  // namespace
}  // namespace vibiso
