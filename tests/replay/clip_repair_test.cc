#include "vibiso/replay/clip_repair.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.h"

namespace vibiso {
namespace {

constexpr double kClipFs = 2000.0;

// A 120 Hz tone with a slow component and noise, clipped at +0.9 (a converter's range).
struct Clipped {
  Eigen::MatrixXd truth, recorded;
};

Clipped MakeClipped() {
  std::mt19937_64 rng(5);
  const Eigen::Index n = 20000;
  Clipped c;
  c.truth = 1e-3 * testing::RandomNormal(n, 1, rng);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / kClipFs;
    c.truth(k, 0) +=
        std::cos(2 * testing::kPi * 120.0 * t) + 0.05 * std::sin(2 * testing::kPi * 7.0 * t);
  }
  c.recorded = c.truth.cwiseMin(0.9);
  return c;
}

TEST(FindClippedRuns, FindsEverySampleAtARailAndNothingInALevelSignal) {
  const Clipped c = MakeClipped();
  const std::vector<ClippedRun> runs = FindClippedRuns(c.recorded);
  Eigen::Index samples = 0;
  for (const ClippedRun& r : runs) {
    EXPECT_TRUE(r.at_max);
    for (Eigen::Index k = r.begin; k < r.end; ++k) EXPECT_EQ(c.recorded(k, 0), 0.9);
    samples += r.end - r.begin;
  }
  EXPECT_EQ(samples, (c.truth.array() >= 0.9).count());  // single samples at the rail included
  // A +-1 PRBS sits at its extremes by design.
  Eigen::MatrixXd prbs(200, 1);
  for (Eigen::Index k = 0; k < prbs.rows(); ++k) prbs(k, 0) = (k / 7) % 2 ? 1.0 : -1.0;
  EXPECT_TRUE(FindClippedRuns(prbs).empty());
}

TEST(FillClippedRuns, RestoresTheClippedPeaksFromTheTones) {
  const Clipped c = MakeClipped();
  std::vector<ClippedRun> runs = FindClippedRuns(c.recorded);
  ASSERT_FALSE(runs.empty());
  Eigen::MatrixXd filled = c.recorded;
  FillClippedRuns(&runs, {120.0}, kClipFs, filled);
  double clipped_err = 0.0, filled_err = 0.0;
  for (const ClippedRun& r : runs) {
    EXPECT_TRUE(r.filled);
    for (Eigen::Index k = r.begin; k < r.end; ++k) {
      clipped_err = std::max(clipped_err, std::abs(c.recorded(k, 0) - c.truth(k, 0)));
      filled_err = std::max(filled_err, std::abs(filled(k, 0) - c.truth(k, 0)));
    }
  }
  // The peaks were cut by up to 0.15; the fit over a period each side (tone, quadratic for the
  // 7 Hz component) is within a few noise standard deviations (1e-3) of the truth.
  EXPECT_GT(clipped_err, 0.1);
  EXPECT_LT(filled_err, 5e-3);
  // Unclipped samples are untouched.
  const Eigen::ArrayXd untouched = (c.recorded.array() < 0.9).cast<double>().col(0);
  EXPECT_EQ(((filled - c.recorded).array().col(0) * untouched).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace vibiso
