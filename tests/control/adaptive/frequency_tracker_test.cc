#include "vibiso/control/adaptive/frequency_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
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

// The ARX modal estimator (Agrawal & Chen's own re-identification). Tolerance: one or two
// tones (amplitudes 1 and 0.3) in white noise sigma = 0.1 on 3 channels, a 1 s window at 2 kHz,
// the automatic order (40: 120 poles). A least-squares AR model is not an efficient frequency
// estimator (its noise poles bias the tone's), so the bound is not Cramer-Rao's 1e-3 Hz but
// 0.03 Hz, 3 % of the window's resolution fs / N = 1 Hz (measured: up to 0.009 Hz on these
// draws, 0.02 Hz on the drift): at 120 Hz a phase slip of 0.2 rad per second, which the RLS
// of the sine/cosine controller absorbs within its memory (0.5 s). Errors are printed.
constexpr double kArxModalTolHz = 0.03;

// Phase-continuous tone whose frequency follows f(t) (a step or a ramp), on `channels` channels
// with white noise; f sampled per sample, the phase its running sum.
Eigen::MatrixXd ToneAlong(const std::function<double(double)>& f, Eigen::Index n,
                          Eigen::Index channels, double noise, std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, noise);
  Eigen::MatrixXd s(n, channels);
  double phase = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index c = 0; c < channels; ++c) s(k, c) = std::cos(phase + 0.9 * c) + g(*rng);
    phase += 2.0 * testing::kPi * f(k / kTrackerFs) / kTrackerFs;
  }
  return s;
}

TEST(ArxModalFrequencies, FindsTwoTonesInNoiseAsTheLeastDampedModes) {
  std::mt19937_64 rng(41);
  const Eigen::MatrixXd s = Tones({151.37, 97.61}, {1.0, 0.3}, 2000, 3, 0.1, &rng);
  const std::vector<double> f = ArxModalFrequencies(s, kTrackerFs, 2, FrequencyTrackerOptions{});
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0], 97.61, kArxModalTolHz);
  EXPECT_NEAR(f[1], 151.37, kArxModalTolHz);
  std::printf("[ figures  ] ARX modal, 2 tones in noise: errors %.2e %.2e Hz (AR order %d)\n",
              f[0] - 97.61, f[1] - 151.37, AutomaticArxModalOrder(3, 2));
}

TEST(FrequencyTracker, ArxModalFollowsAFrequencyStepWithinOneWindow) {
  // 100 Hz for 2 s, then 140 Hz: the windows [0, 1] and [1, 2] s see 100 Hz, [2, 3] and [3, 4]
  // 140 Hz; the closed form is the true frequency of each window.
  std::mt19937_64 rng(42);
  const Eigen::MatrixXd s =
      ToneAlong([](double t) { return t < 2.0 ? 100.0 : 140.0; }, 8000, 3, 0.1, &rng);
  FrequencyTrackerOptions o;
  o.estimator = FrequencyEstimator::kArxModal;
  FrequencyTracker tracker(3, kTrackerFs, 1, o);
  std::vector<double> got;
  for (Eigen::Index k = 0; k < s.rows(); ++k) {
    if (tracker.Push(s.row(k).transpose())) got.push_back(tracker.last_update().frequencies_hz[0]);
  }
  ASSERT_EQ(got.size(), 4u);
  const double truth[] = {100.0, 100.0, 140.0, 140.0};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], truth[i], kArxModalTolHz) << "update " << i;
  EXPECT_FALSE(tracker.last_update().refined[0]);  // no tone fit after the ARX modal estimate
  std::printf("[ figures  ] ARX modal step 100 -> 140 Hz: %.4f %.4f %.4f %.4f Hz\n", got[0], got[1],
              got[2], got[3]);
}

TEST(FrequencyTracker, ArxModalFollowsASlowDriftAtTheWindowsMeanFrequency) {
  // 2 Hz/s from 100 Hz: the window ending at t holds 100 + 2 t - 2 Hz at its end and 2 Hz less
  // at its start; the closed form is its mean, 100 + 2 (t - 0.5) Hz. Over a 2 Hz sweep a tone
  // is still one AR pole pair (the spread is 2 bins), so the same tolerance plus 1 % of the
  // sweep for the asymmetry of the fit.
  std::mt19937_64 rng(43);
  const Eigen::MatrixXd s = ToneAlong([](double t) { return 100.0 + 2.0 * t; }, 8000, 3, 0.1, &rng);
  FrequencyTrackerOptions o;
  o.estimator = FrequencyEstimator::kArxModal;
  FrequencyTracker tracker(3, kTrackerFs, 1, o);
  int i = 0;
  for (Eigen::Index k = 0; k < s.rows(); ++k) {
    if (!tracker.Push(s.row(k).transpose())) continue;
    const double t = (k + 1) / kTrackerFs;
    const double mean = 100.0 + 2.0 * (t - 0.5);
    EXPECT_NEAR(tracker.last_update().frequencies_hz[0], mean, kArxModalTolHz + 0.02)
        << "update " << i;
    std::printf("[ figures  ] ARX modal drift 2 Hz/s, window ending %.1f s: %.4f Hz (mean %.1f)\n",
                t, tracker.last_update().frequencies_hz[0], mean);
    ++i;
  }
  EXPECT_EQ(i, 4);
}

TEST(FrequencyEstimator, NamesRoundTripAndUnknownNameIsUsageError) {
  for (FrequencyEstimator e : {FrequencyEstimator::kPeriodogram, FrequencyEstimator::kArxModal}) {
    EXPECT_EQ(FrequencyEstimatorFromString(ToString(e), "--tracker"), e);
  }
  EXPECT_EQ(ToString(FrequencyEstimator::kArxModal), "arx-modal");
  try {
    FrequencyEstimatorFromString("music", "--tracker");
    FAIL() << "expected a UsageError";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("--tracker"), std::string::npos);
  }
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
