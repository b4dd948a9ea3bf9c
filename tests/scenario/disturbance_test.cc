#include "vibiso/scenario/disturbance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "spectrum_util.h"

namespace vibiso {
namespace {

using testing::DftBin;
using testing::Fft;
using testing::UpwardCrossingFrequencies;

// A tone on an exact DFT bin: amplitude N A / 2; only rounding of sin() sums remains.
constexpr double kBinTol = 1e-9;
// Statistical tolerances are 5 standard deviations of the estimator for the sample count used
// (a correct generator fails with probability < 1e-6; a wrong RMS by a few % always fails).
constexpr double kDisturbanceSigmas = 5.0;
// Zero-crossing frequency estimates: linear interpolation of the crossings biases the period
// by O((2 pi f / fs)^2 / 6) relative, and the two crossings' biases largely cancel.
constexpr double kToneCrossingRelTol = 1e-3;
// Closed-form integrals vs. the implementation's sums: a few ulps of cycles.
constexpr double kCyclesTol = 1e-9;

TEST(MakeRandomStream, SameArgumentsGiveSameStreamAndOthersDiffer) {
  auto a = MakeRandomStream(42, 1, 0), b = MakeRandomStream(42, 1, 0);
  auto c = MakeRandomStream(43, 1, 0), d = MakeRandomStream(42, 2, 0),
       e = MakeRandomStream(42, 1, 1);
  const auto va = a();
  EXPECT_EQ(va, b());
  EXPECT_NE(va, c());
  EXPECT_NE(va, d());
  EXPECT_NE(va, e());
}

TEST(GaussianSource, HasZeroMeanAndUnitVariance) {
  GaussianSource g(MakeRandomStream(1, 9, 0));
  constexpr int kN = 400000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < kN; ++i) {
    const double v = g.Next();
    sum += v;
    sum2 += v * v;
    sum4 += v * v * v * v;
  }
  const double mean = sum / kN, var = sum2 / kN, kurt = sum4 / kN / (var * var);
  EXPECT_NEAR(mean, 0.0, kDisturbanceSigmas / std::sqrt(kN));
  EXPECT_NEAR(var, 1.0, kDisturbanceSigmas * std::sqrt(2.0 / kN));
  EXPECT_NEAR(kurt, 3.0, kDisturbanceSigmas * std::sqrt(96.0 / kN));  // Gaussian, not uniform (1.8)
}

TEST(FrequencyProfile, CyclesMatchClosedFormForHoldRampHold) {
  // 100 Hz until 4 s, linear to 140 Hz at 5 s, then 140 Hz.
  const FrequencyProfile p({{0.0, 100.0}, {4.0, 100.0}, {5.0, 140.0}});
  EXPECT_NEAR(p.CyclesAt(2.0), 200.0, kCyclesTol);
  EXPECT_NEAR(p.CyclesAt(4.0), 400.0, kCyclesTol);
  EXPECT_NEAR(p.CyclesAt(4.5), 400.0 + 100.0 * 0.5 + 0.5 * 40.0 * 0.25, kCyclesTol);
  EXPECT_NEAR(p.CyclesAt(5.0), 400.0 + 120.0, kCyclesTol);
  EXPECT_NEAR(p.CyclesAt(7.0), 520.0 + 280.0, kCyclesTol);
  EXPECT_NEAR(p.CyclesAt(-1.0), -100.0, kCyclesTol);  // holds f_0 before the first breakpoint
  EXPECT_DOUBLE_EQ(p.FrequencyAt(4.25), 110.0);
  EXPECT_DOUBLE_EQ(p.MaxFrequency(), 140.0);
}

TEST(FrequencyProfile, PhaseIsContinuousAcrossAStep) {
  // A step from 50 to 80 Hz at 1 s (two breakpoints at the same time).
  const FrequencyProfile p({{0.0, 50.0}, {1.0, 50.0}, {1.0, 80.0}});
  constexpr double kEps = 1e-9;
  EXPECT_NEAR(p.CyclesAt(1.0 - kEps), p.CyclesAt(1.0 + kEps), 1e-6);
  EXPECT_DOUBLE_EQ(p.FrequencyAt(0.5), 50.0);
  EXPECT_DOUBLE_EQ(p.FrequencyAt(1.5), 80.0);
  EXPECT_NEAR(p.CyclesAt(2.0), 50.0 + 80.0, kCyclesTol);
}

TEST(FrequencyProfile, DerivativeOfCyclesIsTheFrequency) {
  const FrequencyProfile p({{0.5, 20.0}, {1.0, 20.0}, {1.5, 90.0}, {2.0, 60.0}, {3.0, 60.0}});
  constexpr double kH = 1e-6;
  for (double t = 0.0; t < 3.5; t += 0.0173) {
    const double numeric = (p.CyclesAt(t + kH) - p.CyclesAt(t - kH)) / (2 * kH);
    EXPECT_NEAR(numeric, p.FrequencyAt(t), 1e-3) << "t = " << t;
  }
}

TEST(AddHarmonicSeries, ToneHasItsAmplitudeAndPhaseAtTheExactBin) {
  constexpr double kFs = 1000.0;
  constexpr int kN = 1000;
  HarmonicSeries s;
  s.fundamental = FrequencyProfile::Constant(50.0);  // bin 50
  s.amplitudes = {2.5};
  s.phases_rad = {0.3};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kN);
  AddHarmonicSeries(s, kFs, 0, x);
  // a sin(w t + phi) = (a/2j) (e^{j(w t + phi)} - e^{-j(w t + phi)}): bin 50 holds N a/(2j) e^{j
  // phi}.
  const std::complex<double> x50 = DftBin(x, 50.0);
  EXPECT_NEAR(std::abs(x50), kN * 2.5 / 2, kBinTol * kN);
  EXPECT_NEAR(std::arg(x50 * std::complex<double>(0, 1)), 0.3, kBinTol);
  EXPECT_NEAR(std::abs(DftBin(x, 49.0)), 0.0, kBinTol * kN);
  EXPECT_NEAR(std::abs(DftBin(x, 51.0)), 0.0, kBinTol * kN);
}

