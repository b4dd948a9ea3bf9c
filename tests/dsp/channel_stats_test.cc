#include "vibiso/dsp/channel_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.h"

namespace vibiso {
namespace {

// Sums over a few thousand O(10) values, with the first sample subtracted: rounding only.
constexpr double kStatsSumTol = 1e-9;

Eigen::VectorXd Sine(Eigen::Index n, double cycles_per_sample, double amplitude) {
  Eigen::VectorXd x(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    x(k) = amplitude * std::sin(2 * testing::kPi * cycles_per_sample * k + 0.3);
  }
  return x;
}

bool AnyContains(const std::vector<std::string>& notes, const std::string& what) {
  for (const auto& n : notes) {
    if (n.find(what) != std::string::npos) return true;
  }
  return false;
}

TEST(ChannelStats, MomentsAndDriftMatchTheirDefinitions) {
  std::mt19937_64 rng(3);
  const Eigen::Index n = 3000;
  Eigen::MatrixXd x = testing::RandomNormal(n, 2, rng);
  x.col(0).array() += 50.0;                                        // a large offset
  x.col(1) += 0.01 * Eigen::VectorXd::LinSpaced(n, 0.0, n - 1.0);  // drift of about 30
  const std::vector<ChannelStats> s = ComputeChannelStats(x);
  ASSERT_EQ(s.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const double mean = x.col(c).mean();
    EXPECT_NEAR(s[c].mean, mean, kStatsSumTol);
    EXPECT_NEAR(s[c].std, std::sqrt((x.col(c).array() - mean).square().mean()), kStatsSumTol);
    EXPECT_EQ(s[c].min, x.col(c).minCoeff());
    EXPECT_EQ(s[c].max, x.col(c).maxCoeff());
    EXPECT_EQ(s[c].samples, n);
    EXPECT_EQ(s[c].clipped, 0);
  }
  // Drift: the least-squares slope over the record times (N - 1); residual about unit noise.
  EXPECT_NEAR(s[1].drift, 0.01 * (n - 1), 0.5);
  EXPECT_NEAR(s[1].residual_std, 1.0, 0.05);
  EXPECT_NEAR(s[0].drift, 0.0, 0.5);
}

TEST(ChannelStatsAccumulator, BlocksGiveTheWholeRecordsFigures) {
  Eigen::MatrixXd x(1000, 2);
  x.col(0) = Sine(1000, 0.013, 2.0).cwiseMin(1.5).cwiseMax(-1.5);  // clipped both sides
  x.col(1) = Sine(1000, 0.0071, 1.0).array() + 7.0;
  const std::vector<ChannelStats> whole = ComputeChannelStats(x);
  ChannelStatsAccumulator a(2);
  for (Eigen::Index first = 0; first < 1000; first += 137) {
    a.Add(x.middleRows(first, std::min<Eigen::Index>(137, 1000 - first)));
  }
  const std::vector<ChannelStats> blocks = a.Finish();
  for (int c = 0; c < 2; ++c) {
    EXPECT_NEAR(blocks[c].mean, whole[c].mean, kStatsSumTol);
    EXPECT_NEAR(blocks[c].std, whole[c].std, kStatsSumTol);
    EXPECT_NEAR(blocks[c].drift, whole[c].drift, kStatsSumTol);
    EXPECT_EQ(blocks[c].min, whole[c].min);
    EXPECT_EQ(blocks[c].max, whole[c].max);
    EXPECT_EQ(blocks[c].clipped, whole[c].clipped);
  }
}

TEST(ChannelStats, CountsClippedRunsAtBothExtremes) {
  // A 2 V sine clipped at +-1.5 V: every sample at the rails is in a long run.
  const Eigen::VectorXd s = Sine(2000, 0.005, 2.0);
  const Eigen::VectorXd clipped = s.cwiseMin(1.5).cwiseMax(-1.5);
  Eigen::Index expected = 0;
  for (Eigen::Index k = 0; k < s.size(); ++k) expected += std::abs(s(k)) >= 1.5 ? 1 : 0;
  const std::vector<ChannelStats> st = ComputeChannelStats(clipped);
  EXPECT_EQ(st[0].clipped, expected);
  EXPECT_GT(expected, 100);
  // The unclipped sine repeats no extreme value.
  EXPECT_EQ(ComputeChannelStats(s)[0].clipped, 0);
  // Two equal samples at the extreme are not a run of kClipRun.
  Eigen::VectorXd two = s;
  two(100) = two(101) = s.maxCoeff() + 1.0;
  EXPECT_EQ(ComputeChannelStats(two)[0].clipped, 0);
  two(102) = two(100);
  EXPECT_EQ(ComputeChannelStats(two)[0].clipped, 3);
}

TEST(ChannelStats, LevelSignalIsNotClipping) {
  // A PRBS between two levels sits at its extremes by design.
  std::mt19937_64 rng(5);
  Eigen::VectorXd prbs(1000);
  for (Eigen::Index k = 0; k < prbs.size(); ++k) prbs(k) = (rng() & 1) ? 6.41 : 3.41;
  const ChannelStats s = ComputeChannelStats(prbs)[0];
  EXPECT_TRUE(s.levels_signal);
  EXPECT_EQ(s.clipped, 0);
  EXPECT_FALSE(ComputeChannelStats(Sine(1000, 0.01, 1.0))[0].levels_signal);
}

TEST(DataQualityNotes, NameTheChannelAndTheFigure) {
  std::mt19937_64 rng(4);
  const Eigen::Index n = 2000;
  Eigen::MatrixXd x = 0.1 * testing::RandomNormal(n, 4, rng);
  x.col(0).array() += 0.5;                                                     // offset 5 std
  x.col(1) += 0.001 * Eigen::VectorXd::LinSpaced(n, -n / 2.0, n / 2.0 - 1.0);  // drift 2, mean 0
  x.col(3).setConstant(1.0);                                                   // constant
  x.col(2).segment(500, 20).setConstant(x.col(2).maxCoeff());                  // a clipped run
  const std::vector<std::string> notes =
      DataQualityNotes({"y1", "y2", "y3", "y4"}, {"V", "V", "V", "V"}, ComputeChannelStats(x),
                       "; OFFSET-HINT", "; DRIFT-HINT");
  EXPECT_TRUE(AnyContains(notes, "y1: offset 0.")) << ::testing::PrintToString(notes);
  EXPECT_TRUE(AnyContains(notes, "OFFSET-HINT"));
  EXPECT_TRUE(AnyContains(notes, "y2: drifts by"));
  EXPECT_TRUE(AnyContains(notes, "DRIFT-HINT"));
  EXPECT_TRUE(AnyContains(notes, "y3: 20 samples"));
  EXPECT_TRUE(AnyContains(notes, "y4: constant at 1 V"));
  // One note per channel: y3 (zero mean) and y2 (zero mean, drift) get no offset note.
  for (const auto& note : notes) {
    EXPECT_EQ(note.find('\n'), std::string::npos);
  }
  EXPECT_EQ(notes.size(), 4u) << ::testing::PrintToString(notes);
}

}  // namespace
}  // namespace vibiso
