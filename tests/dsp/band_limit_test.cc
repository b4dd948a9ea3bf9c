#include "vibiso/dsp/band_limit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

constexpr double kBandFs = 2000.0;
// A sinusoid's gain measured by projection over the middle of a 10 s record, whole periods,
// far from the edges: the projection's own leakage is at the rounding level.
constexpr double kBandGainTol = 1e-6;
// Offsets and ramps have no content in the band, and with the line taken out first the edges
// stay quiet too.
// The ramp's start inside the extension (the sections start from a constant) has decayed over
// the four-period pad to 1e-7 of the offset (measured 9e-8).
constexpr double kBandEdgeTol = 1e-6;
// A tone 6 periods of the edge frequency long each side: the slope reversal of the mirror at the
// ends costs up to 6 % of the amplitude in the first samples (measured), against the full
// amplitude an odd extension's level shift or a zero start gives; six periods in, the
// transient is below 1e-4.
constexpr double kToneEdgeTransient = 0.1;
constexpr double kToneInteriorError = 1e-4;

double ToneAmplitude(const Eigen::VectorXd& x, double f, Eigen::Index first, Eigen::Index last) {
  double c = 0.0, s = 0.0;
  for (Eigen::Index k = first; k < last; ++k) {
    const double w = 2 * testing::kPi * f * static_cast<double>(k) / kBandFs;
    c += x(k) * std::cos(w);
    s += x(k) * std::sin(w);
  }
  return 2.0 * std::hypot(c, s) / static_cast<double>(last - first);
}

TEST(ButterworthZeroPhase, ScalesATonesAmplitudeByTheClosedFormGain) {
  const double lo = 40.0, hi = 400.0;
  for (double f : {20.0, 40.0, 48.0, 120.0, 400.0, 600.0}) {
    Eigen::VectorXd x(20000);
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      x(k) = std::sin(2 * testing::kPi * f * static_cast<double>(k) / kBandFs + 0.3);
    }
    ButterworthZeroPhase(lo, hi, kBandFs, 8, x, "--band");
    const double g = ButterworthZeroPhaseGain(lo, hi, kBandFs, 8, f);
    EXPECT_NEAR(ToneAmplitude(x, f, 4000, 16000), g, kBandGainTol) << f;
  }
  // The edges are -6 dB (amplitude 1/2); order 8 is sharp: half a dB at 1.2 LO, -96 dB at LO/2.
  EXPECT_NEAR(ButterworthZeroPhaseGain(lo, hi, kBandFs, 8, lo), 0.5, 1e-12);
  EXPECT_NEAR(ButterworthZeroPhaseGain(lo, hi, kBandFs, 8, hi), 0.5, 1e-12);
  EXPECT_GT(ButterworthZeroPhaseGain(lo, 0.0, kBandFs, 8, 1.2 * lo), std::pow(10.0, -0.5 / 20));
  EXPECT_LT(ButterworthZeroPhaseGain(lo, 0.0, kBandFs, 8, 0.5 * lo), std::pow(10.0, -95.0 / 20));
}

TEST(ButterworthZeroPhase, RemovesAnOffsetAndARampUpToTheRecordsEdges) {
  Eigen::MatrixXd x(5000, 2);
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    x(k, 0) = 7.5;                                            // an offset
    x(k, 1) = 3.0 + 0.05 * static_cast<double>(k) / kBandFs;  // offset and drift
  }
  ButterworthZeroPhase(20.0, 0.0, kBandFs, 8, x, "--band");
  EXPECT_LT(x.cwiseAbs().maxCoeff(), kBandEdgeTol * 7.5);
}

TEST(ButterworthZeroPhase, ATonesEdgeTransientStaysAtTheEdges) {
  // A record that starts and ends mid-cycle: the mirrored extension keeps the tone's level, so
  // what the high-pass makes of the slope's reversal at each end is small and dies out within a
  // few periods of the edge frequency.
  Eigen::VectorXd x(6001);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    x(k) = std::sin(2 * testing::kPi * 120.0 * static_cast<double>(k) / kBandFs + 1.0);
  }
  const Eigen::VectorXd original = x;
  ButterworthZeroPhase(20.0, 0.0, kBandFs, 8, x, "--band");
  const double g = ButterworthZeroPhaseGain(20.0, 0.0, kBandFs, 8, 120.0);
  const Eigen::VectorXd err = (x - g * original).cwiseAbs();
  const Eigen::Index settle = 600;  // 6 periods of 20 Hz
  EXPECT_LT(err.maxCoeff(), kToneEdgeTransient);
  EXPECT_LT(err.segment(settle, err.size() - 2 * settle).maxCoeff(), kToneInteriorError);
}

TEST(ButterworthZeroPhase, AnEmptyOrOutOfRangeBandIsAUsageErrorNamingTheOption) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(10, 1);
  ExpectErrorNaming([&] { ButterworthZeroPhase(100.0, 50.0, kBandFs, 8, x, "--band"); },
                    ErrorKind::kUsage, "--band", "100:50");
  ExpectErrorNaming([&] { ButterworthZeroPhase(1000.0, 0.0, kBandFs, 8, x, "--band"); },
                    ErrorKind::kUsage, "--band");
  ExpectErrorNaming([&] { ButterworthZeroPhase(10.0, 0.0, kBandFs, 3, x, "band"); },
                    ErrorKind::kUsage, "band");
}

}  // namespace
}  // namespace vibiso