TEST(AddHarmonicSeries, EachHarmonicSitsAtItsMultipleOfTheFundamental) {
  constexpr double kFs = 1200.0;
  constexpr int kN = 1200;
  HarmonicSeries s;
  s.fundamental = FrequencyProfile::Constant(60.0);
  s.amplitudes = {1.0, 0.3, 0.1};
  s.phases_rad = {0.0, 0.5, 1.0};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(kN);
  AddHarmonicSeries(s, kFs, 0, x);
  for (int h = 1; h <= 3; ++h) {
    const std::complex<double> X = DftBin(x, 60.0 * h);
    EXPECT_NEAR(std::abs(X), kN * s.amplitudes[h - 1] / 2, kBinTol * kN) << "harmonic " << h;
    EXPECT_NEAR(std::arg(X * std::complex<double>(0, 1)), s.phases_rad[h - 1], kBinTol);
  }
  EXPECT_NEAR(std::abs(DftBin(x, 240.0)), 0.0, kBinTol * kN);
}

TEST(AddHarmonicSeries, StartingSampleShiftsTheSignal) {
  HarmonicSeries s;
  s.fundamental = FrequencyProfile({{0.0, 30.0}, {0.2, 30.0}, {0.4, 70.0}});
  s.amplitudes = {1.0};
  s.phases_rad = {0.2};
  Eigen::VectorXd whole = Eigen::VectorXd::Zero(1000), part = Eigen::VectorXd::Zero(400);
  AddHarmonicSeries(s, 1000.0, -100, whole);
  AddHarmonicSeries(s, 1000.0, 300, part);
  EXPECT_EQ(part, whole.segment(400, 400));
}

