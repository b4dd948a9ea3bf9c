#include "vibiso/dsp/tone_phasor.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::CaughtFrom;
using testing::MatrixNear;

// Synthetic tones through a DFT / a QR solve of a few thousand samples: rounding only (~1e-14
// relative); 1e-11 leaves room for the phase of k0 ~ 1e6 (w k0 ~ 1e6 rad, reduced in cycles).
constexpr double kExactTol = 1e-11;
// The naive bin of a tone 3.7 bins away from another picks up |sin(pi 3.7) / (pi 3.7)| ~ 0.07 of
// the other tone's amplitude (1.2 here: ~0.08, the Dirichlet kernel): well above this floor.
constexpr double kPhasorLeakageFloor = 0.05;

constexpr double kFs = 2000.0;
const std::vector<double> kUqpTones = {60.0, 75.0, 95.0, 120.0, 150.0};

// x(k) = offset_c + sum_i Re(a(i, c) e^{i 2 pi f_i k / fs}) for k = k0 .. k0 + n - 1, evaluated
// with the phase reduced in whole cycles (k f / fs exact for the integer-Hz tones here).
Eigen::MatrixXd Tones(const std::vector<double>& f, const Eigen::MatrixXcd& a,
                      const Eigen::VectorXd& offset, long long k0, Eigen::Index n) {
  Eigen::MatrixXd x(n, a.cols());
  for (Eigen::Index c = 0; c < a.cols(); ++c) {
    for (Eigen::Index k = 0; k < n; ++k) {
      double v = offset(c);
      for (std::size_t i = 0; i < f.size(); ++i) {
        const long double cycles = static_cast<long double>(f[i]) / kFs * (k0 + k);
        const double phase = 2.0 * M_PI * static_cast<double>(cycles - std::floor(cycles));
        v += std::real(a(static_cast<Eigen::Index>(i), c) * std::polar(1.0, phase));
      }
      x(k, c) = v;
    }
  }
  return x;
}

Eigen::MatrixXcd RandomPhasors(Eigen::Index f, Eigen::Index c, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXcd a(f, c);
  for (Eigen::Index j = 0; j < c; ++j) {
    for (Eigen::Index i = 0; i < f; ++i) a(i, j) = {normal(rng), normal(rng)};
  }
  return a;
}

// Random phasors of tones f on offset.size() channels, a window of n samples from k0: the
// estimator takes the path `synchronous` says and recovers the phasors to rounding.
void ExpectExactRecovery(const std::vector<double>& f, const Eigen::VectorXd& offset,
                         Eigen::Index n, long long k0, bool synchronous, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Index tones = static_cast<Eigen::Index>(f.size()), channels = offset.size();
  const Eigen::MatrixXcd a = RandomPhasors(tones, channels, rng);
  TonePhasorEstimator est(f, kFs, n, channels);
  ASSERT_EQ(est.synchronous(), synchronous);
  Eigen::MatrixXcd out(tones, channels);
  est.Estimate(Tones(f, a, offset, k0, n), k0, out);
  EXPECT_TRUE(MatrixNear(out, a, kExactTol));
}

TEST(TonePhasorEstimator, SynchronousWindowRecoversPhasorsExactlyByFft) {
  ExpectExactRecovery(kUqpTones, Eigen::Vector3d(0.7, -2.0, 0.1), 400, 1234, true, 11);
}

TEST(TonePhasorEstimator, NonSynchronousWindowRecoversPhasorsExactlyByJointFit) {
  ExpectExactRecovery({60.3, 97.7, 151.13}, Eigen::Vector2d(1.5, -0.3), 1001, 777, false, 12);
}

TEST(TonePhasorEstimator, PhasorsAreReferredToAbsoluteSampleZeroOnBothPaths) {
  std::mt19937_64 rng(13);
  const std::vector<double> off_bin = {61.7, 118.2};
  for (const auto& f : {kUqpTones, off_bin}) {
    const Eigen::Index n = 400;
    const Eigen::MatrixXcd a = RandomPhasors(static_cast<Eigen::Index>(f.size()), 1, rng);
    TonePhasorEstimator est(f, kFs, n, 1);
    Eigen::MatrixXcd out(a.rows(), 1);
    for (long long k0 : {0LL, 1LL, 137LL, 1000003LL}) {
      est.Estimate(Tones(f, a, Eigen::VectorXd::Zero(1), k0, n), k0, out);
      EXPECT_TRUE(MatrixNear(out, a, kExactTol))
          << "k0 = " << k0 << (est.synchronous() ? " (FFT)" : " (joint fit)");
    }
  }
}

