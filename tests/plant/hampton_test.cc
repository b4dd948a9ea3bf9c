#include "vibiso/plant/hampton.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <complex>
#include <vector>

#include "plant_test_util.h"
#include "test_util.h"
#include "vibiso/plant/frequency_response.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
using testing::DisturbancePath;

// 2 x 2 and 4 x 4 eigenvalue / solve accuracy: ~1e-14 relative; 1e-9 leaves room.
constexpr double kTol = 1e-9;
// Printed-value conversions checked to the digits quoted in docs/plants.md.
constexpr double kQuotedDigits = 5e-4;

double Zeta(const Eigen::VectorXcd& eig, Eigen::Index i) {
  return -eig(i).real() / std::abs(eig(i));
}

TEST(HamptonSdof, ConvertsThePrintedValuesToSi) {
  const HamptonSdofParams p;
  EXPECT_NEAR(p.mass, 45.359, kQuotedDigits);
  EXPECT_NEAR(p.stiffness, 4.3782, kQuotedDigits);
  EXPECT_NEAR(p.damping, 0.0090775, kQuotedDigits * 1e-2);
  EXPECT_NEAR(p.alpha, 22.241, kQuotedDigits);
}

TEST(HamptonSdof, NaturalFrequencyAndDampingFromEigenvalues) {
  const HamptonSdofParams p;
  const Eigen::VectorXcd eig = MakeHamptonSdof(p).plant.A.eigenvalues();
  const double wn = std::sqrt(p.stiffness / p.mass);
  EXPECT_NEAR(std::abs(eig(0)), wn, kTol * wn);
  EXPECT_NEAR(Zeta(eig, 0), p.damping / (2 * std::sqrt(p.stiffness * p.mass)), kTol);
  EXPECT_NEAR(wn / (2 * M_PI), 0.04945, 1e-5);
}

TEST(HamptonSdof, PrintedValuesGiveThreeHundredthsOfAPercentNotOneTenth) {
  // The discrepancy documented in docs/plants.md: consistent units give 0.032 %.
  const Eigen::VectorXcd eig = MakeHamptonSdof().plant.A.eigenvalues();
  EXPECT_NEAR(Zeta(eig, 0), 3.22e-4, 1e-6);
}

TEST(HamptonSdof, PerInchReadingReproducesTheQuotedOneTenthPercent) {
  HamptonSdofParams p;
  p.stiffness = 0.3 * kPoundForce / 0.0254;
  p.damping = 0.000622 * kPoundForce / 0.0254;
  const Eigen::VectorXcd eig = MakeHamptonSdof(p).plant.A.eigenvalues();
  EXPECT_NEAR(Zeta(eig, 0), 1.0e-3, 0.15e-3);
}

TEST(HamptonSdof, DcBehaviour) {
  const HamptonSdofParams p;
  const PlantModel m = MakeHamptonSdof(p);
  // Static current: the actuator force -alpha i is held by the umbilical, no acceleration.
  const Eigen::MatrixXcd gu = FrequencyResponse(m.plant, 0.0);
  EXPECT_NEAR(std::abs(gu(0, 0)), 0.0, kTol);
  EXPECT_NEAR(gu(1, 0).real(), -p.alpha / p.stiffness, kTol * p.alpha / p.stiffness);
  // Static wall acceleration: the experiment follows the wall (transmissibility 1), lagging by
  // the spring deflection m a / k.
  const Eigen::MatrixXcd gw = FrequencyResponse(DisturbancePath(m), 0.0);
  EXPECT_NEAR(gw(0, 0).real(), 1.0, kTol);
  EXPECT_NEAR(gw(1, 0).real(), -p.mass / p.stiffness, kTol * p.mass / p.stiffness);
}

TEST(HamptonSdof, ActuatorPushesTheExperimentAgainstItsSign) {
  const HamptonSdofParams p;
  const PlantModel m = MakeHamptonSdof(p);
  EXPECT_DOUBLE_EQ(m.plant.D(0, 0), -p.alpha / p.mass);  // eq. 2: m x'' = ... - alpha i
}

TEST(HamptonSdof, TransmissibilityMatchesClosedForm) {
  const HamptonSdofParams p;
  const StateSpace w = DisturbancePath(MakeHamptonSdof(p));
  for (double f : {0.01, 0.04945, 0.2, 3.0}) {
    const cd s(0, 2 * M_PI * f);
    const cd t = (p.damping * s + p.stiffness) / (p.mass * s * s + p.damping * s + p.stiffness);
    EXPECT_LT(std::abs(FrequencyResponse(w, f)(0, 0) - t), kTol * std::abs(t)) << f;
  }
}

