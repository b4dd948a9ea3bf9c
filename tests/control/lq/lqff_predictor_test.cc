// The lqff controller's steady-state Kalman predictor (control/lq/lqff_predictor.h) on the
// paper's models sampled at 50 Hz: its covariance solves the filter DARE written out here from
// the noise model, its gain is the predictor gain of that covariance, its error dynamics are
// stable, and a state the controller knows is neither corrected nor counted.
#include "vibiso/control/lq/lqff_predictor.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/hampton_lq.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::MatrixNear;

// The Schur + Newton DARE solution leaves a relative residual near 1e-14; the filter covariance
// here spans ~1e-12 to 1e-2, so allow rounding amplified by that spread.
constexpr double kRiccatiTol = 1e-9;
// The gain formula re-evaluated from X: the same products in another order.
constexpr double kGainTol = 1e-9;

struct Sampled {
  HamptonLqModel model;
  SampledLqffModel sampled;
  Eigen::MatrixXd Cy;
  LqffPredictorOptions options;
};

// The model's two sensors (experiment acceleration, relative position), lqff's default noise.
Sampled MakeSampled(const std::string& name) {
  Sampled s;
  s.model = MakeHamptonLqModel(name);
  s.sampled = SampleLqffModel(s.model.A, s.model.B, s.model.E, 1.0 / 50.0);
  s.Cy.resize(2, s.model.A.rows());
  s.Cy << s.model.acceleration_row, s.model.position_row;
  s.options.process_noise = 1e-6;
  s.options.input_noise = 1e-6;
  s.options.sensor_noise = Eigen::Vector2d(1e-6, 1e-6);
  s.options.known_state = KnownCurrentState(s.model.current_row, s.model.current_input);
  return s;
}

// X - (Ad X Ad' - Ad X Cy' (Rn + Cy X Cy')^-1 Cy X Ad' + Qn), relative to ||X||, with Qn and Rn
// built from the noise model of the header.
double FilterDareRelativeResidual(const Sampled& s, const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd& Ad = s.sampled.Ad;
  const double sw = s.options.process_noise, su = s.options.input_noise;
  const Eigen::MatrixXd Qn = sw * sw * s.sampled.Ed * s.sampled.Ed.transpose() +
                             su * su * s.sampled.Bd * s.sampled.Bd.transpose();
  const Eigen::MatrixXd Rn = s.options.sensor_noise.cwiseAbs2().asDiagonal();
  const Eigen::MatrixXd S = Rn + s.Cy * X * s.Cy.transpose();
  const Eigen::MatrixXd rhs =
      Ad * X * Ad.transpose() -
      Ad * X * s.Cy.transpose() * S.ldlt().solve(s.Cy * X * Ad.transpose()) + Qn;
  return (X - rhs).norm() / X.norm();
}

TEST(DesignLqffPredictor, CovarianceSolvesTheFilterDareAndGainIsThePredictorGain) {
  for (const std::string name : {"sdof", "sdof-relative", "two-mass-accel"}) {
    SCOPED_TRACE(name);
    const Sampled s = MakeSampled(name);
    ASSERT_EQ(s.options.known_state, -1);
    const LqffPredictor p = DesignLqffPredictor(s.sampled, s.Cy, s.options);
    const Eigen::MatrixXd& X = p.filter.X;
    EXPECT_LT(FilterDareRelativeResidual(s, X), kRiccatiTol);
    EXPECT_TRUE(MatrixNear((X - X.transpose()).eval(), Eigen::MatrixXd::Zero(X.rows(), X.cols()),
                           kRiccatiTol * X.norm()));
    const Eigen::MatrixXd Rn = s.options.sensor_noise.cwiseAbs2().asDiagonal();
    const Eigen::MatrixXd L =
        s.sampled.Ad * X * s.Cy.transpose() * (Rn + s.Cy * X * s.Cy.transpose()).inverse();
    EXPECT_LT((p.L - L).norm(), kGainTol * L.norm());
  }
}