TEST(TonePhasorEstimator, JointFitRemovesTheLeakageANaiveBinWouldSuffer) {
  // 100 Hz sits on bin 20 of a 400-sample window (5 Hz bins); 118.5 Hz, 3.7 bins away, does
  // not, so its leakage lands on bin 20. The estimator takes the joint fit and stays exact.
  const std::vector<double> f = {100.0, 118.5};
  Eigen::MatrixXcd a(2, 1);
  a << std::complex<double>(1.0, 0.5), std::complex<double>(-0.8, 0.9);
  const long long k0 = 3000;
  const Eigen::MatrixXd x = Tones(f, a, Eigen::VectorXd::Zero(1), k0, 400);
  TonePhasorEstimator est(f, kFs, 400, 1);
  ASSERT_FALSE(est.synchronous());
  Eigen::MatrixXcd out(2, 1);
  est.Estimate(x, k0, out);
  const double fit_error = std::abs(out(0, 0) - a(0, 0));

  // The naive estimate: (2 / N) X(20) e^{-i w k0}, the DFT written out.
  std::complex<double> bin = 0.0;
  for (int n = 0; n < 400; ++n) bin += x(n, 0) * std::polar(1.0, -2.0 * M_PI * 20.0 * n / 400.0);
  const double w = 2.0 * M_PI * 100.0 / kFs;
  const std::complex<double> naive =
      2.0 / 400.0 * bin * std::polar(1.0, -std::fmod(w * static_cast<double>(k0), 2.0 * M_PI));
  const double naive_error = std::abs(naive - a(0, 0));
  EXPECT_LT(fit_error, kExactTol);
  EXPECT_GT(naive_error, kPhasorLeakageFloor);
  RecordProperty("naive_bin_error", std::to_string(naive_error));
  std::printf(
      "[ figures  ] 100 Hz phasor error, 118.5 Hz tone beside it: naive bin %.3g "
      "(%.1f %% of |a|), joint fit %.2g\n",
      naive_error, 100.0 * naive_error / std::abs(a(0, 0)), fit_error);
}

TEST(TonePhasorEstimator, SynchronousTonesOnDistinctBinsDoNotLeak) {
  // Adjacent bins (100 and 105 Hz at N = 400) are still exact on the FFT path.
  const std::vector<double> f = {100.0, 105.0};
  Eigen::MatrixXcd a(2, 1);
  a << std::complex<double>(0.3, -1.0), std::complex<double>(2.0, 0.25);
  TonePhasorEstimator est(f, kFs, 400, 1);
  ASSERT_TRUE(est.synchronous());
  Eigen::MatrixXcd out(2, 1);
  est.Estimate(Tones(f, a, Eigen::VectorXd::Constant(1, 3.0), 41, 400), 41, out);
  EXPECT_TRUE(MatrixNear(out, a, kExactTol));
}

TEST(WholePeriodWindow, FindsTheSmallestWholePeriodWindowOfTheUqpTones) {
  // 60, 75, 95, 120, 150 Hz at 2 kHz: periods of 100/3, 80/3, 400/19, 50/3, 40/3 samples, so
  // the least common whole window is lcm(100, 80, 400, 50, 40) = 400 samples (0.2 s).
  EXPECT_EQ(WholePeriodWindow(kUqpTones, kFs, 1, 4000), 400);
  EXPECT_EQ(WholePeriodWindow(kUqpTones, kFs, 200, 4000), 400);
  EXPECT_EQ(WholePeriodWindow(kUqpTones, kFs, 401, 4000), 800);
  EXPECT_EQ(WholePeriodWindow({120.0}, kFs, 1, 4000), 50);  // 3 cycles
  EXPECT_TRUE(TonePhasorEstimator(kUqpTones, kFs, 800, 1).synchronous());
  EXPECT_FALSE(TonePhasorEstimator(kUqpTones, kFs, 401, 1).synchronous());
}

TEST(WholePeriodWindow, ReturnsZeroWhenNoWindowInTheRangeHoldsWholePeriods) {
  EXPECT_EQ(WholePeriodWindow(kUqpTones, kFs, 401, 799), 0);
  EXPECT_EQ(WholePeriodWindow({60.0, 60.001}, kFs, 1, 4000), 0);      // needs 2e6 samples
  EXPECT_EQ(WholePeriodWindow({100.0 * M_SQRT2}, kFs, 1, 10000), 0);  // irrational f / fs
  // Half a cycle per sample pair: 500 Hz at 1 kHz would sit on the Nyquist bin, excluded by
  // f < fs / 2 already; 250 Hz needs N = 4 (bin 1 of 4, below N / 2).
  EXPECT_EQ(WholePeriodWindow({250.0}, 1000.0, 1, 100), 4);
}