TEST(AddHarmonicSeries, VaryingToneFollowsItsProfileWithoutPhaseJumps) {
  constexpr double kFs = 4000.0;
  const std::vector<ProfilePoint> pts = {{0.0, 100.0}, {1.0, 100.0}, {1.5, 140.0}, {3.0, 140.0}};
  HarmonicSeries s;
  s.fundamental = FrequencyProfile(pts);
  s.amplitudes = {1.0};
  s.phases_rad = {0.0};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3.0 * kFs));
  AddHarmonicSeries(s, kFs, 0, x);
  for (const auto& e : UpwardCrossingFrequencies(x, kFs)) {
    const double period = 1.0 / e.f_hz;
    // Skip the periods that straddle a corner of the profile, where f is not linear.
    if (std::abs(e.t_s - 1.0) < period || std::abs(e.t_s - 1.5) < period) continue;
    EXPECT_NEAR(e.f_hz, s.fundamental.FrequencyAt(e.t_s), kToneCrossingRelTol * e.f_hz)
        << "t = " << e.t_s;
  }
  // No phase jump: a sample-to-sample step never exceeds the largest slope 2 pi f_max A / fs.
  const double max_step = 2 * M_PI * 140.0 / kFs;
  for (Eigen::Index k = 0; k + 1 < x.size(); ++k) {
    ASSERT_LE(std::abs(x(k + 1) - x(k)), max_step * (1 + 1e-9)) << "sample " << k;
  }
}

TEST(BandNoise, WhiteNoiseHasTheRequestedRms) {
  constexpr int kN = 200000;
  constexpr double kRms = 0.7;
  BandNoise n(kRms, 0.0, 500.0, 1000.0, MakeRandomStream(3, 1, 0));
  EXPECT_DOUBLE_EQ(n.filter_power_gain(), 1.0);
  Eigen::VectorXd x(kN);
  n.Fill(x);
  const double rms = std::sqrt(x.squaredNorm() / kN);
  // RMS of N Gaussian samples: relative standard deviation 1 / sqrt(2 N).
  EXPECT_NEAR(rms, kRms, kDisturbanceSigmas * kRms / std::sqrt(2.0 * kN));
}

TEST(BandNoise, BandLimitedNoiseHasTheRequestedRmsAndStaysInItsBand) {
  constexpr double kFs = 1000.0;
  constexpr int kN = 1 << 18;
  constexpr double kRms = 2.0, kLo = 50.0, kHi = 150.0;
  BandNoise n(kRms, kLo, kHi, kFs, MakeRandomStream(4, 1, 0));
  Eigen::VectorXd x(kN);
  n.Fill(x);
  const double rms = std::sqrt(x.squaredNorm() / kN);
  // Samples are correlated: about 2 B T = 2 (hi - lo) N / fs independent ones.
  const double n_eff = 2.0 * (kHi - kLo) * kN / kFs;
  EXPECT_NEAR(rms, kRms, kDisturbanceSigmas * kRms / std::sqrt(2.0 * n_eff));
  const auto X = Fft(x);
  double total = 0, in_band = 0, far = 0;
  for (int k = 1; k < kN / 2; ++k) {
    const double f = k * kFs / kN, p = std::norm(X[k]);
    total += p;
    if (f >= kLo && f <= kHi) in_band += p;
    if (f < kLo / 3 || f > 3 * kHi) far += p;
  }
  // A 4th-order Butterworth edge passes ~90 % in band (its skirts hold the rest) and is down
  // 38 dB or more a factor of 3 outside.
  EXPECT_GT(in_band / total, 0.8);
  EXPECT_LT(far / total, 1e-3);
}

TEST(BandNoise, IsStationaryFromItsFirstSample) {
  // The warm-up must leave no start-up transient: over many independent streams, the RMS of the
  // first 10 samples is the requested RMS (from rest it would be a small fraction of it, the
  // 20 Hz low-pass taking ~15 ms to respond).
  constexpr int kStreams = 2000, kLen = 10;
  double sum2 = 0;
  for (int s = 0; s < kStreams; ++s) {
    BandNoise n(1.0, 2.0, 20.0, 1000.0, MakeRandomStream(5, 1, s));
    Eigen::VectorXd x(kLen);
    n.Fill(x);
    sum2 += x.squaredNorm();
  }
  const double rms_head = std::sqrt(sum2 / (kStreams * kLen));
  // 10 samples in 10 ms of an 18 Hz-wide band are about one independent value per stream.
  EXPECT_NEAR(rms_head, 1.0, kDisturbanceSigmas / std::sqrt(2.0 * kStreams));
}

