#include "vibiso/control/adaptive/sine_cosine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "clear_box_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr double kSineCosineFs = 1000.0;
// Noise-free and the model exact: the regression is consistent, so a_i, b_i converge to the
// closed form up to the prior's pull (automatic gain 1e3: 0.999^4000 / (1e3 x ~1000 rows in
// memory) ~ 2e-8 relative after 4000 samples) and the last start-up transients.
constexpr double kSineCosinePhasorTol = 1e-6;
// Phase increments are sums of two doubles of size < 2 pi: rounding only.
constexpr double kPhaseStepTol = 1e-12;

double Wrap(double a) { return std::remainder(a, 2.0 * testing::kPi); }

Eigen::VectorXd LinearPhase(double hz, Eigen::Index n) {
  Eigen::VectorXd phase(n);
  for (Eigen::Index k = 0; k < n; ++k) phase(k) = 2.0 * testing::kPi * hz * k / kSineCosineFs;
  return phase;
}

TEST(ClearBoxSineCosine, ConvergesToTheExactCancellingAmplitudeAndPhase) {
  // d = Re(D e^{i w k}) at the sensors of y = G u + d, G = Abar^-1 Bbar: the cancelling input is
  // U = -Bbar(w)^-1 Abar(w) D, and u = a cos + b sin = Re((a - i b) e^{i w k}).
  const ArxModel plant = testing::TwoByTwoPlant(kSineCosineFs);
  const double hz = 37.0, w = 2.0 * testing::kPi * hz / kSineCosineFs;
  const Eigen::VectorXcd D = testing::TwoByTwoDisturbancePhasor();
  SineCosineOptions options;
  options.frequencies_hz = {hz};
  options.track = false;
  ClearBoxSineCosine controller(plant, kSineCosineFs, options);
  const Eigen::MatrixXd y =
      testing::RunArxLoop(plant, testing::ToneFromPhase(LinearPhase(hz, 4000), D), controller);
  const Eigen::VectorXd c = testing::CoefficientsOf(controller);
  const Eigen::VectorXcd expected = testing::CancellingPhasor(plant, w, D);
  const Eigen::VectorXcd got =
      c.head(2).cast<std::complex<double>>() -
      std::complex<double>(0.0, 1.0) * c.tail(2).cast<std::complex<double>>();
  testing::ExpectCancelledTone(got, expected, y, kSineCosinePhasorTol);
}

TEST(ClearBoxSineCosine, FrequencyUpdateKeepsThePhaseContinuous) {
  // Start 0.4 Hz off, update every 0.5 s: every step advances the phase by the frequency in
  // use at that step, including the steps at which the estimate changes.
  const ArxModel plant = testing::SisoPlant(kSineCosineFs);
  Eigen::VectorXcd D(1);
  D << 1.0;
  SineCosineOptions options;
  options.frequencies_hz = {50.0};
  options.tracker.update_interval_s = 0.5;
  options.tracker.window_s = 0.5;
  ClearBoxSineCosine controller(plant, kSineCosineFs, options);
  const Eigen::MatrixXd d = testing::ToneFromPhase(LinearPhase(50.4, 2000), D);
  Eigen::VectorXd x(0), u(1), y(1);
  double worst = 0.0, largest_change = 0.0;
  for (Eigen::Index k = 0; k < d.rows(); ++k) {
    const double before = controller.phases_rad()(0);
    const double f = controller.frequencies_hz()[0];
    controller.Command(x, u);
    worst = std::max(worst, std::abs(Wrap(controller.phases_rad()(0) - before -
                                          2.0 * testing::kPi * f / kSineCosineFs)));
    y(0) = d(k, 0);  // open loop (u not applied) is enough for the phase property
    controller.Observe(y, Eigen::VectorXd::Zero(1));
    largest_change = std::max(largest_change, std::abs(controller.frequencies_hz()[0] - f));
  }
  EXPECT_LE(worst, kPhaseStepTol);
  EXPECT_GT(largest_change, 0.3);  // an update did move the frequency
}

TEST(ClearBoxSineCosine, TracksAnOffsetStartFrequencyAndThenCancels) {
  const ArxModel plant = testing::SisoPlant(kSineCosineFs);
  Eigen::VectorXcd D(1);
  D << std::polar(1.0, 0.5);
  SineCosineOptions options;
  options.frequencies_hz = {50.0};
  options.tracker.update_interval_s = 0.5;
  options.tracker.window_s = 0.5;
  ClearBoxSineCosine controller(plant, kSineCosineFs, options);
  const Eigen::MatrixXd y =
      testing::RunArxLoop(plant, testing::ToneFromPhase(LinearPhase(50.37, 4000), D), controller);
  // The tone fit on 500 noise-free samples is exact to ~1e-9 Hz; a residual phase drift of
  // 2 pi 1e-9 Hz x 4 s is negligible against the 1e-4 allowed here.
  EXPECT_NEAR(controller.frequencies_hz()[0], 50.37, 1e-6);
  EXPECT_LE(testing::RmsRows(y, 3500, 500), 1e-4);
}

