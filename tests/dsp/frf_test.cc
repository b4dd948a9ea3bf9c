// H1 FRF estimate: exact recovery with burst excitation, bounded bias with Hann windows,
// coherence under output noise against gamma^2 = S_signal / (S_signal + S_noise), singular
// inputs, and errors.
#include "vibiso/dsp/frf.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dsp_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::CaughtFrom;
using testing::Convolve;
using testing::ExamplePlantTaps;
using testing::FirResponse;
using ::testing::HasSubstr;
using testing::MatrixNear;
using testing::RandomNormal;

// Burst excitation (input zero over the plant's memory at each segment end), rectangular
// window, no overlap: each segment's output is exactly the circular convolution of its input,
// Y = G U per segment, so H1 = G up to rounding in the FFTs and the 2x2 solve (|G| ~ 1).
constexpr double kBurstTol = 1e-12;
// Continuous white noise through the Hann window: the segment-edge residual
// r(n) = sum_k g_k (w(n) - w(n-k)) u(n-k) has mean square (2 pi k / L)^2 / 3 of the windowed
// signal's per unit tap, ~1.8e-3 for k = 3, L = 256. It biases H only by O((k/L)^2) (the
// window's autocorrelation is flat at lag 0) and scatters it by ~sqrt(1.8e-3 / K) ~ 2.7e-3 for
// K = 255; the largest of 129 x 4 entries is ~3.5 of those, and 1.5e-2 (on |G| <= 2) is ~5.5.
constexpr double kHannTol = 1.5e-2;
// The residual bounds the unexplained power: 1 - gamma^2 <~ 1.8e-3 per bin; 5e-3 leaves margin.
constexpr double kHannCoherenceTol = 5e-3;
// Output-noise coherence: the per-bin standard deviation of the estimate is about
// sqrt(2) gamma (1 - gamma^2) / sqrt(K_eff) <= 0.545 / sqrt(970) = 0.0175 (Bendat & Piersol;
// K = 1023 segments, K_eff ~ 0.95 K for Hann at 50 % overlap) and its upward bias <= m / K = 0.002.
// Per bin: ~6 sd. Mean over the 126 (bin, output) values: the bias plus 5 sd of the mean,
// counting only half the bins as independent (adjacent Hann bins correlate).
constexpr double kCoherenceBinTol = 0.1;
constexpr double kCoherenceMeanTol = 0.002 + 5.0 * 0.0022;  // 0.0022 = 0.0175 / sqrt(63)
// Scaling an input by s scales S_uu, S_uy exactly by powers of s up to rounding, and the
// equilibrated solve makes H's column scale by 1/s with relative rounding only.
constexpr double kInvarianceTol = 1e-10;

WelchOptions BurstOptions(Eigen::Index L) {
  WelchOptions opt;
  opt.segment_length = L;
  opt.overlap = 0.0;
  opt.window = WindowKind::kRectangular;
  opt.remove_mean = false;
  return opt;
}

// White noise in each segment of L samples except its last `quiet` samples.
Eigen::MatrixXd BurstInput(Eigen::Index L, Eigen::Index segments, Eigen::Index quiet,
                           std::mt19937_64& rng) {
  Eigen::MatrixXd u = RandomNormal(L * segments, 2, rng);
  for (Eigen::Index k = 0; k < segments; ++k) u.middleRows(k * L + L - quiet, quiet).setZero();
  return u;
}

TEST(EstimateFrf, BurstExcitationRecoversFirPlantExactly) {
  std::mt19937_64 rng(21);
  const auto g = ExamplePlantTaps();
  const Eigen::Index L = 64;
  const double fs = 100.0;
  const Eigen::MatrixXd u = BurstInput(L, 40, static_cast<Eigen::Index>(g.size()) - 1, rng);
  const Eigen::MatrixXd y = Convolve(g, u);
  const FrfEstimate h = EstimateFrf(y, u, fs, BurstOptions(L));
  ASSERT_EQ(h.frequency_hz.size(), L / 2 + 1);
  ASSERT_EQ(h.outputs(), 2);
  ASSERT_EQ(h.inputs(), 2);
  EXPECT_EQ(h.segments, 40);
  for (Eigen::Index j = 0; j <= L / 2; ++j) {
    EXPECT_TRUE(MatrixNear(h.response[j], FirResponse(g, h.frequency_hz(j), fs), kBurstTol))
        << "bin " << j;
    EXPECT_NEAR(h.coherence(j, 0), 1.0, kBurstTol);
    EXPECT_NEAR(h.coherence(j, 1), 1.0, kBurstTol);
    EXPECT_GT(h.input_rcond(j), 0.3);  // independent inputs: (1 - |c|)/(1 + |c|), |c| ~ 1/sqrt(K)
  }
}

