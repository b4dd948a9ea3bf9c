// LqffController (control/lq/lqff_controller.h): the digital LQR + preview feedforward controller
// that `vibiso replay` runs. Checked against closed forms: backward differences of polynomials,
// the predictor's error recursion e(k+1) = (Ad - L Cy) e(k), and the current state held at the
// applied (saturated) current.
#include "vibiso/control/lq/lqff_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::MatrixNear;

// Backward differences of a polynomial of degree <= r are exact; what is left is the rounding of
// dividing sums of O(1e2) by dt^r.
constexpr double kDifferenceTol = 1e-9;
// The predictor error follows (Ad - L Cy)^k e0 to the rounding of 200 steps of O(1) arithmetic.
constexpr double kRecursionTol = 1e-12;
// Assignments and one multiply-add: exact to the last bit or two.
constexpr double kExactish = 1e-14;

// A feedforward-only controller (K = 0, no state in the command): u = g . (w, w', ..., w^(R)).
LqffControllerData FeedforwardOnly(const Eigen::VectorXd& g, double dt) {
  LqffControllerData d;
  d.dt = dt;
  d.Ad = Eigen::Matrix2d{{0.9, 0.1}, {-0.1, 0.8}};
  d.Bd = Eigen::Vector2d(0.0, 1.0);
  d.Ed = Eigen::Vector2d(1.0, 0.0);
  d.K = Eigen::RowVector2d::Zero();
  d.g = g;
  d.Cy = Eigen::RowVector2d(1.0, 0.0);
  d.L = Eigen::Vector2d(0.5, 0.1);
  d.Dy = Eigen::VectorXd::Zero(1);
  d.Fy = Eigen::VectorXd::Zero(1);
  d.current_row = Eigen::RowVector2d::Zero();
  d.current_input = 1.0;
  return d;
}

// Commands for w(k) = f(k dt), observing y = 0.
template <typename F>
Eigen::VectorXd CommandsFor(LqffController& c, double dt, int n, F f) {
  Eigen::VectorXd out(n), u(1), x(1), y = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < n; ++k) {
    x(0) = f(k * dt);
    c.Command(x, u);
    c.Observe(y, u);
    out(k) = u(0);
  }
  return out;
}

TEST(LqffController, FirstDifferenceOfARampIsItsSlopeAfterOneSample) {
  const double dt = 0.02;
  LqffController c(FeedforwardOnly(Eigen::Vector2d(0.0, 1.0), dt));
  const Eigen::VectorXd u = CommandsFor(c, dt, 20, [](double t) { return 5.0 * t + 2.0; });
  EXPECT_EQ(u(0), 0.0) << "the record starts from rest: no derivative before two samples";
  EXPECT_TRUE(MatrixNear(u.tail(19), Eigen::VectorXd::Constant(19, 5.0), kDifferenceTol));
}

TEST(LqffController, SecondDifferenceOfAParabolaIsItsCurvatureAfterTwoSamples) {
  const double dt = 0.01;
  LqffController c(FeedforwardOnly(Eigen::Vector3d(0.0, 0.0, 1.0), dt));
  const Eigen::VectorXd u = CommandsFor(c, dt, 30, [](double t) { return 3.0 * t * t - t; });
  EXPECT_EQ(u(0), 0.0);
  EXPECT_EQ(u(1), 0.0);
  EXPECT_TRUE(MatrixNear(u.tail(28), Eigen::VectorXd::Constant(28, 6.0), kDifferenceTol));
}

TEST(LqffController, ProportionalGainActsOnTheReferenceAtOnce) {
  const double dt = 0.02;
  LqffController c(FeedforwardOnly(Eigen::Vector2d(-2.5, 0.0), dt));
  const Eigen::VectorXd u = CommandsFor(c, dt, 5, [](double t) { return 1.0 + t; });
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(u(k), -2.5 * (1.0 + k * dt), kExactish);
}

