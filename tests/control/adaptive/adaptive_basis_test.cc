#include "vibiso/control/adaptive/adaptive_basis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "clear_box_test_util.h"
#include "test_util.h"
#include "vibiso/control/adaptive/sine_cosine.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr double kBasisFs = 1000.0;
// Noise-free, exact model: the regression is consistent and the cancelling phasor is reached
// up to the ridge's pull (1e-5 of the prior against ~1e3 samples of information) and the
// forgotten prior.
constexpr double kBasisPhasorTol = 1e-5;
// The paper's claim, in the lead's acceptance form: at least 10 dB better than sine/cosine
// with 1 s updates over a fast ramp.
constexpr double kRampAdvantageDb = 10.0;

Eigen::VectorXd RampPhase(Eigen::Index n, double f0, double f1, double t0, double rate_hz_s) {
  Eigen::VectorXd phase(n);
  double ph = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    phase(k) = ph;
    const double t = k / kBasisFs;
    const double f = t < t0 ? f0 : std::min(f1, f0 + rate_hz_s * (t - t0));
    ph += 2.0 * testing::kPi * f / kBasisFs;
  }
  return phase;
}

TEST(ClearBoxAdaptiveBasis, SynthesisesTheExactCancellingPhasor) {
  // eta = Abar d, so at one tone E = Abar(w) D and u = sum Psi_i eta(k - Delta_i) has the phasor
  // U = sum Psi_i E e^{-i w Delta_i}; cancellation needs U = -Bbar(w)^-1 Abar(w) D.
  const ArxModel plant = testing::TwoByTwoPlant(kBasisFs);
  const double hz = 37.0, w = 2.0 * testing::kPi * hz / kBasisFs;
  const Eigen::VectorXcd D = testing::TwoByTwoDisturbancePhasor();
  Eigen::VectorXd phase(4000);
  for (Eigen::Index k = 0; k < 4000; ++k) phase(k) = w * k;
  ClearBoxAdaptiveBasis controller(plant, kBasisFs, AdaptiveBasisOptions{});
  const Eigen::MatrixXd y =
      testing::RunArxLoop(plant, testing::ToneFromPhase(phase, D), controller);
  const Eigen::VectorXd c = testing::CoefficientsOf(controller);
  const Eigen::VectorXcd E = testing::ArxA(plant, w) * D;
  Eigen::VectorXcd U = Eigen::VectorXcd::Zero(2);
  for (std::size_t i = 0; i < controller.delays().size(); ++i) {
    // Psi_i is block i of the documented order, 2 x 2 column-major.
    const Eigen::Map<const Eigen::MatrixXd> psi(c.data() + i * 4, 2, 2);
    U += psi.cast<std::complex<double>>() * E * std::polar(1.0, -w * controller.delays()[i]);
  }
  const Eigen::VectorXcd expected = testing::CancellingPhasor(plant, w, D);
  testing::ExpectCancelledTone(U, expected, y, kBasisPhasorTol);
}

TEST(ClearBoxAdaptiveBasis, FollowsARampThatDefeatsSineCosine) {
  // 50 Hz for 2 s, 40 Hz/s to 90 Hz, hold: the Agrawal & Chen Fig. 8/9 comparison.
  const ArxModel plant = testing::SisoPlant(kBasisFs);
  Eigen::VectorXcd D(1);
  D << 1.0;
  const Eigen::MatrixXd d = testing::ToneFromPhase(RampPhase(4000, 50.0, 90.0, 2.0, 40.0), D);
  ClearBoxAdaptiveBasis basis(plant, kBasisFs, AdaptiveBasisOptions{});
  SineCosineOptions so;
  so.frequencies_hz = {50.0};
  ClearBoxSineCosine sincos(plant, kBasisFs, so);
  const double rb = testing::RmsRows(testing::RunArxLoop(plant, d, basis), 2000, 1000);
  const double rs = testing::RmsRows(testing::RunArxLoop(plant, d, sincos), 2000, 1000);
  EXPECT_GE(20.0 * std::log10(rs / rb), kRampAdvantageDb) << "basis " << rb << ", sincos " << rs;
}

TEST(ClearBoxAdaptiveBasis, RejectsDelaysBreakingEq20NamingTheGuidelineAndPair) {
  AdaptiveBasisOptions options;
  options.delays = {2, 4, 6};
  try {
    ClearBoxAdaptiveBasis controller(testing::SisoPlant(kBasisFs), kBasisFs, options);
    FAIL() << "expected a UsageError";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(m.find("basis.delays"), std::string::npos) << m;
    EXPECT_NE(m.find("eq. 20c"), std::string::npos) << m;
    EXPECT_NE(m.find("Delta_1 = 2"), std::string::npos) << m;
  }
}

TEST(ClearBoxAdaptiveBasis, GeneratesTwoFPlusOneDelaysAndDescribesThem) {
  AdaptiveBasisOptions options;
  options.frequencies = 2;
  ClearBoxAdaptiveBasis controller(testing::TwoByTwoPlant(kBasisFs), kBasisFs, options);
  EXPECT_EQ(controller.delays(), (std::vector<int>{1, 2, 4, 8, 13}));
  EXPECT_EQ(controller.CoefficientCount(), 5 * 2 * 2);
  const std::string d = controller.Describe();
  EXPECT_NE(d.find("delays (samples): 1 2 4 8 13"), std::string::npos) << d;
  EXPECT_NE(d.find("all guidelines hold"), std::string::npos) << d;
}

TEST(ClearBoxAdaptiveBasis, ReportsSizesAndStartsHealthy) {
  ClearBoxAdaptiveBasis controller(testing::TwoByTwoPlant(kBasisFs), kBasisFs,
                                   AdaptiveBasisOptions{});
  EXPECT_EQ(controller.method(), "basis");
  EXPECT_EQ(controller.sensors(), 2);
  EXPECT_EQ(controller.actuators(), 2);
  EXPECT_EQ(controller.references(), 0);
  EXPECT_TRUE(controller.TrackedNames().empty());
  EXPECT_TRUE(controller.Healthy(nullptr));
}

TEST(ClearBoxAdaptiveBasis, FrozenKeepsItsCoefficients) {
  const ArxModel plant = testing::SisoPlant(kBasisFs);
  Eigen::VectorXcd D(1);
  D << 1.0;
  Eigen::VectorXd phase(600);
  for (Eigen::Index k = 0; k < 600; ++k) phase(k) = 2.0 * testing::kPi * 50.0 * k / kBasisFs;
  ClearBoxAdaptiveBasis controller(plant, kBasisFs, AdaptiveBasisOptions{});
  controller.Freeze(true);
  Eigen::MatrixXd u;
  testing::RunArxLoop(plant, testing::ToneFromPhase(phase, D), controller, &u);
  const Eigen::VectorXd c = testing::CoefficientsOf(controller);
  EXPECT_EQ(c.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(u.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace vibiso
