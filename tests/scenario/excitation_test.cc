#include "vibiso/scenario/excitation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <set>

#include "spectrum_util.h"

namespace vibiso {
namespace {

using testing::Fft;
using testing::UpwardCrossingFrequencies;

// RMS of a multisine over one period is exact up to rounding of N * K sums.
constexpr double kRmsExactTol = 1e-12;
// A DFT line that should be empty holds only rounding (relative to a line's N A / 2).
constexpr double kEmptyLineTol = 1e-9;
constexpr double kExcitationSigmas = 5.0;  // statistical tolerances: 5 standard deviations
// Zero-crossing frequency estimates (see disturbance_test.cc); log sweeps add O(T^2 f''/24).
constexpr double kChirpCrossingRelTol = 2e-3;

TEST(MaximumLengthLfsr, EveryOrderHasPeriodTwoToTheNMinusOne) {
  for (int n = MaximumLengthLfsr::kMinOrder; n <= MaximumLengthLfsr::kMaxOrder; ++n) {
    MaximumLengthLfsr l(n);
    const std::uint32_t start = l.state();
    const std::int64_t period = MaximumLengthLfsr::Period(n);
    std::int64_t ones = 0, steps = 0;
    do {
      ones += l.NextBit();
      ++steps;
    } while (l.state() != start && steps <= period);
    EXPECT_EQ(steps, period) << "order " << n;
    // An m-sequence has 2^(n-1) ones and 2^(n-1) - 1 zeros per period.
    EXPECT_EQ(ones, std::int64_t{1} << (n - 1)) << "order " << n;
  }
}

TEST(MaximumLengthLfsr, CircularAutocorrelationIsTwoValued) {
  // The defining property of an m-sequence in +/-1 form: R(0) = P, R(tau) = -1 otherwise.
  constexpr int kOrder = 7;
  const std::int64_t P = MaximumLengthLfsr::Period(kOrder);
  MaximumLengthLfsr l(kOrder);
  std::vector<int> s(P);
  for (auto& v : s) v = l.NextBit() ? 1 : -1;
  for (std::int64_t tau = 0; tau < P; ++tau) {
    std::int64_t r = 0;
    for (std::int64_t k = 0; k < P; ++k) r += s[k] * s[(k + tau) % P];
    EXPECT_EQ(r, tau == 0 ? P : -1) << "lag " << tau;
  }
}

ExcitationSpec Prbs(double amplitude, int order, int divider, std::vector<int> actuators) {
  ExcitationSpec e;
  e.type = ExcitationType::kPrbs;
  e.amplitude = amplitude;
  e.prbs_order = order;
  e.prbs_clock_divider = divider;
  e.actuators = std::move(actuators);
  return e;
}

TEST(ExcitationGenerator, PrbsIsPlusMinusAmplitudeHeldForTheClockDividerWithFullPeriod) {
  constexpr int kOrder = 6, kDiv = 3;
  constexpr std::int64_t kPeriod = 63 * kDiv;
  ExcitationGenerator g(Prbs(0.5, kOrder, kDiv, {1}), 1, 1000.0, 0.0, 1);
  Eigen::MatrixXd u(3 * kPeriod, 1);
  g.Next(u);
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    ASSERT_EQ(std::abs(u(k, 0)), 0.5) << k;
    if (k % kDiv != 0) {
      ASSERT_EQ(u(k, 0), u(k - 1, 0)) << k;
    }
    if (k + kPeriod < u.rows()) {
      ASSERT_EQ(u(k, 0), u(k + kPeriod, 0)) << k;
    }
  }
  // ... and no shorter period divides it.
  for (std::int64_t p = kDiv; p < kPeriod; p += kDiv) {
    bool same = true;
    for (Eigen::Index k = 0; k + p < u.rows() && same; ++k) same = u(k, 0) == u(k + p, 0);
    EXPECT_FALSE(same) << "period " << p;
  }
}

TEST(ExcitationGenerator, PrbsOnSeveralActuatorsIsNearlyUncorrelated) {
  constexpr int kOrder = 10;
  const std::int64_t P = MaximumLengthLfsr::Period(kOrder);
  ExcitationGenerator g(Prbs(1.0, kOrder, 1, {1, 2, 3}), 3, 1000.0, 0.0, 1);
  Eigen::MatrixXd u(P, 3);
  g.Next(u);
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      EXPECT_EQ(u.col(a).dot(u.col(b)), -1.0) << a << "," << b;  // shifted m-sequences
    }
  }
}

TEST(ExcitationGenerator, OnlyTheListedActuatorsAreExcited) {
  ExcitationGenerator g(Prbs(1.0, 5, 1, {2}), 3, 1000.0, 0.0, 1);
  Eigen::MatrixXd u(100, 3);
  g.Next(u);
  EXPECT_TRUE((u.col(0).array() == 0).all());
  EXPECT_TRUE((u.col(1).array().abs() == 1).all());
  EXPECT_TRUE((u.col(2).array() == 0).all());
}