// A plant of the design model's form, y = Cy x + Dy u + Fy w, driven by what the actuator
// actually applied (clipped at +-limit).
struct PredictorRun {
  Eigen::MatrixXd error;  // n x N: x(k) - xh(k) before each command
  Eigen::VectorXd applied;
};

PredictorRun RunAgainstModel(const LqffControllerData& d, const Eigen::VectorXd& x0, double limit,
                             int steps) {
  LqffController c(d);
  PredictorRun run;
  run.error.resize(d.Ad.rows(), steps);
  run.applied.resize(steps);
  Eigen::VectorXd x = x0, xh(d.Ad.rows()), u(1), w(1), y(d.Cy.rows());
  for (int k = 0; k < steps; ++k) {
    c.Coefficients(xh);
    run.error.col(k) = x - xh;
    w(0) = std::sin(0.3 * k) + 0.2;
    c.Command(w, u);
    u(0) = std::clamp(u(0), -limit, limit);
    run.applied(k) = u(0);
    y = d.Cy * x + d.Dy * u(0) + d.Fy * w(0);
    c.Observe(y, u);
    x = d.Ad * x + d.Bd * u(0) + d.Ed * w(0);
  }
  return run;
}

LqffControllerData FeedbackDesign() {
  LqffControllerData d;
  d.dt = 0.02;
  d.Ad = Eigen::Matrix3d{{0.98, 0.02, 0.0}, {-0.3, 0.95, 0.01}, {0.0, 0.1, 0.9}};
  d.Bd = Eigen::Vector3d(0.0, 0.02, 0.05);
  d.Ed = Eigen::Vector3d(0.01, 0.3, 0.0);
  d.K = Eigen::RowVector3d(4.0, 2.0, 0.5);
  d.g = Eigen::Vector2d(1.5, 0.2);
  d.Cy = Eigen::Matrix<double, 2, 3>{{1.0, 0.0, 0.0}, {-0.3, 0.5, 0.1}};
  d.Dy = Eigen::Vector2d(0.0, 0.4);
  d.Fy = Eigen::Vector2d(0.0, 1.0);
  d.L = Eigen::Matrix<double, 3, 2>{{0.6, 0.1}, {0.2, 0.9}, {0.0, 0.3}};
  d.current_row = Eigen::RowVector3d::Zero();
  d.current_input = 1.0;
  return d;
}

TEST(LqffController, PredictorErrorFollowsTheObserverRecursion) {
  const LqffControllerData d = FeedbackDesign();
  const Eigen::MatrixXd observer = d.Ad - d.L * d.Cy;
  ASSERT_LT(observer.eigenvalues().cwiseAbs().maxCoeff(), 1.0) << "test data: a stable observer";
  const Eigen::Vector3d x0(0.3, -0.2, 0.5);
  const PredictorRun run = RunAgainstModel(d, x0, 1e9, 200);
  Eigen::VectorXd expected = x0;
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(MatrixNear(run.error.col(k), expected, kRecursionTol)) << "step " << k;
    expected = observer * expected;
  }
  EXPECT_LT(run.error.col(199).norm(), 1e-6 * x0.norm()) << "and so it converges";
}

TEST(LqffController, SaturationDoesNotMisleadThePredictor) {
  // The command exceeds the limit for most of the run; the plant gets the clipped value and the
  // controller is told so through Observe, so the error recursion is unchanged.
  const LqffControllerData d = FeedbackDesign();
  const Eigen::MatrixXd observer = d.Ad - d.L * d.Cy;
  const Eigen::Vector3d x0(2.0, 1.0, -1.0);
  const PredictorRun run = RunAgainstModel(d, x0, 0.05, 200);
  EXPECT_GT((run.applied.array().abs() == 0.05).count(), 20) << "test data: the limit is reached";
  Eigen::VectorXd expected = x0;
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(MatrixNear(run.error.col(k), expected, kRecursionTol)) << "step " << k;
    expected = observer * expected;
  }
}