TEST(DisturbanceGenerator, BlockByBlockEqualsOneGo) {
  DisturbanceSpec spec;
  spec.tones = {{50.0, 1.0, 10.0, 1}};
  spec.varying_tones = {{{{0.0, 20.0}, {0.5, 80.0}}, 0.5, 0.0, 2}};
  spec.harmonics = {{60.0, {}, {1.0, 0.2}, {0.0, 90.0}, 1}};
  spec.noise = {{0.3, 0.0, 500.0, 1}, {0.1, 5.0, 100.0, 2}};
  spec.bias = {0.25, -1.0};
  DisturbanceGenerator one(spec, 2, 1000.0, 11, -50), blocks(spec, 2, 1000.0, 11, -50);
  Eigen::MatrixXd a(1000, 2), b(1000, 2);
  one.Next(a);
  for (int k = 0; k < 1000; k += 37) {
    const int rows = std::min(37, 1000 - k);
    blocks.Next(b.middleRows(k, rows));
  }
  EXPECT_EQ(a, b);
}

TEST(DisturbanceGenerator, PutsEachComponentOnItsSource) {
  DisturbanceSpec spec;
  spec.tones = {{100.0, 2.0, 0.0, 2}};
  spec.bias = {0.5, 0.0, 0.0};
  DisturbanceGenerator g(spec, 3, 1000.0, 1, 0);
  Eigen::MatrixXd w(1000, 3);
  g.Next(w);
  EXPECT_TRUE((w.col(0).array() == 0.5).all());
  EXPECT_NEAR(std::abs(DftBin(w.col(1), 100.0)), 1000.0, kBinTol * 1000);
  EXPECT_TRUE((w.col(2).array() == 0.0).all());
}

TEST(SensorNoiseGenerator, HasTheRequestedRmsPerSensorAndIndependentStreams) {
  constexpr int kN = 100000;
  SensorNoiseGenerator g({1e-3, 2e-3}, 8);
  Eigen::MatrixXd n(kN, 2);
  g.Next(n);
  const Eigen::VectorXd rms = (n.colwise().squaredNorm() / kN).cwiseSqrt().transpose();
  EXPECT_NEAR(rms(0), 1e-3, kDisturbanceSigmas * 1e-3 / std::sqrt(2.0 * kN));
  EXPECT_NEAR(rms(1), 2e-3, kDisturbanceSigmas * 2e-3 / std::sqrt(2.0 * kN));
  const double corr = n.col(0).dot(n.col(1)) / (rms(0) * rms(1) * kN);
  EXPECT_NEAR(corr, 0.0, kDisturbanceSigmas / std::sqrt(kN));
}

TEST(ReferenceGenerator, TachometerPulsesOncePerCycleOfItsProfile) {
  ReferenceSpec spec;
  spec.type = ReferenceType::kTachometer;
  spec.frequency_hz = 60.0;
  spec.duty = 0.1;
  spec.amplitude = 5.0;
  ReferenceGenerator g(spec, 1, 1200.0, 0);
  ASSERT_EQ(g.channels(), 1);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(1200, 1), x(1200, 1);
  g.Next(w, x);
  int rising = 0, high = 0;
  for (int k = 0; k < 1200; ++k) {
    if (x(k, 0) == 5.0) ++high;
    if (x(k, 0) == 5.0 && (k == 0 || x(k - 1, 0) == 0.0)) ++rising;
    ASSERT_TRUE(x(k, 0) == 0.0 || x(k, 0) == 5.0);
  }
  EXPECT_EQ(rising, 60);    // one pulse per 60 Hz cycle in 1 s
  EXPECT_EQ(high, 60 * 2);  // 20 samples per cycle, duty 0.1
}

TEST(ReferenceGenerator, DriveCopiesTheDisturbanceSources) {
  ReferenceSpec spec;
  spec.type = ReferenceType::kDrive;
  ReferenceGenerator g(spec, 2, 1000.0, 0);
  ASSERT_EQ(g.channels(), 2);
  const Eigen::MatrixXd w = Eigen::MatrixXd::Random(64, 2);
  Eigen::MatrixXd x(64, 2);
  g.Next(w, x);
  EXPECT_EQ(x, w);
}

}  // namespace
}  // namespace vibiso