TEST(MultisineLines, CoverExactlyTheBandAndZipperWithoutOverlap) {
  constexpr std::int64_t kN = 1000;
  constexpr double kFs = 1000.0;
  const auto all = MultisineLines(kN, kFs, 10.0, 100.0);
  ASSERT_EQ(all.size(), 91u);
  EXPECT_EQ(all.front(), 10);
  EXPECT_EQ(all.back(), 100);
  std::set<std::int64_t> seen;
  for (int j = 0; j < 3; ++j) {
    for (auto k : MultisineLines(kN, kFs, 10.0, 100.0, 3, j)) EXPECT_TRUE(seen.insert(k).second);
  }
  EXPECT_EQ(seen, std::set<std::int64_t>(all.begin(), all.end()));
  // DC and Nyquist are never used.
  const auto full = MultisineLines(8, 8.0, 0.0, 4.0);
  EXPECT_EQ(full, (std::vector<std::int64_t>{1, 2, 3}));
}

TEST(SchroederMultisine, HasExactRmsAndASpectrumExactlyOnItsLines) {
  constexpr std::int64_t kN = 1024;
  const auto lines = MultisineLines(kN, 1024.0, 20.0, 200.0);
  const Eigen::VectorXd u = SchroederMultisine(kN, lines, 0.3);
  EXPECT_NEAR(std::sqrt(u.squaredNorm() / kN), 0.3, kRmsExactTol);
  const auto X = Fft(u);
  const double line_mag = kN * 0.3 * std::sqrt(2.0 / lines.size()) / 2;
  const std::set<std::int64_t> on(lines.begin(), lines.end());
  for (std::int64_t k = 0; k <= kN / 2; ++k) {
    if (on.count(k)) {
      EXPECT_NEAR(std::abs(X[k]), line_mag, kEmptyLineTol * line_mag) << "line " << k;
    } else {
      EXPECT_NEAR(std::abs(X[k]), 0.0, kEmptyLineTol * line_mag) << "bin " << k;
    }
  }
}

TEST(SchroederMultisine, HasALowCrestFactor) {
  constexpr std::int64_t kN = 4096;
  const auto lines = MultisineLines(kN, 4096.0, 1.0, 1000.0);  // 1000 lines
  const Eigen::VectorXd u = SchroederMultisine(kN, lines, 1.0);
  const double crest = u.cwiseAbs().maxCoeff() / 1.0;
  // Schroeder phases give ~1.7 for a flat band; the same lines in phase give sqrt(2 K) = 45.
  EXPECT_LT(crest, 2.0);
  EXPECT_GT(crest, std::sqrt(2.0));  // no multisine is below a single sine's crest factor
}

TEST(ExcitationGenerator, MultisineRepeatsItsPeriodAndZippersActuators) {
  ExcitationSpec e;
  e.type = ExcitationType::kMultisine;
  e.rms = 0.2;
  e.band_lo_hz = 5.0;
  e.band_hi_hz = 100.0;
  e.period_samples = 512;
  e.actuators = {1, 2};
  ExcitationGenerator g(e, 2, 512.0, 0.0, 1);
  Eigen::MatrixXd u(1536, 2);
  g.Next(u.topRows(700));
  g.Next(u.bottomRows(836));
  EXPECT_EQ(u.topRows(512), u.middleRows(512, 512));
  EXPECT_EQ(u.topRows(512), u.bottomRows(512));
  const auto X0 = Fft(u.col(0).head(512)), X1 = Fft(u.col(1).head(512));
  for (int k = 1; k < 256; ++k) {
    // Disjoint spectra: at most one actuator has power at each line.
    EXPECT_LT(std::min(std::abs(X0[k]), std::abs(X1[k])), 1e-9) << "bin " << k;
  }
  EXPECT_NEAR(std::sqrt(u.col(1).head(512).squaredNorm() / 512), 0.2, kRmsExactTol);
}

ExcitationSpec Chirp(ChirpSweep sweep, double lo, double hi, double period) {
  ExcitationSpec e;
  e.type = ExcitationType::kChirp;
  e.amplitude = 1.0;
  e.sweep = sweep;
  e.band_lo_hz = lo;
  e.band_hi_hz = hi;
  e.period_s = period;
  e.actuators = {1};
  return e;
}

// One period of a chirp at 8 kHz: the frequency measured between upward zero crossings follows
// ChirpFrequency all the way. Returns the signal.
Eigen::MatrixXd ExpectChirpFollowsTheSweep(ChirpSweep sweep, double lo, double hi, double period) {
  constexpr double kChirpFs = 8000.0;
  ExcitationGenerator g(Chirp(sweep, lo, hi, period), 1, kChirpFs, 0.0, 1);
  Eigen::MatrixXd u(static_cast<Eigen::Index>(period * kChirpFs), 1);
  g.Next(u);
  const auto est = UpwardCrossingFrequencies(u.col(0), kChirpFs);
  EXPECT_GT(est.size(), 100u);
  for (const auto& z : est) {
    EXPECT_NEAR(z.f_hz, ChirpFrequency(z.t_s, lo, hi, period, sweep), kChirpCrossingRelTol * z.f_hz)
        << "t = " << z.t_s;
  }
  return u;
}

