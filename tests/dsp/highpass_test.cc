#include "vibiso/dsp/highpass.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

constexpr double kHighPassFs = 1000.0;
// A sinusoid's gain and phase measured by projection on cos and sin over the middle of a 20 s
// record, far from the edges (the filter's transients decay as e^{-2 pi fc t / sqrt 2}): the
// projection's own leakage over a whole number of periods is at the rounding level, so 1e-6.
constexpr double kHighPassGainTol = 1e-6;
constexpr double kHighPassPhaseTol = 1e-6;

// Amplitude and phase of the f Hz component of x over samples [first, last), by least squares on
// cos and sin (a whole number of periods, so the two are orthogonal).
void ProjectOnTone(const Eigen::VectorXd& x, double f, Eigen::Index first, Eigen::Index last,
                   double* amplitude, double* phase) {
  double c = 0.0, s = 0.0;
  for (Eigen::Index k = first; k < last; ++k) {
    const double w = 2 * testing::kPi * f * static_cast<double>(k) / kHighPassFs;
    c += x(k) * std::cos(w);
    s += x(k) * std::sin(w);
  }
  const double n = static_cast<double>(last - first);
  *amplitude = 2.0 * std::hypot(c, s) / n;
  *phase = std::atan2(-s, c);
}

TEST(HighPassZeroPhase, PassesAboveTheCutOffWithTheClosedFormGainAndNoPhase) {
  const double fc = 5.0;
  for (double f : {2.0, 5.0, 20.0, 100.0}) {
    Eigen::VectorXd x(20000);
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      x(k) = std::cos(2 * testing::kPi * f * static_cast<double>(k) / kHighPassFs + 0.7);
    }
    Eigen::MatrixXd y = x;
    HighPassZeroPhase(fc, kHighPassFs, y);
    double a = 0.0, ph = 0.0;
    ProjectOnTone(y.col(0), f, 5000, 15000, &a, &ph);
    EXPECT_NEAR(a, HighPassGain(fc, kHighPassFs, f), kHighPassGainTol) << f;
    EXPECT_NEAR(ph, 0.7, kHighPassPhaseTol) << f;
  }
  // -6 dB at the cut-off, and the closed form's limits.
  EXPECT_NEAR(HighPassGain(fc, kHighPassFs, fc), 0.5, 1e-12);
  EXPECT_EQ(HighPassGain(fc, kHighPassFs, 0.0), 0.0);
  EXPECT_NEAR(HighPassGain(fc, kHighPassFs, 400.0), 1.0, 1e-9);
}

TEST(HighPassZeroPhase, RemovesAnOffsetAndADriftWithoutAStartUpTransient) {
  // 3 V offset, 0.2 V/s drift and a 50 Hz tone: what is left is the tone (gain ~1 at 10 fc).
  const double fc = 2.0;
  Eigen::MatrixXd x(10000, 1);
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    const double t = static_cast<double>(k) / kHighPassFs;
    x(k, 0) = 3.0 + 0.2 * t + 0.1 * std::sin(2 * testing::kPi * 50.0 * t);
  }
  Eigen::MatrixXd y = x;
  HighPassZeroPhase(fc, kHighPassFs, y);
  Eigen::VectorXd tone(x.rows());
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    tone(k) = 0.1 * std::sin(2 * testing::kPi * 50.0 * static_cast<double>(k) / kHighPassFs);
  }
  // The steady-state start removes the offset from the first sample on; the ramp's transient
  // (a 2nd-order section's response to a slope, a fraction of 0.2 V/s x 1 / (2 pi fc) s) decays
  // within a second.
  EXPECT_LT((y.col(0) - tone).segment(1000, 8000).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(std::abs(y(0, 0) - tone(0)), 0.05);
}

TEST(HighPassZeroPhase, ACutOffOutsideTheBandIsAUsageErrorNamingTheOption) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(10, 1);
  ExpectErrorNaming([&] { HighPassZeroPhase(0.0, kHighPassFs, x); }, ErrorKind::kUsage,
                    "--highpass");
  ExpectErrorNaming([&] { HighPassZeroPhase(500.0, kHighPassFs, x); }, ErrorKind::kUsage,
                    "--highpass", "(0, 500)");
}

}  // namespace
}  // namespace vibiso
