#include "vibiso/dsp/detrend.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// Sums of a few thousand O(1..100) values and one division: rounding, about N eps of the
// largest term.
constexpr double kSumTol = 1e-10;
// A line fitted through zero-mean unit noise over N = 4000 samples at 100 Hz (40 s): the slope's
// standard error is sigma / sqrt(sum tau^2) = 1 / sqrt(4000 * 40^2 / 12) = 1.4e-3 per s; the
// offset's at sample 0 about 2 / sqrt(N) = 0.03. Five standard errors.
constexpr double kSlopeNoiseTol = 7e-3;
constexpr double kOffsetNoiseTol = 0.16;

constexpr double kFs = 100.0;

// Unit normal noise, n x c, from `seed`.
Eigen::MatrixXd Noise(Eigen::Index n, Eigen::Index c, unsigned seed) {
  std::mt19937_64 rng(seed);
  return testing::RandomNormal(n, c, rng);
}

// x + a + b t per channel.
Eigen::MatrixXd WithTrend(Eigen::MatrixXd x, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    x.row(k) += (a + b * (static_cast<double>(k) / kFs)).transpose();
  }
  return x;
}

TEST(FitTrend, LinearRecoversAnExactLine) {
  const Eigen::VectorXd a = Eigen::Vector2d(5.0, -80.0), b = Eigen::Vector2d(0.05, 2.5);
  const Eigen::MatrixXd x = WithTrend(Eigen::MatrixXd::Zero(500, 2), a, b);
  const Trend t = FitTrend(x, DetrendKind::kLinear, kFs, 0, 500);
  EXPECT_EQ(t.kind, DetrendKind::kLinear);
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(t.offset(c), a(c), kSumTol * 100);
    EXPECT_NEAR(t.slope_per_s(c), b(c), kSumTol * 100);
  }
}

TEST(FitTrend, PartFitKeepsTheTimeOriginAtTheRecordStart) {
  // The same line fitted on samples 300..799 only: the offset is still its value at sample 0.
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(1, 3.0),
                        b = Eigen::VectorXd::Constant(1, -0.4);
  const Eigen::MatrixXd x = WithTrend(Eigen::MatrixXd::Zero(1000, 1), a, b);
  const Trend t = FitTrend(x, DetrendKind::kLinear, kFs, 300, 500);
  EXPECT_NEAR(t.offset(0), 3.0, kSumTol * 100);
  EXPECT_NEAR(t.slope_per_s(0), -0.4, kSumTol * 100);
  const Trend m = FitTrend(x, DetrendKind::kMean, kFs, 300, 500);
  // The mean of the line over samples 300..799 is its value at t = 5.495 s.
  EXPECT_NEAR(m.offset(0), 3.0 - 0.4 * 5.495, kSumTol * 100);
  EXPECT_EQ(m.slope_per_s(0), 0.0);
}

TEST(FitTrend, NoisyLineWithinItsStandardErrors) {
  const Eigen::VectorXd a = Eigen::Vector3d(0.5, 10.0, -2.0), b = Eigen::Vector3d(0.05, 0.0, -1.0);
  const Eigen::MatrixXd x = WithTrend(Noise(4000, 3, 7), a, b);
  const Trend t = FitTrend(x, DetrendKind::kLinear, kFs, 0, 4000);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(t.offset(c), a(c), kOffsetNoiseTol) << c;
    EXPECT_NEAR(t.slope_per_s(c), b(c), kSlopeNoiseTol) << c;
  }
}

TEST(RemoveTrend, RoundTripRestoresTheSignal) {
  // Detrending then adding the removed trend back gives the record exactly (to rounding), for
  // every kind and for a record removed in two pieces with their first samples.
  const Eigen::VectorXd a = Eigen::Vector2d(4.0, -1.0), b = Eigen::Vector2d(0.3, 0.02);
  const Eigen::MatrixXd raw = WithTrend(Noise(800, 2, 8), a, b);
  for (DetrendKind kind : {DetrendKind::kNone, DetrendKind::kMean, DetrendKind::kLinear}) {
    const Trend t = FitTrend(raw, kind, kFs, 100, 600);
    Eigen::MatrixXd whole = raw;
    RemoveTrend(t, kFs, 0, whole);
    Eigen::MatrixXd head = raw.topRows(250), tail = raw.bottomRows(550);
    RemoveTrend(t, kFs, 0, head);
    RemoveTrend(t, kFs, 250, tail);
    EXPECT_LT((whole.topRows(250) - head).cwiseAbs().maxCoeff(), kSumTol) << ToString(kind);
    EXPECT_LT((whole.bottomRows(550) - tail).cwiseAbs().maxCoeff(), kSumTol) << ToString(kind);
    const Eigen::MatrixXd back = WithTrend(whole, t.offset, t.slope_per_s);
    EXPECT_LT((back - raw).cwiseAbs().maxCoeff(), kSumTol) << ToString(kind);
    if (kind == DetrendKind::kNone) {
      EXPECT_EQ(whole, raw);
    } else {
      // What is left has zero mean (and zero slope for linear) over the fitted part.
      const Eigen::VectorXd mean = whole.middleRows(100, 600).colwise().mean().transpose();
      EXPECT_LT(mean.cwiseAbs().maxCoeff(), kSumTol);
      if (kind == DetrendKind::kLinear) {
        const Trend again = FitTrend(whole, kind, kFs, 100, 600);
        EXPECT_LT(again.slope_per_s.cwiseAbs().maxCoeff(), kSumTol);
      }
    }
  }
}

TEST(FitTrend, BadRangesAndNamesAreUsageErrors) {
  const Eigen::MatrixXd x = Eigen::MatrixXd::Ones(10, 1);
  ExpectErrorNaming([&] { FitTrend(x, DetrendKind::kMean, kFs, 5, 6); }, ErrorKind::kUsage,
                    "outside");
  ExpectErrorNaming([&] { FitTrend(x, DetrendKind::kLinear, kFs, 0, 1); }, ErrorKind::kUsage,
                    "at least 2");
  ExpectErrorNaming([&] { DetrendKindFromString("quadratic", "--detrend"); }, ErrorKind::kUsage,
                    "--detrend", "none, mean or linear");
  EXPECT_EQ(DetrendKindFromString("linear", "--detrend"), DetrendKind::kLinear);
  EXPECT_EQ(ToString(DetrendKind::kMean), "mean");
}

}  // namespace
}  // namespace vibiso