TEST(HamptonSdof, IsolationFallsAsOneOverOmegaSquaredAboveResonance) {
  const StateSpace w = DisturbancePath(MakeHamptonSdof());
  for (double f : {0.5, 1.0, 2.0}) {  // 10 to 40 x f_n, below c/k where damping takes over
    const double ratio =
        std::abs(FrequencyResponse(w, 2 * f)(0, 0)) / std::abs(FrequencyResponse(w, f)(0, 0));
    EXPECT_NEAR(ratio, 0.25, 0.01) << f;
  }
}

TEST(HamptonTwoMass, AccelerometerTracksExperimentAccelerationBelowItsResonance) {
  const HamptonTwoMassParams p;
  const PlantModel m = MakeHamptonTwoMass(p);
  // True experiment acceleration from the same states (eq. of motion of m1), independent of
  // the accelerometer output row.
  const double wa = 2 * M_PI * p.accel_frequency;
  const double k2 = p.accel_mass * wa * wa, c2 = 2 * p.accel_damping * std::sqrt(k2 * p.accel_mass);
  StateSpace truth = m.plant;
  truth.C.resize(1, 4);
  truth.C << -p.stiffness / p.mass, k2 / p.mass, -p.damping / p.mass, c2 / p.mass;
  truth.D.resize(1, 1);
  truth.D << -p.alpha / p.mass;
  truth.output_names.clear();
  truth.output_units.clear();
  StateSpace truth_w = DisturbancePath(m);
  truth_w.C = truth.C;
  truth_w.D = Eigen::MatrixXd::Zero(1, 1);
  truth_w.output_names.clear();
  truth_w.output_units.clear();
  for (double f : {0.2, 1.0, 5.0}) {
    // Second-order sensor: relative error about (f / f_a)^2 in magnitude, 2 zeta f / f_a in phase.
    const double tol = 2.5 * p.accel_damping * f / p.accel_frequency;
    const cd a_u = FrequencyResponse(m.plant, f)(0, 0), t_u = FrequencyResponse(truth, f)(0, 0);
    EXPECT_LT(std::abs(a_u - t_u), tol * std::abs(t_u)) << f;
    const cd a_w = FrequencyResponse(DisturbancePath(m), f)(0, 0);
    const cd t_w = FrequencyResponse(truth_w, f)(0, 0);
    EXPECT_LT(std::abs(a_w - t_w), tol * std::abs(t_w)) << f;
  }
}

TEST(HamptonTwoMass, AccelerometerRollsOffAboveItsResonance) {
  const HamptonTwoMassParams p;
  const StateSpace w = DisturbancePath(MakeHamptonTwoMass(p));
  const StateSpace s = DisturbancePath(MakeHamptonSdof());
  // At 10 f_a the sensor reads about (f_a / f)^2 = 1 % of the experiment acceleration.
  const double f = 10 * p.accel_frequency;
  const double ratio =
      std::abs(FrequencyResponse(w, f)(0, 0)) / std::abs(FrequencyResponse(s, f)(0, 0));
  EXPECT_LT(ratio, 0.02);
}

TEST(HamptonTwoMass, ModesAreTheUmbilicalAndTheAccelerometer) {
  const HamptonTwoMassParams p;
  const Eigen::VectorXcd eig = MakeHamptonTwoMass(p).plant.A.eigenvalues();
  std::vector<double> f;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (eig(i).imag() > 0) f.push_back(std::abs(eig(i)) / (2 * M_PI));
  }
  ASSERT_EQ(f.size(), 2u);
  std::sort(f.begin(), f.end());
  const double mass_ratio = p.accel_mass / p.mass;  // the proof mass barely loads the experiment
  EXPECT_NEAR(f[0], std::sqrt(p.stiffness / p.mass) / (2 * M_PI), 1e-3 * f[0]);
  EXPECT_NEAR(f[1], p.accel_frequency * std::sqrt(1 + mass_ratio), 1e-3 * f[1]);
}

TEST(HamptonTwoMass, RelativePositionMatchesSdofForALightAccelerometer) {
  HamptonTwoMassParams p;
  p.accel_mass = 1e-6;
  const PlantModel two = MakeHamptonTwoMass(p);
  const PlantModel one = MakeHamptonSdof();
  for (double f : {0.01, 0.1, 1.0}) {
    const cd a = FrequencyResponse(two.plant, f)(1, 0), b = FrequencyResponse(one.plant, f)(1, 0);
    EXPECT_LT(std::abs(a - b), 1e-6 * std::abs(b)) << f;
  }
}

}  // namespace
}  // namespace vibiso