// sdof-accel's arrangement: the current i is a model state whose input is u = di/dt
// (i(k+1) = i(k) + dt u(k)); the command is the estimated current.
LqffControllerData CurrentStateDesign(double dt, double g0) {
  LqffControllerData d;
  d.dt = dt;
  d.Ad = Eigen::Matrix2d{{0.95, 0.01}, {0.0, 1.0}};
  d.Bd = Eigen::Vector2d(0.0, dt);
  d.Ed = Eigen::Vector2d(0.02, 0.0);
  d.K = Eigen::RowVector2d::Zero();
  d.g = Eigen::VectorXd::Constant(1, g0);
  d.Cy = Eigen::RowVector2d(1.0, 0.0);
  d.L = Eigen::Vector2d(0.4, 0.0);  // the integrator's row is zero, as the stage makes it
  d.Dy = Eigen::VectorXd::Zero(1);
  d.Fy = Eigen::VectorXd::Zero(1);
  d.current_row = Eigen::RowVector2d(0.0, 1.0);
  d.current_input = 0.0;
  d.current_state = 1;
  return d;
}

TEST(LqffController, CurrentStateHoldsTheAppliedCurrentUnderSaturation) {
  // A constant demand di/dt = g0 w: unlimited, the current ramps; at the limit, the estimate
  // must stay one step above the applied current instead of winding up.
  const double dt = 0.02, g0 = 3.0, limit = 0.1;
  LqffController c(CurrentStateDesign(dt, g0));
  Eigen::VectorXd u(1), w = Eigen::VectorXd::Ones(1), y = Eigen::VectorXd::Zero(1), xh(2);
  for (int k = 0; k < 500; ++k) {
    c.Command(w, u);
    u(0) = std::clamp(u(0), -limit, limit);
    c.Observe(y, u);
  }
  c.Coefficients(xh);
  EXPECT_NEAR(xh(1), limit + dt * g0, kExactish);
  c.Command(w, u);
  EXPECT_NEAR(u(0), limit + dt * g0, kExactish);
}

TEST(LqffController, CurrentStateRampsAtTheDemandedRateWithoutALimit) {
  const double dt = 0.02, g0 = 3.0;
  LqffController c(CurrentStateDesign(dt, g0));
  Eigen::VectorXd u(1), w = Eigen::VectorXd::Ones(1), y = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < 50; ++k) {
    c.Command(w, u);
    EXPECT_NEAR(u(0), k * dt * g0, 1e-12) << "sample " << k;
    c.Observe(y, u);
  }
}

TEST(LqffController, InconsistentShapesAreRefusedNamingTheMatrix) {
  LqffControllerData d = FeedbackDesign();
  d.L = Eigen::MatrixXd::Zero(3, 1);
  ExpectErrorNaming([&] { LqffController c(d); }, ErrorKind::kUsage, "L must be n x q");
  d = FeedbackDesign();
  d.g.resize(0);
  ExpectErrorNaming([&] { LqffController c(d); }, ErrorKind::kUsage, "g must hold");
  d = FeedbackDesign();
  d.K(1) = std::nan("");
  ExpectErrorNaming([&] { LqffController c(d); }, ErrorKind::kUsage, "finite");
}

TEST(LqffController, NonFiniteMeasurementMakesItUnhealthy) {
  LqffController c(FeedbackDesign());
  Eigen::VectorXd u(1), w = Eigen::VectorXd::Zero(1), y = Eigen::VectorXd::Zero(2);
  std::string why;
  c.Command(w, u);
  c.Observe(y, u);
  EXPECT_TRUE(c.Healthy(&why));
  y(1) = std::numeric_limits<double>::infinity();
  c.Command(w, u);
  c.Observe(y, u);
  EXPECT_FALSE(c.Healthy(&why));
  EXPECT_NE(why.find("no longer finite"), std::string::npos) << why;
}

TEST(LqffController, DivergenceWatchesTheAccelerationOnly) {
  LqffController c(FeedbackDesign());
  EXPECT_TRUE(MatrixNear(c.DivergenceWeights(), Eigen::Vector2d(1.0, 0.0), 0.0));
}

}  // namespace
}  // namespace vibiso
