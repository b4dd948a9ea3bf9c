#include "vibiso/plant/c2d.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "plant_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/random_mimo.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {
namespace {

using testing::MatrixNear;

// The Pade scaling-and-squaring exponential is accurate to a few ulps times ||A dt||.
constexpr double kExpTol = 1e-12;
// DC gain goes through a linear solve with cond(I - Ad) ~ 1 / (w_min dt) ~ 1e4 here.
constexpr double kDcGainTol = 1e-9;
// Step response: exponential accuracy accumulated over 2000 steps of the recursion.
constexpr double kStepTol = 1e-10;

StateSpace Continuous(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C, Eigen::MatrixXd D) {
  StateSpace s;
  s.A = std::move(A);
  s.B = std::move(B);
  s.C = std::move(C);
  s.D = std::move(D);
  return s;
}

TEST(ZohDiscretisation, MatchesClosedFormForFirstOrderSystem) {
  const double a = 3.0, b = 2.0, dt = 0.05;
  const StateSpace c =
      Continuous(Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, b),
                 Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  const StateSpace d = DiscretizeZoh(c, dt);
  EXPECT_NEAR(d.A(0, 0), std::exp(-a * dt), kExpTol);
  EXPECT_NEAR(d.B(0, 0), b * (1.0 - std::exp(-a * dt)) / a, kExpTol);
  EXPECT_EQ(d.dt, dt);
}

TEST(ZohDiscretisation, MatchesClosedFormForDoubleIntegrator) {
  const double dt = 0.01;
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  Eigen::MatrixXd B(2, 1);
  B << 0, 1;
  const StateSpace d = DiscretizeZoh(
      Continuous(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1)), dt);
  Eigen::MatrixXd Ad(2, 2);
  Ad << 1, dt, 0, 1;
  Eigen::MatrixXd Bd(2, 1);
  Bd << dt * dt / 2, dt;
  EXPECT_TRUE(MatrixNear(d.A, Ad, kExpTol));
  EXPECT_TRUE(MatrixNear(d.B, Bd, kExpTol));
}

TEST(ZohDiscretisation, UndampedOscillatorBecomesRotation) {
  const double w = 2 * M_PI * 7.0, dt = 0.013;
  Eigen::MatrixXd A(2, 2);
  A << 0, w, -w, 0;
  Eigen::MatrixXd B(2, 1);
  B << 0, 1;
  const StateSpace d = DiscretizeZoh(
      Continuous(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1)), dt);
  const double c = std::cos(w * dt), s = std::sin(w * dt);
  Eigen::MatrixXd Ad(2, 2);
  Ad << c, s, -s, c;
  Eigen::MatrixXd Bd(2, 1);
  Bd << (1 - c) / w, s / w;
  EXPECT_TRUE(MatrixNear(d.A, Ad, kExpTol));
  EXPECT_TRUE(MatrixNear(d.B, Bd, kExpTol));
}

TEST(ZohDiscretisation, PreservesDcGainOfStableSystem) {
  const StateSpace c = testing::RandomMimoPlant(9, 3, 2, 0.5, 42);
  const StateSpace d = DiscretizeZoh(c, 1e-3);
  const Eigen::MatrixXd g0 = c.D - c.C * c.A.partialPivLu().solve(c.B);
  const Eigen::MatrixXd n = Eigen::MatrixXd::Identity(d.states(), d.states()) - d.A;
  const Eigen::MatrixXd g1 = d.D + d.C * n.partialPivLu().solve(d.B);
  EXPECT_TRUE(MatrixNear(g1, g0, kDcGainTol));
}

TEST(ZohDiscretisation, StepResponseEqualsContinuousAtSampleInstants) {
  // G(s) = wn^2 / (s^2 + 2 zeta wn s + wn^2); unit step from rest.
  const double wn = 2 * M_PI * 5.0, zeta = 0.05, dt = 1e-3;
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -wn * wn, -2 * zeta * wn;
  Eigen::MatrixXd B(2, 1);
  B << 0, wn * wn;
  Eigen::MatrixXd C(1, 2);
  C << 1, 0;
  const StateSpace d = DiscretizeZoh(Continuous(A, B, C, Eigen::MatrixXd::Zero(1, 1)), dt);
  const int N = 2000;
  const Eigen::MatrixXd y = SimulateDiscrete(d, Eigen::MatrixXd::Ones(N, 1));
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  for (int k = 0; k < N; ++k) {
    const double t = k * dt;
    const double exact =
        1 - std::exp(-zeta * wn * t) *
                (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    ASSERT_NEAR(y(k, 0), exact, kStepTol) << "sample " << k;
  }
}

TEST(ZohDiscretisation, CarriesOverOutputMatricesAndNames) {
  StateSpace c = MakeRandomMimo().plant;
  const StateSpace d = DiscretizeZoh(c, 1e-3);
  EXPECT_EQ(d.C, c.C);
  EXPECT_EQ(d.D, c.D);
  EXPECT_EQ(d.input_names, c.input_names);
  EXPECT_EQ(d.output_units, c.output_units);
}

TEST(ZohDiscretisation, RejectsNonPositiveSampleTime) {
  const StateSpace c = MakeRandomMimo().plant;
  EXPECT_THROW(DiscretizeZoh(c, 0.0), Error);
  EXPECT_THROW(DiscretizeZoh(c, -1e-3), Error);
  EXPECT_THROW(DiscretizeZoh(c, std::nan("")), Error);
}

TEST(ZohDiscretisation, RejectsAlreadyDiscreteModel) {
  const StateSpace d = DiscretizeZoh(MakeRandomMimo().plant, 1e-3);
  try {
    DiscretizeZoh(d, 1e-3);
    FAIL() << "expected UsageError";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

TEST(ZohDiscretisation, PlantDisturbancePathMatchesDiscretisingItAsAnInput) {
  RandomMimoParams p;
  p.disturbances = 2;
  const PlantModel model = MakeRandomMimo(p);
  const DiscretePlant dp = DiscretizePlantZoh(model, 1e-3);
  StateSpace w_only = model.plant;
  w_only.B = model.Bw;
  w_only.D = model.Dw;
  w_only.input_names.clear();
  w_only.input_units.clear();
  const StateSpace u_d = DiscretizeZoh(model.plant, 1e-3);
  const StateSpace w_d = DiscretizeZoh(w_only, 1e-3);
  EXPECT_TRUE(MatrixNear(dp.plant.A, u_d.A, kExpTol));
  EXPECT_TRUE(MatrixNear(dp.plant.B, u_d.B, kExpTol));
  EXPECT_TRUE(MatrixNear(dp.Bw, w_d.B, kExpTol));
  EXPECT_EQ(dp.Dw, model.Dw);
  EXPECT_EQ(dp.plant.dt, 1e-3);
}

}  // namespace
}  // namespace vibiso
