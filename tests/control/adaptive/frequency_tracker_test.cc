#include "vibiso/control/adaptive/frequency_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr double kTrackerFs = 2000.0;
// Coarse: the zero-padded grid is fs / (4 N) = 0.125 Hz for N = 4000 samples at 2 kHz; the
// parabola through the log-periodogram of a Hann peak is good to ~0.1 grid step.
constexpr double kCoarseTolHz = 0.02;
// Refined, one tone of amplitude 1 on 3 channels in white noise sigma = 0.1, N = 2000: the
// Cramer-Rao bound is sqrt(24) sigma fs / (2 pi N^1.5 sqrt(3)) = 1.0e-3 Hz; 5 of those.
constexpr double kRefinedTolHz = 5e-3;

Eigen::MatrixXd Tones(const std::vector<double>& hz, const std::vector<double>& amp, Eigen::Index n,
                      Eigen::Index channels, double noise, std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, noise);
  Eigen::MatrixXd s(n, channels);
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index c = 0; c < channels; ++c) {
      double v = noise > 0.0 ? g(*rng) : 0.0;
      for (std::size_t t = 0; t < hz.size(); ++t) {
        v += amp[t] * std::cos(2.0 * testing::kPi * hz[t] * k / kTrackerFs + 0.7 * c + t);
      }
      s(k, c) = v;
    }
  }
  return s;
}

TEST(PeriodogramPeaks, FindsTwoTonesInAscendingOrderWithinATenthOfAGridStep) {
  std::mt19937_64 rng(31);
  const Eigen::MatrixXd s = Tones({151.37, 97.61}, {1.0, 0.3}, 4000, 2, 0.0, &rng);
  const std::vector<double> peaks = PeriodogramPeaks(s, kTrackerFs, 2, FrequencyTrackerOptions{});
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0], 97.61, kCoarseTolHz);
  EXPECT_NEAR(peaks[1], 151.37, kCoarseTolHz);
}

TEST(FrequencyTracker, RefinedEstimateReachesTheCramerRaoScaleInNoise) {
  std::mt19937_64 rng(32);
  const Eigen::MatrixXd s = Tones({123.456}, {1.0}, 2000, 3, 0.1, &rng);
  FrequencyTracker tracker(3, kTrackerFs, 1, FrequencyTrackerOptions{});
  bool updated = false;
  for (Eigen::Index k = 0; k < s.rows(); ++k) updated = tracker.Push(s.row(k).transpose());
  ASSERT_TRUE(updated);  // the last sample closes the first 1 s interval
  ASSERT_TRUE(tracker.last_update().refined[0]);
  EXPECT_NEAR(tracker.last_update().frequencies_hz[0], 123.456, kRefinedTolHz);
}

TEST(FrequencyTracker, UpdatesOncePerInterval) {
  std::mt19937_64 rng(33);
  const Eigen::MatrixXd s = Tones({80.0}, {1.0}, 3500, 1, 0.01, &rng);
  FrequencyTrackerOptions options;
  options.update_interval_s = 0.5;
  options.refine = false;
  FrequencyTracker tracker(1, kTrackerFs, 1, options);
  std::vector<Eigen::Index> at;
  for (Eigen::Index k = 0; k < s.rows(); ++k) {
    if (tracker.Push(s.row(k).transpose())) at.push_back(k);
  }
  EXPECT_EQ(at, (std::vector<Eigen::Index>{999, 1999, 2999}));
  EXPECT_EQ(tracker.updates(), 3);
}

TEST(FrequencyTracker, LagsARampByAboutHalfAWindow) {
  // A 40 Hz/s ramp: the 1 s window ending at t sees the average frequency of [t - 1, t], 20 Hz
  // below the frequency at t (the sine/cosine method's lag on fast ramps, Agrawal & Chen Fig. 8).
  const Eigen::Index n = 2000;
  Eigen::MatrixXd s(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = k / kTrackerFs;
    s(k, 0) = std::cos(2.0 * testing::kPi * (100.0 * t + 20.0 * t * t));
  }
  FrequencyTracker tracker(1, kTrackerFs, 1, FrequencyTrackerOptions{});
  for (Eigen::Index k = 0; k < n; ++k) tracker.Push(s.row(k).transpose());
  ASSERT_EQ(tracker.updates(), 1);
  EXPECT_NEAR(tracker.last_update().frequencies_hz[0], 120.0, 2.0);  // not 140 Hz
}

TEST(FrequencyTracker, RejectsANonPositiveInterval) {
  FrequencyTrackerOptions options;
  options.update_interval_s = 0.0;
  try {
    FrequencyTracker tracker(1, kTrackerFs, 1, options, "sincos.tracker.");
    FAIL() << "expected a UsageError";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sincos.tracker.update_interval_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace vibiso
