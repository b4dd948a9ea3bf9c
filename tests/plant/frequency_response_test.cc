#include "vibiso/plant/frequency_response.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <complex>

#include "plant_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/random_mimo.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;

// Well-conditioned solves of size <= 10: agreement to rounding.
constexpr double kSolveTol = 1e-12;
// ZOH vs continuous at f dt = 1e-4: the hold's half-sample delay gives a relative error of about
// pi f dt = 3e-4; 1e-3 bounds it while still catching a wrong frequency mapping (f vs w).
constexpr double kLowFreqTol = 1e-3;

StateSpace SecondOrder(double wn, double zeta) {
  StateSpace s;
  s.A.resize(2, 2);
  s.A << 0, 1, -wn * wn, -2 * zeta * wn;
  s.B.resize(2, 2);
  s.B << 0, 0, 1, 2;
  s.C.resize(1, 2);
  s.C << 1, 0;
  s.D.resize(1, 2);
  s.D << 0, 0.5;
  return s;
}

TEST(FrequencyResponse, MatchesHandComputedTransferFunction) {
  const double wn = 2 * M_PI * 10, zeta = 0.02;
  const StateSpace s = SecondOrder(wn, zeta);
  for (double f : {0.0, 1.0, 9.5, 10.0, 37.0, 1000.0}) {
    const cd jw(0, 2 * M_PI * f);
    const cd g = 1.0 / (jw * jw + 2 * zeta * wn * jw + wn * wn);
    const Eigen::MatrixXcd G = FrequencyResponse(s, f);
    ASSERT_EQ(G.rows(), 1);
    ASSERT_EQ(G.cols(), 2);
    EXPECT_NEAR(std::abs(G(0, 0) - g), 0, kSolveTol * std::abs(g)) << f;
    EXPECT_NEAR(std::abs(G(0, 1) - (2.0 * g + 0.5)), 0, kSolveTol * std::abs(2.0 * g + 0.5)) << f;
  }
}

TEST(FrequencyResponse, DiscreteFirstOrderMatchesClosedForm) {
  const double a = 20.0, dt = 1e-3;
  StateSpace c;
  c.A = Eigen::MatrixXd::Constant(1, 1, -a);
  c.B = Eigen::MatrixXd::Ones(1, 1);
  c.C = Eigen::MatrixXd::Ones(1, 1);
  c.D = Eigen::MatrixXd::Zero(1, 1);
  const StateSpace d = DiscretizeZoh(c, dt);
  const double p = std::exp(-a * dt);
  for (double f : {0.0, 3.0, 100.0, 499.0}) {
    const cd z = std::exp(cd(0, 2 * M_PI * f * dt));
    const cd g = (1 - p) / a / (z - p);
    EXPECT_NEAR(std::abs(FrequencyResponse(d, f)(0, 0) - g), 0, kSolveTol * std::abs(g)) << f;
  }
}

TEST(FrequencyResponse, DiscreteAgreesWithContinuousAtLowFrequency) {
  const StateSpace c = testing::RandomMimoPlant(10, 2, 3, 0.0, 3);
  const double dt = 1e-4;
  const StateSpace d = DiscretizeZoh(c, dt);
  for (double f : {0.5, 1.0}) {
    const Eigen::MatrixXcd gc = FrequencyResponse(c, f);
    const Eigen::MatrixXcd gd = FrequencyResponse(d, f);
    EXPECT_LE((gd - gc).norm(), kLowFreqTol * gc.norm()) << f;
  }
}

TEST(FrequencyResponse, ZeroFrequencyIsStaticGain) {
  RandomMimoParams p;
  p.feedthrough = 1.0;
  const StateSpace c = MakeRandomMimo(p).plant;
  const Eigen::MatrixXd g0 = c.D - c.C * c.A.partialPivLu().solve(c.B);
  const Eigen::MatrixXcd G = FrequencyResponse(c, 0.0);
  EXPECT_LE((G - g0.cast<cd>()).norm(), kSolveTol * 1e2 * g0.norm());
}

TEST(FrequencyResponse, ThrowsNumericalErrorAtPoleOnAxis) {
  StateSpace integrator;
  integrator.A = Eigen::MatrixXd::Zero(1, 1);
  integrator.B = Eigen::MatrixXd::Ones(1, 1);
  integrator.C = Eigen::MatrixXd::Ones(1, 1);
  integrator.D = Eigen::MatrixXd::Zero(1, 1);
  EXPECT_EQ(testing::CaughtFrom([&] { FrequencyResponse(integrator, 0.0); }).kind(),
            ErrorKind::kNumerical);
  StateSpace accumulator = integrator;
  accumulator.A(0, 0) = 1.0;
  accumulator.dt = 1e-3;
  EXPECT_THROW(FrequencyResponse(accumulator, 0.0), Error);
  EXPECT_NO_THROW(FrequencyResponse(accumulator, 10.0));
}

TEST(FrequencyResponse, StaticModelReturnsFeedthrough) {
  StateSpace s;
  s.A.resize(0, 0);
  s.B.resize(0, 2);
  s.C.resize(3, 0);
  s.D = Eigen::MatrixXd::Constant(3, 2, 1.5);
  EXPECT_EQ(FrequencyResponse(s, 12.0), s.D.cast<cd>());
}

}  // namespace
}  // namespace vibiso