TEST(DesignLqffPredictor, ErrorDynamicsAreStable) {
  for (const std::string name : {"sdof", "sdof-relative", "sdof-accel", "two-mass-accel"}) {
    SCOPED_TRACE(name);
    const Sampled s = MakeSampled(name);
    const LqffPredictor p = DesignLqffPredictor(s.sampled, s.Cy, s.options);
    EXPECT_LT(p.spectral_radius, 1.0);
    EXPECT_NO_THROW(CheckPredictor(p));
    if (s.options.known_state < 0) {
      const Eigen::MatrixXd F = s.sampled.Ad - p.L * s.Cy;
      EXPECT_TRUE(MatrixNear(p.error_dynamics, F, 0.0));
      EXPECT_EQ(p.spectral_radius,
                Eigen::EigenSolver<Eigen::MatrixXd>(F).eigenvalues().cwiseAbs().maxCoeff());
    }
  }
}

TEST(DesignLqffPredictor, LeavesTheKnownCurrentStateUncorrected) {
  // sdof-accel: x = [x - d, x' - d', i], u = di/dt, the current is the controller's integrator.
  const Sampled s = MakeSampled("sdof-accel");
  ASSERT_EQ(s.options.known_state, 2);
  const LqffPredictor p = DesignLqffPredictor(s.sampled, s.Cy, s.options);
  EXPECT_EQ(p.L.row(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(p.L.topRows(2).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(p.error_dynamics.rows(), 2);
  const Eigen::MatrixXd F = s.sampled.Ad - p.L * s.Cy;
  EXPECT_TRUE(MatrixNear(p.error_dynamics, F.topLeftCorner(2, 2), 0.0));
}

TEST(DesignLqffPredictor, RefusesOptionsThatDoNotFit) {
  Sampled s = MakeSampled("sdof");
  s.options.sensor_noise = Eigen::Vector3d::Ones();
  ExpectErrorNaming([&] { DesignLqffPredictor(s.sampled, s.Cy, s.options); }, ErrorKind::kUsage,
                    "sensor_noise");
  s = MakeSampled("sdof");
  s.options.process_noise = 0.0;
  ExpectErrorNaming([&] { DesignLqffPredictor(s.sampled, s.Cy, s.options); }, ErrorKind::kUsage,
                    "process_noise");
  s = MakeSampled("sdof");
  s.options.known_state = 2;
  ExpectErrorNaming([&] { DesignLqffPredictor(s.sampled, s.Cy, s.options); }, ErrorKind::kUsage,
                    "known_state");
}

TEST(CheckPredictor, RefusesAnUnstablePredictorInOneLine) {
  LqffPredictor p;
  p.spectral_radius = 1.25;
  ExpectErrorNaming([&] { CheckPredictor(p); }, ErrorKind::kNumerical,
                    "the state predictor is not stable (spectral radius 1.25)");
  p.spectral_radius = 1.0;
  ExpectErrorNaming([&] { CheckPredictor(p); }, ErrorKind::kNumerical, "not stable");
}

TEST(KnownCurrentState, IsTheUnitRowsStateWhenTheCommandIsTheCurrent) {
  EXPECT_EQ(KnownCurrentState(Eigen::RowVector3d(0.0, 0.0, 1.0), 0.0), 2);
  EXPECT_EQ(KnownCurrentState(Eigen::RowVector3d(-1.0, 0.0, 0.0), 0.0), 0);
  EXPECT_EQ(KnownCurrentState(Eigen::RowVector3d(0.0, 0.0, 1.0), 1.0), -1);
  EXPECT_EQ(KnownCurrentState(Eigen::RowVector3d(0.5, 0.5, 0.0), 0.0), -1);
  EXPECT_EQ(KnownCurrentState(Eigen::RowVector3d::Zero(), 1.0), -1);
}

}  // namespace
}  // namespace vibiso