TEST(ClearBoxSineCosine, CommandsZeroUntilTheFirstEstimateWithoutStartFrequencies) {
  const ArxModel plant = testing::SisoPlant(kSineCosineFs);
  SineCosineOptions options;
  options.tones = 1;
  options.tracker.update_interval_s = 0.25;
  options.tracker.window_s = 0.25;
  ClearBoxSineCosine controller(plant, kSineCosineFs, options);
  Eigen::VectorXcd D(1);
  D << 1.0;
  Eigen::MatrixXd u;
  testing::RunArxLoop(plant, testing::ToneFromPhase(LinearPhase(60.0, 1000), D), controller, &u);
  // eta is valid from sample p = 2; the first window closes 250 exact etas later.
  EXPECT_EQ(u.topRows(252).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(u.bottomRows(100).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_NEAR(controller.frequencies_hz()[0], 60.0, 1e-6);
}

TEST(ClearBoxSineCosine, DegradesOnAFastRampAsThePaperReports) {
  // 50 Hz for 2 s, then 40 Hz/s to 90 Hz: with 1 s batch updates the basis frequency is up to
  // 40 Hz off during the ramp, and the residual stays at the uncontrolled level or above
  // (Agrawal & Chen 2004, Fig. 8). By design: this must not be hidden.
  const ArxModel plant = testing::SisoPlant(kSineCosineFs);
  const Eigen::Index n = 4000;
  Eigen::VectorXd phase(n);
  double ph = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    phase(k) = ph;
    const double t = k / kSineCosineFs;
    const double f = t < 2.0 ? 50.0 : std::min(90.0, 50.0 + 40.0 * (t - 2.0));
    ph += 2.0 * testing::kPi * f / kSineCosineFs;
  }
  Eigen::VectorXcd D(1);
  D << 1.0;
  const Eigen::MatrixXd d = testing::ToneFromPhase(phase, D);
  SineCosineOptions options;
  options.frequencies_hz = {50.0};
  ClearBoxSineCosine controller(plant, kSineCosineFs, options);
  const Eigen::MatrixXd y = testing::RunArxLoop(plant, d, controller);
  EXPECT_LE(testing::RmsRows(y, 1500, 500), 1e-4);  // the hold is cancelled
  EXPECT_GE(testing::RmsRows(y, 2000, 1000), 0.5 * testing::RmsRows(d, 2000, 1000));
}

TEST(ClearBoxSineCosine, ReportsSizesCoefficientsAndFrequencies) {
  const ArxModel plant = testing::TwoByTwoPlant(kSineCosineFs);
  SineCosineOptions options;
  options.frequencies_hz = {37.0, 120.0};
  ClearBoxSineCosine controller(plant, kSineCosineFs, options);
  EXPECT_EQ(controller.sensors(), 2);
  EXPECT_EQ(controller.actuators(), 2);
  EXPECT_EQ(controller.references(), 0);
  EXPECT_EQ(controller.CoefficientCount(), 2 * 2 * 2);
  EXPECT_EQ(controller.TrackedNames(), (std::vector<std::string>{"f1_hz", "f2_hz"}));
  Eigen::VectorXd f(2);
  controller.Tracked(f);
  EXPECT_EQ(f(1), 120.0);
  EXPECT_TRUE(controller.Healthy(nullptr));
  EXPECT_NE(controller.Describe().find("37 120"), std::string::npos) << controller.Describe();
}

TEST(ClearBoxSineCosine, RejectsAFrequencyAboveNyquistNamingIt) {
  SineCosineOptions options;
  options.frequencies_hz = {50.0, 600.0};
  try {
    ClearBoxSineCosine controller(testing::SisoPlant(kSineCosineFs), kSineCosineFs, options);
    FAIL() << "expected a UsageError";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("sincos.frequencies_hz[2]"), std::string::npos)
        << e.what();
  }
}

TEST(ClearBoxSineCosine, RejectsAModelSampledAtAnotherRate) {
  SineCosineOptions options;
  options.frequencies_hz = {50.0};
  EXPECT_THROW(ClearBoxSineCosine(testing::SisoPlant(2000.0), kSineCosineFs, options), Error);
}

}  // namespace
}  // namespace vibiso
