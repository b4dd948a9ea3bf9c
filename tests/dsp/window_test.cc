#include "vibiso/dsp/window.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// Closed forms evaluated with one cos() per sample: a few ulps of the O(1) values.
constexpr double kClosedFormTol = 1e-14;
// Sums over L <= 1024 samples of O(1) values: rounding grows like L eps at worst.
constexpr double kSumTol = 1e-12;

constexpr WindowKind kKinds[] = {WindowKind::kRectangular, WindowKind::kHann, WindowKind::kHamming,
                                 WindowKind::kBlackmanHarris};

TEST(Window, HannOverlappedByHalfSumsToOne) {
  for (Eigen::Index L : {8, 64, 1000}) {
    const Eigen::VectorXd w = MakeWindow(WindowKind::kHann, L);
    for (Eigen::Index n = 0; n < L / 2; ++n) {
      EXPECT_NEAR(w(n) + w(n + L / 2), 1.0, kClosedFormTol) << "L " << L << " n " << n;
    }
  }
}

TEST(Window, PeriodicFormIsDftEven) {
  // Periodic windows satisfy w(n) = w(L - n), n = 1 .. L-1 (a symmetric window of length L+1
  // with its last sample dropped), for even and odd L.
  for (WindowKind kind : kKinds) {
    for (Eigen::Index L : {7, 16, 33}) {
      const Eigen::VectorXd w = MakeWindow(kind, L);
      for (Eigen::Index n = 1; n < L; ++n) {
        EXPECT_NEAR(w(n), w(L - n), kClosedFormTol) << ToString(kind) << " L " << L << " n " << n;
      }
    }
  }
}

TEST(Window, ValuesAtKnownSamples) {
  const Eigen::Index L = 8;
  const Eigen::VectorXd hann = MakeWindow(WindowKind::kHann, L);
  EXPECT_NEAR(hann(0), 0.0, kClosedFormTol);
  EXPECT_NEAR(hann(2), 0.5, kClosedFormTol);  // cos(pi/2) = 0
  EXPECT_NEAR(hann(4), 1.0, kClosedFormTol);  // the peak at L/2
  EXPECT_NEAR(hann(1), 0.5 - 0.5 * std::sqrt(0.5), kClosedFormTol);
  const Eigen::VectorXd hamming = MakeWindow(WindowKind::kHamming, L);
  EXPECT_NEAR(hamming(0), 0.08, kClosedFormTol);
  EXPECT_NEAR(hamming(4), 1.0, kClosedFormTol);
  const Eigen::VectorXd bh = MakeWindow(WindowKind::kBlackmanHarris, L);
  EXPECT_NEAR(bh(0), 0.35875 - 0.48829 + 0.14128 - 0.01168, kClosedFormTol);  // 6e-5
  EXPECT_NEAR(bh(4), 1.0, kClosedFormTol);                // the four coefficients sum to 1
  EXPECT_NEAR(bh(2), 0.35875 - 0.14128, kClosedFormTol);  // c1 = c3 = 0, c2 = -1
  EXPECT_TRUE(MakeWindow(WindowKind::kRectangular, L).isOnes());
}

TEST(Window, HannSumsMatchClosedForms) {
  // sum w = L/2 and sum w^2 = 3L/8: the coherent and power gains used by the Welch scaling.
  for (Eigen::Index L : {16, 1024}) {
    const Eigen::VectorXd w = MakeWindow(WindowKind::kHann, L);
    EXPECT_NEAR(w.sum(), L / 2.0, kSumTol * L);
    EXPECT_NEAR(w.squaredNorm(), 3.0 * L / 8.0, kSumTol * L);
  }
}

TEST(Window, LengthOneIsOneAndLengthZeroThrows) {
  for (WindowKind kind : kKinds) EXPECT_EQ(MakeWindow(kind, 1)(0), 1.0);
  EXPECT_THROW(MakeWindow(WindowKind::kHann, 0), Error);
}

TEST(WindowKind, NameRoundTrips) {
  for (WindowKind kind : kKinds) {
    EXPECT_EQ(WindowKindFromString(ToString(kind), "--window"), kind);
  }
  EXPECT_EQ(ToString(WindowKind::kBlackmanHarris), "blackman-harris");
}

TEST(WindowKind, BadNameIsUsageErrorNamingTheOption) {
  ExpectErrorNaming([&] { WindowKindFromString("hanning", "--window"); }, ErrorKind::kUsage,
                    "--window", "'hanning'", "rectangular, hann, hamming, blackman-harris");
}

}  // namespace
}  // namespace vibiso