TEST(EstimateFrf, HannWindowedWhiteNoiseMatchesPlantWithinEdgeBias) {
  std::mt19937_64 rng(22);
  const auto g = ExamplePlantTaps();
  const double fs = 1.0;
  const Eigen::MatrixXd u = RandomNormal(1 << 15, 2, rng);
  const Eigen::MatrixXd y = Convolve(g, u);
  WelchOptions opt;
  opt.segment_length = 256;  // Hann, 50 % overlap
  // Without mean removal: per-segment mean removal adds its own edge residual at 0 Hz, where
  // the Hann window also passes only 1/3 of the power (1 - gamma^2 = 0.025 there, not 5e-4).
  opt.remove_mean = false;
  const FrfEstimate h = EstimateFrf(y, u, fs, opt);
  double worst = 0.0, worst_coherence = 0.0;
  for (Eigen::Index j = 0; j < h.frequency_hz.size(); ++j) {
    const Eigen::MatrixXcd err = h.response[j] - FirResponse(g, h.frequency_hz(j), fs);
    worst = std::max(worst, err.cwiseAbs().maxCoeff());
    worst_coherence = std::max(worst_coherence, 1.0 - h.coherence.row(j).minCoeff());
  }
  EXPECT_LT(worst, kHannTol);
  EXPECT_LT(worst_coherence, kHannCoherenceTol);
  // The error is not zero: this is an estimate, not an identity (guards against a test that
  // compares the estimator with itself).
  EXPECT_GT(worst, 1e-6);
}

TEST(EstimateFrf, OutputNoiseLowersCoherenceAsTheoryPredicts) {
  std::mt19937_64 rng(23);
  const auto g = ExamplePlantTaps();
  const double fs = 1.0, sigma_v = 1.0;
  const Eigen::MatrixXd u = RandomNormal(1 << 16, 2, rng);
  const Eigen::MatrixXd y = Convolve(g, u) + sigma_v * RandomNormal(u.rows(), 2, rng);
  WelchOptions opt;
  opt.segment_length = 128;
  const FrfEstimate h = EstimateFrf(y, u, fs, opt);
  ASSERT_EQ(h.segments, 1023);
  double worst = 0.0, mean_dev = 0.0, lowest = 1.0, highest = 0.0;
  int bins = 0;
  for (Eigen::Index j = 1; j < h.frequency_hz.size() - 1; ++j) {
    const Eigen::MatrixXcd G = FirResponse(g, h.frequency_hz(j), fs);
    for (int i = 0; i < 2; ++i) {
      // Unit-variance independent inputs: S_signal = sum_b |G_ib|^2 (2/fs one-sided), and the
      // noise S_noise = sigma_v^2 (2/fs); the factors cancel.
      const double signal = G.row(i).squaredNorm();
      const double gamma2 = signal / (signal + sigma_v * sigma_v);
      lowest = std::min(lowest, gamma2);
      highest = std::max(highest, gamma2);
      const double dev = h.coherence(j, i) - gamma2;
      worst = std::max(worst, std::abs(dev));
      mean_dev += dev;
      ++bins;
    }
  }
  mean_dev /= bins;
  // The plant spans a useful range of coherences, so the comparison means something.
  ASSERT_LT(lowest, 0.3);
  ASSERT_GT(highest, 0.75);
  EXPECT_LT(worst, kCoherenceBinTol);
  EXPECT_LT(std::abs(mean_dev), kCoherenceMeanTol);
}

TEST(EstimateFrf, ZeroInputGivesNanAndZeroRcondWithoutThrowing) {
  std::mt19937_64 rng(24);
  Eigen::MatrixXd u = RandomNormal(4096, 2, rng);
  u.col(1).setZero();
  const Eigen::MatrixXd y = Convolve(ExamplePlantTaps(), u);
  WelchOptions opt;
  opt.segment_length = 128;
  FrfEstimate h;
  ASSERT_NO_THROW(h = EstimateFrf(y, u, 1.0, opt));
  for (Eigen::Index j = 0; j < h.frequency_hz.size(); ++j) {
    EXPECT_EQ(h.input_rcond(j), 0.0);
    EXPECT_TRUE(std::isnan(h.response[j](0, 0).real()));
    EXPECT_TRUE(std::isnan(h.coherence(j, 1)));
  }
}

TEST(EstimateFrf, FullyCorrelatedInputsAreSingular) {
  std::mt19937_64 rng(25);
  Eigen::MatrixXd u = RandomNormal(4096, 2, rng);
  u.col(1) = -3.0 * u.col(0);
  const Eigen::MatrixXd y = Convolve(ExamplePlantTaps(), u);
  WelchOptions opt;
  opt.segment_length = 128;
  const FrfEstimate h = EstimateFrf(y, u, 1.0, opt);
  for (Eigen::Index j = 0; j < h.frequency_hz.size(); ++j) {
    EXPECT_EQ(h.input_rcond(j), 0.0) << "bin " << j;
    EXPECT_TRUE(std::isnan(h.response[j](1, 1).imag()));
  }
}

