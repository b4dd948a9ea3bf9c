#include "vibiso/dsp/known_tones.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr double kKnownTonesFs = 2400.0;
// Noise-free tones through one QR solve of 6000 samples: rounding only (~1e-13 of the 2 V
// amplitudes); the sample phase is reduced in whole cycles, so a k0 of 1e6 costs nothing.
constexpr double kKnownTonesExactTol = 1e-10;

// sum_i Re(a_ic e^{i 2 pi f_i k / fs}) for record samples k = k0 .. k0 + n - 1.
Eigen::MatrixXd TonesAt(const std::vector<double>& f, const Eigen::MatrixXcd& a, long long k0,
                        Eigen::Index n) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, a.cols());
  for (std::size_t i = 0; i < f.size(); ++i) {
    for (Eigen::Index k = 0; k < n; ++k) {
      const long double cycles =
          static_cast<long double>(f[i]) / kKnownTonesFs * static_cast<long double>(k0 + k);
      const double phase =
          static_cast<double>(6.28318530717958647692L * (cycles - std::floor(cycles)));
      for (Eigen::Index c = 0; c < a.cols(); ++c) {
        x(k, c) += (a(static_cast<Eigen::Index>(i), c) * std::polar(1.0, phase)).real();
      }
    }
  }
  return x;
}

Eigen::MatrixXcd Phasors() {
  Eigen::MatrixXcd a(3, 2);
  a << std::complex<double>(2.0, -0.5), std::complex<double>(-1.0, 0.3),
      std::complex<double>(0.4, 0.6), std::complex<double>(0.0, -0.9),
      std::complex<double>(-0.2, 0.1), std::complex<double>(0.3, 0.3);
  return a;
}

TEST(KnownTones, RemovesOffBinTonesFittedOnPartOfTheRecordFromAllOfIt) {
  // 60.3, 120.6, 180.9 Hz: not whole periods of the fit range, so the joint least squares runs.
  const std::vector<double> f = {60.3, 120.6, 180.9};
  const long long k0 = 1000000;
  Eigen::MatrixXd x = TonesAt(f, Phasors(), k0, 12000);
  const KnownTones t = FitKnownTones(x, f, kKnownTonesFs, 3000, 6000);
  ASSERT_EQ(t.phasors.rows(), 3);
  // The phasors refer to row 0 of x; the record's sample k0 is row 0, so a(i) e^{i w k0}.
  for (Eigen::Index i = 0; i < 3; ++i) {
    const long double cycles = static_cast<long double>(f[static_cast<std::size_t>(i)]) /
                               kKnownTonesFs * static_cast<long double>(k0);
    const std::complex<double> shift = std::polar(
        1.0, static_cast<double>(6.28318530717958647692L * (cycles - std::floor(cycles))));
    for (Eigen::Index c = 0; c < 2; ++c) {
      EXPECT_NEAR(std::abs(t.phasors(i, c) - Phasors()(i, c) * shift), 0.0, kKnownTonesExactTol);
    }
  }
  RemoveKnownTones(t, kKnownTonesFs, 0, x);
  EXPECT_LT(x.cwiseAbs().maxCoeff(), kKnownTonesExactTol);
}

TEST(KnownTones, LeavesWhiteNoiseAsItWasExceptItsShareAtTheTones) {
  // Tones in white noise (sigma = 0.1): what the removal takes from the noise is its projection
  // on 2 f = 2 directions per channel, RMS sigma sqrt(2 f / N) over the record.
  const std::vector<double> f = {60.0};
  const Eigen::Index n = 24000;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 0.1);
  Eigen::MatrixXd noise(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) noise(k, 0) = normal(rng), noise(k, 1) = normal(rng);
  Eigen::MatrixXd x = TonesAt(f, Phasors().topRows(1), 0, n) + noise;
  RemoveKnownTones(FitKnownTones(x, f, kKnownTonesFs, 0, n), kKnownTonesFs, 0, x);
  const double taken_rms = std::sqrt((x - noise).squaredNorm() / static_cast<double>(2 * n));
  const double expected_rms = 0.1 * std::sqrt(2.0 / static_cast<double>(n));
  // A chi-square with 4 degrees of freedom over its mean: below 4 with probability > 0.99.
  EXPECT_LT(taken_rms, 2.0 * expected_rms);
  EXPECT_GT(taken_rms, 0.05 * expected_rms);
}

TEST(KnownTones, RefusesChannelsOtherThanFittedAndRangesOutsideTheRecord) {
  using testing::CaughtFrom;
  const Eigen::MatrixXd x = TonesAt({60.0}, Phasors().topRows(1), 0, 400);
  EXPECT_EQ(CaughtFrom([&] { FitKnownTones(x, {60.0}, kKnownTonesFs, 300, 200); }).kind(),
            ErrorKind::kUsage);
  EXPECT_EQ(CaughtFrom([&] { FitKnownTones(x, {1300.0}, kKnownTonesFs, 0, 400); }).kind(),
            ErrorKind::kUsage);
  const KnownTones t = FitKnownTones(x, {60.0}, kKnownTonesFs, 0, 400);
  Eigen::MatrixXd one = x.leftCols(1);
  EXPECT_EQ(CaughtFrom([&] { RemoveKnownTones(t, kKnownTonesFs, 0, one); }).kind(),
            ErrorKind::kUsage);
  const KnownTones none = FitKnownTones(x, {}, kKnownTonesFs, 0, 400);
  Eigen::MatrixXd same = x;
  RemoveKnownTones(none, kKnownTonesFs, 0, same);
  EXPECT_EQ(same, x);
}

}  // namespace
}  // namespace vibiso
