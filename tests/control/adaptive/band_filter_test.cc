// BandPassFilter (the LMS error weighting) and the weighted multiple-error LMS.
#include "vibiso/control/adaptive/band_filter.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "test_util.h"
#include "vibiso/control/adaptive/me_lms.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// |H| at the centre is 1 by construction; only the coefficients' rounding is left.
constexpr double kCentreGainTol = 1e-12;
// Steady-state amplitude of a filtered sinusoid (least-squares fit of cos/sin over the last
// 4000 samples, after the poles' transient has decayed by > 1e-10) vs |H(e^{iw})|.
constexpr double kSteadyStateTol = 1e-8;
// Step by step and Filter run the same recursion.
constexpr double kSameRecursionTol = 0.0;
// A tone inside the band cancelled exactly by the weighted LMS: geometric convergence to the
// same cancelling solution as the unweighted one, rounding left after 40000 samples.
constexpr double kWeightedCancelTol = 1e-8;

double FittedAmplitude(const Eigen::VectorXd& y, double w, Eigen::Index first) {
  const Eigen::Index n = y.size() - first;
  Eigen::MatrixXd a(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) {
    a(k, 0) = std::cos(w * static_cast<double>(first + k));
    a(k, 1) = std::sin(w * static_cast<double>(first + k));
  }
  const Eigen::Vector2d c = a.colPivHouseholderQr().solve(y.tail(n));
  return c.norm();
}

TEST(BandPassFilter, UnitGainAtTheGeometricCentre) {
  const BandPassFilter f({80.0, 180.0, 2}, 2000.0, 1);
  EXPECT_NEAR(f.Magnitude(std::sqrt(80.0 * 180.0)), 1.0, kCentreGainTol);
}

TEST(BandPassFilter, SteadyStateSinusoidHasTheComputedGain) {
  for (double f_hz : {20.0, 120.0, 400.0}) {
    BandPassFilter f({80.0, 180.0, 2}, 2000.0, 1);
    const double w = 2 * testing::kPi * f_hz / 2000.0;
    Eigen::VectorXd x(12000);
    for (Eigen::Index k = 0; k < x.size(); ++k) x(k) = std::cos(w * static_cast<double>(k) + 0.3);
    const Eigen::VectorXd y = f.Filter(x);
    EXPECT_NEAR(FittedAmplitude(y, w, 8000), f.Magnitude(f_hz), kSteadyStateTol) << f_hz << " Hz";
  }
}

TEST(BandPassFilter, SectionsMultiplyTheMagnitude) {
  const BandPassFilter one({80.0, 180.0, 1}, 2000.0, 1);
  const BandPassFilter three({80.0, 180.0, 3}, 2000.0, 1);
  for (double f_hz : {10.0, 50.0, 100.0, 300.0}) {
    EXPECT_NEAR(three.Magnitude(f_hz), std::pow(one.Magnitude(f_hz), 3), 1e-15);
  }
  // The suspension modes of the UQP (10-40 Hz) are what the weighting keeps out: 17 dB down per
  // section at 20 Hz for an 80-180 Hz band (|H_1| = 0.140), 34 dB with the default two sections.
  EXPECT_LT(one.Magnitude(20.0), 0.15);
  EXPECT_GT(one.Magnitude(20.0), 0.13);
}

TEST(BandPassFilter, StepByStepEqualsTheWholeRecord) {
  BandPassFilter a({5.0, 50.0, 2}, 1000.0, 2), b({5.0, 50.0, 2}, 1000.0, 2);
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(500, 2);
  const Eigen::MatrixXd whole = a.Filter(x);
  Eigen::VectorXd out(2);
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    b.Step(x.row(k).transpose(), out);
    EXPECT_TRUE(testing::MatrixNear(out.transpose(), whole.row(k), kSameRecursionTol));
  }
}

TEST(BandPassFilter, BandOutsideNyquistIsAUsageErrorNamingTheBand) {
  ExpectErrorNaming(
      [&] {
        BandPassFilter f({100.0, 1200.0, 2}, 2000.0, 1);
      },
      ErrorKind::kUsage, "error band");
}

// One actuator, one sensor, plant = 0.8 q^-2, reference cos(w k), disturbance at the sensor
// d = 1.5 cos(w k + 1): the weighted and the unweighted LMS both drive the sensor to zero.
TEST(WeightedMultipleErrorLms, CancelsAToneInsideTheBandExactly) {
  FirModel plant;
  plant.dt = 1e-3;
  plant.taps = {Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1),
                Eigen::MatrixXd::Constant(1, 1, 0.8)};
  plant.truncation_error = Eigen::MatrixXd::Zero(1, 1);
  const double w = 2 * testing::kPi * 100.0 / 1000.0;
  const Eigen::Index n = 40000;
  Eigen::MatrixXd x(n, 1), d(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) {
    x(k, 0) = std::cos(w * static_cast<double>(k));
    d(k, 0) = 1.5 * std::cos(w * static_cast<double>(k) + 1.0);
  }
  MeLmsOptions o;
  o.taps = 4;
  o.error_band_low_hz = 50.0;
  o.error_band_high_hz = 200.0;
  o.mu_fraction = 0.05;
  auto lms = MakeMultipleErrorLms(plant, x, o);
  Eigen::VectorXd u(1), y(1);
  Eigen::VectorXd u_hist = Eigen::VectorXd::Zero(3);
  double last = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    lms->Command(x.row(k).transpose(), u);
    u_hist(2) = u_hist(1);
    u_hist(1) = u_hist(0);
    u_hist(0) = u(0);
    y(0) = d(k, 0) + 0.8 * u_hist(2);
    lms->Observe(y, u);
    last = std::abs(y(0));
  }
  EXPECT_LT(last, kWeightedCancelTol);
  EXPECT_NE(lms->Describe().find("error weighting: band-pass 50 - 200 Hz"), std::string::npos);
}

TEST(WeightedMultipleErrorLms, BandWithoutUpperEdgeIsRejected) {
  MeLmsOptions o;
  o.error_band_low_hz = 50.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("error band"), std::string::npos) << why;
}

}  // namespace
}  // namespace vibiso
