#include "vibiso/control/adaptive/basis_delays.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

bool DifferencesDistinct(const std::vector<int>& d) {
  std::set<int> seen;
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (std::size_t j = i + 1; j < d.size(); ++j) {
      if (!seen.insert(std::abs(d[i] - d[j])).second) return false;
    }
  }
  return true;
}

// The check of `delays`, expected to fail `guideline` with `first` (0-based) as the first delay
// it names.
BasisDelayCheck ExpectFailsAt(const std::vector<int>& delays, BasisDelayGuideline guideline,
                              int first) {
  const BasisDelayCheck check = CheckBasisDelays(delays);
  EXPECT_EQ(check.failed, guideline);
  EXPECT_EQ(check.first, first);
  return check;
}

TEST(GreedyGolombRuler, IsTheKnownGreedySequence) {
  // 0, 1, 3, 7, 12, 20, 30, 44, 65, 80: each mark the smallest with all differences new
  // (checked by hand for the first six; the rest by the property test below).
  EXPECT_EQ(GreedyGolombRuler(10), (std::vector<int>{0, 1, 3, 7, 12, 20, 30, 44, 65, 80}));
}

TEST(GreedyGolombRuler, HasDistinctDifferencesForEveryLength) {
  for (int n = 1; n <= 14; ++n) EXPECT_TRUE(DifferencesDistinct(GreedyGolombRuler(n))) << n;
}

TEST(CheckBasisDelays, AcceptsAGolombRuler) {
  const BasisDelayCheck check = CheckBasisDelays({1, 2, 4});
  EXPECT_TRUE(check.ok());
  EXPECT_TRUE(check.message.empty());
}

TEST(CheckBasisDelays, RejectsANonCausalDelayByIndex) {
  const BasisDelayCheck check = ExpectFailsAt({3, 0, 7}, BasisDelayGuideline::kCausal, 1);
  EXPECT_NE(check.message.find("Delta_2 = 0"), std::string::npos) << check.message;
}

TEST(CheckBasisDelays, RejectsEqualDelaysNamingThePair) {
  const BasisDelayCheck check = ExpectFailsAt({1, 5, 5}, BasisDelayGuideline::kDistinct, 1);
  EXPECT_EQ(check.second, 2);
  EXPECT_NE(check.message.find("eq. 20b"), std::string::npos) << check.message;
}

TEST(CheckBasisDelays, RejectsTheLiteralEq20cCaseOfAnArithmeticProgression) {
  // |Delta_1 - Delta_2| = |Delta_2 - Delta_3|: the paper's printed form.
  const BasisDelayCheck check =
      ExpectFailsAt({1, 2, 3}, BasisDelayGuideline::kDistinctDifferences, 0);
  EXPECT_EQ(check.second, 1);
  EXPECT_EQ(check.third, 1);
  EXPECT_EQ(check.fourth, 2);
}

TEST(CheckBasisDelays, RejectsRepeatedDifferencesOfDisjointPairs) {
  // {1, 2} and {5, 6} both differ by 1: no three-term progression, but not a Golomb ruler.
  const BasisDelayCheck check = CheckBasisDelays({1, 2, 5, 6});
  EXPECT_EQ(check.failed, BasisDelayGuideline::kDistinctDifferences);
  EXPECT_NE(check.message.find("Delta_3 = 5"), std::string::npos) << check.message;
  EXPECT_NE(check.message.find("Delta_4 = 6"), std::string::npos) << check.message;
}

TEST(GenerateBasisDelays, ScalesTheRulerToAQuarterPeriodOfTheBand) {
  // fs / (4 f) = 2000 / 480 = 4.17 -> 4 samples per ruler unit.
  BasisDelayOptions options;
  options.band_hz = 120.0;
  options.fs_hz = 2000.0;
  EXPECT_EQ(GenerateBasisDelays(3, options), (std::vector<int>{1, 5, 13}));
}

TEST(GenerateBasisDelays, PassesTheCheckForEveryCount) {
  BasisDelayOptions options;
  options.offset = 3;
  for (int n = 1; n <= 12; ++n)
    EXPECT_TRUE(CheckBasisDelays(GenerateBasisDelays(n, options)).ok()) << n;
}

TEST(DefaultBasisCount, IsTwoPerFrequencyPlusOne) {
  EXPECT_EQ(DefaultBasisCount(1), 3);
  EXPECT_EQ(DefaultBasisCount(5), 11);
}

TEST(GenerateBasisDelays, RejectsAZeroCount) { EXPECT_THROW(GenerateBasisDelays(0, {}), Error); }

}  // namespace
}  // namespace vibiso