TEST(ExcitationGenerator, LinearChirpInstantaneousFrequencyFollowsTheSweep) {
  const Eigen::MatrixXd u = ExpectChirpFollowsTheSweep(ChirpSweep::kLinear, 10.0, 200.0, 2.0);
  EXPECT_LE(u.cwiseAbs().maxCoeff(), 1.0);
}

TEST(ExcitationGenerator, LogChirpInstantaneousFrequencyFollowsTheSweep) {
  ExpectChirpFollowsTheSweep(ChirpSweep::kLog, 5.0, 400.0, 4.0);
  // Log sweep: equal time per octave (5 -> 400 Hz is 6.32 octaves in 4 s).
  EXPECT_NEAR(ChirpFrequency(4.0 / std::log2(80.0), 5.0, 400.0, 4.0, ChirpSweep::kLog), 10.0, 1e-9);
}

TEST(ExcitationGenerator, WhiteNoiseHasTheRequestedRmsAndIndependentActuators) {
  constexpr int kN = 100000;
  ExcitationSpec e;
  e.type = ExcitationType::kWhite;
  e.rms = 0.1;
  e.actuators = {1, 2};
  ExcitationGenerator g(e, 2, 1000.0, 0.0, 3);
  Eigen::MatrixXd u(kN, 2);
  g.Next(u);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(std::sqrt(u.col(j).squaredNorm() / kN), 0.1,
                kExcitationSigmas * 0.1 / std::sqrt(2.0 * kN));
  }
  EXPECT_NEAR(u.col(0).dot(u.col(1)) / (0.01 * kN), 0.0, kExcitationSigmas / std::sqrt(kN));
}

TEST(ExcitationGenerator, SaturatesAtTheActuatorLimit) {
  ExcitationSpec e;
  e.type = ExcitationType::kWhite;
  e.rms = 1.0;
  e.actuators = {1};
  ExcitationGenerator g(e, 1, 1000.0, 1.5, 3);
  Eigen::MatrixXd u(10000, 1);
  g.Next(u);
  EXPECT_EQ(u.cwiseAbs().maxCoeff(), 1.5);  // some samples of N(0, 1) exceed 1.5 and are held
}

TEST(ExcitationPeak, IsFourRmsForWhiteAndTheExactPeakForAMultisine) {
  ExcitationSpec e;
  e.type = ExcitationType::kWhite;
  e.rms = 0.5;
  EXPECT_EQ(ExcitationPeak(e, 1000.0), 2.0);
  e.type = ExcitationType::kMultisine;
  e.period_samples = 256;
  e.band_lo_hz = 0;
  e.band_hi_hz = 128;
  e.actuators = {1};
  const auto u = SchroederMultisine(256, MultisineLines(256, 256.0, 0, 128), 0.5);
  EXPECT_EQ(ExcitationPeak(e, 256.0), u.cwiseAbs().maxCoeff());
}

TEST(ExcitationGenerator, BlockSizeDoesNotChangeTheSignal) {
  for (auto type : {ExcitationType::kWhite, ExcitationType::kPrbs, ExcitationType::kMultisine,
                    ExcitationType::kChirp}) {
    ExcitationSpec e;
    e.type = type;
    e.rms = 0.1;
    e.amplitude = 0.1;
    e.prbs_order = 8;
    e.prbs_clock_divider = 2;
    e.band_lo_hz = 1.0;
    e.band_hi_hz = 300.0;
    e.period_samples = 300;
    e.period_s = 0.7;
    e.actuators = {1, 3};
    ExcitationGenerator a(e, 3, 1000.0, 0.0, 5), b(e, 3, 1000.0, 0.0, 5);
    Eigen::MatrixXd ua(2000, 3), ub(2000, 3);
    a.Next(ua);
    for (int k = 0; k < 2000; k += 123) b.Next(ub.middleRows(k, std::min(123, 2000 - k)));
    EXPECT_EQ(ua, ub) << ToString(type);
  }
}

TEST(ExcitationType, NamesRoundTrip) {
  for (auto t : {ExcitationType::kNone, ExcitationType::kWhite, ExcitationType::kPrbs,
                 ExcitationType::kMultisine, ExcitationType::kChirp}) {
    ExcitationType back{};
    ASSERT_TRUE(FromString(ToString(t), &back));
    EXPECT_EQ(back, t);
  }
  ExcitationType unused{};
  EXPECT_FALSE(FromString("sine", &unused));
}

}  // namespace
}  // namespace vibiso