TEST(WholePeriodWindow, RejectsBadFrequenciesAndRanges) {
  EXPECT_NE(std::string(CaughtFrom([] {
                          WholePeriodWindow({60.0, 1000.0}, kFs, 1, 10);
                        }).what())
                .find("frequencies_hz[2]"),
            std::string::npos);
  EXPECT_NE(std::string(CaughtFrom([] { WholePeriodWindow({-1.0}, kFs, 1, 10); }).what())
                .find("frequencies_hz[1]"),
            std::string::npos);
  EXPECT_NE(
      std::string(CaughtFrom([] { WholePeriodWindow({60.0}, 0.0, 1, 10); }).what()).find("fs"),
      std::string::npos);
  EXPECT_NE(std::string(CaughtFrom([] { WholePeriodWindow({60.0}, kFs, 20, 10); }).what())
                .find("min_samples"),
            std::string::npos);
  EXPECT_EQ(CaughtFrom([] { WholePeriodWindow({60.0}, kFs, 0, 10); }).kind(), ErrorKind::kUsage);
}

TEST(TonePhasorEstimator, RejectsBadConstruction) {
  auto message = [](const std::function<void()>& f) {
    const Error e = CaughtFrom(f);
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    return std::string(e.what());
  };
  EXPECT_NE(message([] { TonePhasorEstimator({}, kFs, 10, 1); }).find("frequencies_hz"),
            std::string::npos);
  EXPECT_NE(message([] {
              TonePhasorEstimator({60.0, 0.0}, kFs, 10, 1);
            }).find("frequencies_hz[2]"),
            std::string::npos);
  EXPECT_NE(message([] {
              TonePhasorEstimator({60.0, 70.0, 60.0}, kFs, 100, 1);
            }).find("frequencies_hz[3]"),
            std::string::npos);
  EXPECT_NE(message([] {
              TonePhasorEstimator({60.0, 70.0}, kFs, 4, 1);
            }).find("window"),
            std::string::npos);
  EXPECT_NE(message([] { TonePhasorEstimator({60.0}, kFs, 10, 0); }).find("channels"),
            std::string::npos);
  EXPECT_NE(message([] { TonePhasorEstimator({60.0}, -1.0, 10, 1); }).find("fs"),
            std::string::npos);
  // 1e-8 Hz apart over 0.2 s (condition number ~5e8): inseparable; the message names the pair.
  EXPECT_NE(message([] {
              TonePhasorEstimator({60.0, 60.00000001}, kFs, 400, 1);
            }).find("frequencies_hz[1] and [2]"),
            std::string::npos);
}

TEST(TonePhasorEstimator, RejectsWindowsAndOutputsOfTheWrongShape) {
  TonePhasorEstimator est({60.0, 75.0}, kFs, 400, 2);
  Eigen::MatrixXcd out(2, 2);
  EXPECT_NE(
      std::string(CaughtFrom([&] { est.Estimate(Eigen::MatrixXd::Zero(399, 2), 0, out); }).what())
          .find("expected window x channels = 400 x 2"),
      std::string::npos);
  EXPECT_NE(
      std::string(CaughtFrom([&] { est.Estimate(Eigen::MatrixXd::Zero(400, 3), 0, out); }).what())
          .find("400 x 2"),
      std::string::npos);
  Eigen::MatrixXcd small(1, 2);
  EXPECT_NE(
      std::string(CaughtFrom([&] { est.Estimate(Eigen::MatrixXd::Zero(400, 2), 0, small); }).what())
          .find("tones x channels = 2 x 2"),
      std::string::npos);
}

TEST(TonePhasorEstimator, MovesKeepTheEstimator) {
  TonePhasorEstimator a({60.0}, kFs, 100, 1);
  TonePhasorEstimator b = std::move(a);
  EXPECT_EQ(b.window(), 100);
  EXPECT_EQ(b.channels(), 1);
  EXPECT_TRUE(b.synchronous());
  EXPECT_EQ(b.frequencies_hz().size(), 1u);
  Eigen::MatrixXcd a1(1, 1);
  a1 << std::complex<double>(0.5, 0.5);
  Eigen::MatrixXcd out(1, 1);
  b.Estimate(Tones({60.0}, a1, Eigen::VectorXd::Zero(1), 5, 100), 5, out);
  EXPECT_TRUE(MatrixNear(out, a1, kExactTol));
}

}  // namespace
}  // namespace vibiso