TEST(EstimateFrf, RectangularWindowWithMeanRemovalIsSingularOnlyAtDc) {
  std::mt19937_64 rng(26);
  const Eigen::MatrixXd u = RandomNormal(4096, 2, rng);
  const Eigen::MatrixXd y = Convolve(ExamplePlantTaps(), u);
  WelchOptions opt;
  opt.segment_length = 128;
  opt.window = WindowKind::kRectangular;  // remove_mean = true: X(0) is rounding only
  const FrfEstimate h = EstimateFrf(y, u, 1.0, opt);
  EXPECT_EQ(h.input_rcond(0), 0.0);
  EXPECT_TRUE(std::isnan(h.response[0](0, 0).real()));
  for (Eigen::Index j = 1; j < h.frequency_hz.size(); ++j) {
    EXPECT_GT(h.input_rcond(j), 0.1) << "bin " << j;
    EXPECT_TRUE(h.response[j].allFinite()) << "bin " << j;
  }
}

TEST(EstimateFrf, LargeOffsetWithoutMeanRemovalDoesNotMaskTheExcitation) {
  // An offset 1e6 times the excitation puts ~1e14 times more power at 0 Hz than in any other
  // bin; the "unexcited" test compares with the strongest bin above 0 Hz, so the band survives.
  std::mt19937_64 rng(28);
  const std::vector<Eigen::MatrixXd> g = {Eigen::MatrixXd::Constant(1, 1, 0.5),
                                          Eigen::MatrixXd::Constant(1, 1, 0.25)};
  const Eigen::MatrixXd u_all = (RandomNormal(8193, 1, rng).array() + 1e6).matrix();
  // Drop the first sample: starting from rest, y(0) lacks 0.25e6 of offset, a huge transient.
  const Eigen::MatrixXd y = Convolve(g, u_all).bottomRows(8192), u = u_all.bottomRows(8192);
  WelchOptions opt;
  opt.segment_length = 64;
  opt.window = WindowKind::kRectangular;  // no leakage of the offset out of 0 Hz
  opt.remove_mean = false;
  const FrfEstimate h = EstimateFrf(y, u, 1.0, opt);
  for (Eigen::Index j = 1; j < h.frequency_hz.size(); ++j) {
    EXPECT_EQ(h.input_rcond(j), 1.0);  // one input: C = [1]
    // Rectangular-window edge bias O(k / L) = 1/64 on |G| <= 0.75.
    EXPECT_LT(std::abs(h.response[j](0, 0) - FirResponse(g, h.frequency_hz(j), 1.0)(0, 0)), 0.05)
        << "bin " << j;
  }
}

TEST(EstimateFrf, IsInvariantToInputUnits) {
  // Input 0 in "kN" instead of "N": H's column 0 scales by 1e3, rcond and coherence do not move.
  std::mt19937_64 rng(27);
  const Eigen::MatrixXd u = RandomNormal(8192, 2, rng);
  const Eigen::MatrixXd y = Convolve(ExamplePlantTaps(), u) + 0.3 * RandomNormal(8192, 2, rng);
  Eigen::MatrixXd u_scaled = u;
  u_scaled.col(0) *= 1e-3;
  WelchOptions opt;
  opt.segment_length = 256;
  const FrfEstimate a = EstimateFrf(y, u, 1.0, opt);
  const FrfEstimate b = EstimateFrf(y, u_scaled, 1.0, opt);
  for (Eigen::Index j = 0; j < a.frequency_hz.size(); ++j) {
    Eigen::MatrixXcd expect = a.response[j];
    expect.col(0) *= 1e3;
    EXPECT_LE((b.response[j] - expect).cwiseAbs().maxCoeff(),
              kInvarianceTol * expect.cwiseAbs().maxCoeff());
    EXPECT_NEAR(b.input_rcond(j), a.input_rcond(j), kInvarianceTol);
    EXPECT_TRUE(MatrixNear(b.coherence.row(j), a.coherence.row(j), kInvarianceTol));
  }
}

TEST(EstimateFrf, NoInputsIsInputError) {
  const Error e = CaughtFrom([] {
    EstimateFrf(Eigen::MatrixXd::Ones(100, 1), Eigen::MatrixXd(100, 0), 1.0, WelchOptions());
  });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_STREQ(e.what(), "EstimateFrf: needs at least one input channel (u has 0 columns)");
}

TEST(EstimateFrf, BadShapesAndDataAreInputErrors) {
  const Eigen::MatrixXd u = Eigen::MatrixXd::Ones(100, 2);
  Error e = CaughtFrom([&] { EstimateFrf(Eigen::MatrixXd::Ones(99, 1), u, 1.0, WelchOptions()); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("y has 99 samples but u has 100"));
  e = CaughtFrom([&] { EstimateFrf(Eigen::MatrixXd(100, 0), u, 1.0, WelchOptions()); });
  EXPECT_THAT(e.what(), HasSubstr("y has 0 columns"));
  Eigen::MatrixXd y = Eigen::MatrixXd::Ones(100, 1);
  y(7, 0) = INFINITY;
  e = CaughtFrom([&] { EstimateFrf(y, u, 1.0, WelchOptions()); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("y column 0 has a non-finite value at sample 7"));
  WelchOptions one_segment;
  one_segment.segment_length = 100;
  e = CaughtFrom([&] { EstimateFrf(Eigen::MatrixXd::Ones(100, 1), u, 1.0, one_segment); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), HasSubstr("1 Welch segment(s) for 2 inputs"));
}

}  // namespace
}  // namespace vibiso
