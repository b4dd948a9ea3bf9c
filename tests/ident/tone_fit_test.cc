#include "vibiso/ident/tone_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using ::testing::HasSubstr;
using testing::MatrixNear;

// Noise-free data: the fit stops at rounding. The model is evaluated with a trigonometric
// recurrence restarted every 256 samples (drift ~1e-14) and the truth with exact cos(), so the
// residual floor is ~1e-14 and the parameters are recovered to ~1e-12; 1e-9 leaves a margin.
constexpr double kToneNoiseFreeTol = 1e-9;
// Noise-free frequency, Hz: its sensitivity is N / fs times larger than the amplitudes' (the
// frequency column grows with k), so it is pinned down even more tightly than kToneNoiseFreeTol.
constexpr double kNoiseFreeFreqTolHz = 1e-9;
// The requirement of issue 3: an off-bin tone at realistic SNR refined to better than 1e-3 Hz.
constexpr double kRealisticFreqTolHz = 1e-3;
// Reported standard errors vs the Cramer-Rao bound: J^T J at the estimate differs from the
// expected Fisher information by O(1/N) cross terms and sigma from SSR by ~1/sqrt(2 N q)
// (0.4 % here); 2 % is 5 of those, and far below the factor sqrt(2) that the SNR convention
// A^2 / sigma^2 instead of A^2 / (2 sigma^2) would make, or the 20-35 % that leaving the
// frequency's lever arm out of the phase error would make. (Measured: 0.9993 for all four.)
constexpr double kCramerRaoRelTol = 0.02;
// Empirical spread over kSeeds fits vs the mean reported SE: the sample SD of 40 values has a
// relative standard deviation of 1 / sqrt(2 x 39) = 11 %, so a factor 1.5 is ~3.5 sigma.
constexpr double kSpreadFactor = 1.5;
constexpr int kSeeds = 40;

struct Tone {
  double f;
  std::vector<double> amplitude, phase;  // per channel, phase at k = 0
};

// s_c(k) = bias_c + sum_t A cos(2 pi f k / fs + phi), with exact cos() per sample.
Eigen::MatrixXd MakeSignal(Eigen::Index n, double fs, const std::vector<Tone>& tones,
                           const std::vector<double>& bias) {
  const Eigen::Index q = static_cast<Eigen::Index>(bias.size());
  Eigen::MatrixXd s(n, q);
  for (Eigen::Index c = 0; c < q; ++c) {
    for (Eigen::Index k = 0; k < n; ++k) {
      double v = bias[c];
      for (const Tone& t : tones) {
        v += t.amplitude[c] *
             std::cos(2.0 * testing::kPi * t.f * static_cast<double>(k) / fs + t.phase[c]);
      }
      s(k, c) = v;
    }
  }
  return s;
}

void AddNoise(double sigma, std::mt19937_64& rng, Eigen::MatrixXd* s) {
  std::normal_distribution<double> n(0.0, sigma);
  for (Eigen::Index c = 0; c < s->cols(); ++c)
    for (Eigen::Index k = 0; k < s->rows(); ++k) (*s)(k, c) += n(rng);
}

double PhaseError(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * testing::kPi));
}

double SampleSd(const std::vector<double>& x) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

double Mean(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  return m / static_cast<double>(x.size());
}

// fs = 2000 Hz, f = 120 + sqrt(2)/100 Hz: f N / fs is not an integer for any N used here and
// f / fs is irrational, so the tone is neither on an FFT bin nor synchronised with the sampling.
const double kToneFitFs = 2000.0;
const double kOffBinHz = 120.0 + std::sqrt(2.0) / 100.0;

// The "realistic" case: amplitudes ~1 on 3 channels, white noise sigma 0.3 (SNR per channel
// A^2 / (2 sigma^2) = 7.4 dB), N = 20000 (10 s at 2 kHz).
constexpr Eigen::Index kRealisticN = 20000;
constexpr double kRealisticSigma = 0.3;
const Tone kRealisticTone{kOffBinHz, {1.0, 0.8, 1.2}, {0.4, -2.0, 2.9}};
const std::vector<double> kRealisticBias{0.1, -0.2, 0.05};

TEST(ToneFit, RecoversOffBinToneExactlyWithoutNoise) {
  const Eigen::Index n = 4000;
  const Tone tone{kOffBinHz, {0.8}, {0.7}};
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, {tone}, {0.25});
  const double start = kOffBinHz + 0.3 * kToneFitFs / n;  // 0.3 bins off
  const ToneFitResult fit = FitTones(s, kToneFitFs, {start}, ToneFitOptions{});
  ASSERT_EQ(fit.tones.size(), 1u);
  EXPECT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_TRUE(fit.tones[0].converged);
  EXPECT_NEAR(fit.tones[0].frequency_hz, kOffBinHz, kNoiseFreeFreqTolHz);
  EXPECT_NEAR(fit.tones[0].amplitude(0), 0.8, kToneNoiseFreeTol);
  EXPECT_LT(PhaseError(fit.tones[0].phase_rad(0), 0.7), kToneNoiseFreeTol);
  EXPECT_NEAR(fit.bias(0), 0.25, kToneNoiseFreeTol);
  EXPECT_LT(fit.residual_rms(0), kToneNoiseFreeTol);
  EXPECT_DOUBLE_EQ(fit.tones[0].start_hz, start);
}

TEST(ToneFit, RefinesOffBinToneBetterThanMilliHertzAtRealisticSnr) {
  std::mt19937_64 rng(20240);
  Eigen::MatrixXd s = MakeSignal(kRealisticN, kToneFitFs, {kRealisticTone}, kRealisticBias);
  AddNoise(kRealisticSigma, rng, &s);
  const double start = kOffBinHz - 0.3 * kToneFitFs / kRealisticN;
  const ToneFitResult fit = FitTones(s, kToneFitFs, {start}, ToneFitOptions{});
  EXPECT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_LT(std::abs(fit.tones[0].frequency_hz - kOffBinHz), kRealisticFreqTolHz);
  EXPECT_LT(std::abs(fit.tones[0].frequency_hz - kOffBinHz), 4.0 * fit.tones[0].frequency_se_hz);
  EXPECT_THAT(fit.termination, HasSubstr("CONVERGENCE"));
  EXPECT_GE(fit.iterations, 1);
}

TEST(ToneFit, StandardErrorsMatchCramerRaoBound) {
  std::mt19937_64 rng(77);
  Eigen::MatrixXd s = MakeSignal(kRealisticN, kToneFitFs, {kRealisticTone}, kRealisticBias);
  AddNoise(kRealisticSigma, rng, &s);
  const ToneFitResult fit =
      FitTones(s, kToneFitFs, {kOffBinHz + 0.2 * kToneFitFs / kRealisticN}, ToneFitOptions{});
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  // Kay (1993) sec. 3.7: one real tone in white noise, SNR A^2 / (2 sigma^2) per channel;
  // the channels share f, so their Fisher informations for f add.
  const double n = static_cast<double>(kRealisticN), s2 = kRealisticSigma * kRealisticSigma;
  double sum_a2 = 0.0;
  for (double a : kRealisticTone.amplitude) sum_a2 += a * a;
  const double var_f = 24.0 * s2 * kToneFitFs * kToneFitFs /
                       (4.0 * testing::kPi * testing::kPi * n * n * n * sum_a2);
  const ToneEstimate& t = fit.tones[0];
  EXPECT_NEAR(t.frequency_se_hz / std::sqrt(var_f), 1.0, kCramerRaoRelTol);
  const double k_mid = 0.5 * (n - 1.0);
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double a = kRealisticTone.amplitude[c];
    EXPECT_NEAR(t.amplitude_se(c) / std::sqrt(2.0 * s2 / n), 1.0, kCramerRaoRelTol) << c;
    // Phase at k = 0: the middle-sample phase plus the frequency's lever arm k_mid.
    const double dphi_df = 2.0 * testing::kPi * k_mid / kToneFitFs;
    const double var_phi = 2.0 * s2 / (a * a * n) + dphi_df * dphi_df * var_f;
    EXPECT_NEAR(t.phase_se_rad(c) / std::sqrt(var_phi), 1.0, kCramerRaoRelTol) << c;
    EXPECT_NEAR(fit.bias_se(c) / std::sqrt(s2 / n), 1.0, kCramerRaoRelTol) << c;
  }
}

TEST(ToneFit, EmpiricalSpreadOverSeedsAgreesWithReportedStandardErrors) {
  std::vector<double> f, f_se, amp, amp_se, phase, phase_se, bias, bias_se;
  const Eigen::MatrixXd clean =
      MakeSignal(kRealisticN, kToneFitFs, {kRealisticTone}, kRealisticBias);
  for (int seed = 0; seed < kSeeds; ++seed) {
    std::mt19937_64 rng(1000 + seed);
    Eigen::MatrixXd s = clean;
    AddNoise(kRealisticSigma, rng, &s);
    const ToneFitResult fit =
        FitTones(s, kToneFitFs, {kOffBinHz + 0.3 * kToneFitFs / kRealisticN}, ToneFitOptions{});
    ASSERT_TRUE(fit.converged) << "seed " << seed << "\n" << fit.BriefReport();
    const ToneEstimate& t = fit.tones[0];
    f.push_back(t.frequency_hz);
    f_se.push_back(t.frequency_se_hz);
    amp.push_back(t.amplitude(1));
    amp_se.push_back(t.amplitude_se(1));
    // Unwrap about the truth before taking the spread (truth -2.0 rad is away from +-pi).
    phase.push_back(kRealisticTone.phase[1] +
                    std::remainder(t.phase_rad(1) - kRealisticTone.phase[1], 2.0 * testing::kPi));
    phase_se.push_back(t.phase_se_rad(1));
    bias.push_back(fit.bias(2));
    bias_se.push_back(fit.bias_se(2));
  }
  const auto check = [](const char* what, const std::vector<double>& x,
                        const std::vector<double>& se) {
    const double ratio = SampleSd(x) / Mean(se);
    EXPECT_GT(ratio, 1.0 / kSpreadFactor) << what;
    EXPECT_LT(ratio, kSpreadFactor) << what;
  };
  check("frequency", f, f_se);
  check("amplitude", amp, amp_se);
  check("phase", phase, phase_se);
  check("bias", bias, bias_se);
  // And the estimates are unbiased within their spread (mean error < 3 SE / sqrt(seeds)).
  EXPECT_LT(std::abs(Mean(f) - kOffBinHz), 3.0 * Mean(f_se) / std::sqrt(kSeeds));
}

TEST(ToneFit, ResolvesTwoTonesThreeBinsApart) {
  // 60 and 61.5 Hz with N = 4000 at 2 kHz: 3 bins (1.5 Hz) apart, their main lobes overlap.
  const Eigen::Index n = 4000;
  const Tone a{60.0 + std::sqrt(3.0) / 1000.0, {1.0, 0.3}, {0.2, -1.1}};
  const Tone b{61.5 - std::sqrt(5.0) / 1000.0, {0.5, 0.9}, {2.5, 1.0}};
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, {a, b}, {0.0, 0.0});
  const double bin = kToneFitFs / n;
  const ToneFitResult fit =
      FitTones(s, kToneFitFs, {a.f + 0.3 * bin, b.f - 0.3 * bin}, ToneFitOptions{});
  EXPECT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_NEAR(fit.tones[0].frequency_hz, a.f, kNoiseFreeFreqTolHz);
  EXPECT_NEAR(fit.tones[1].frequency_hz, b.f, kNoiseFreeFreqTolHz);
  for (Eigen::Index c = 0; c < 2; ++c) {
    EXPECT_NEAR(fit.tones[0].amplitude(c), a.amplitude[c], kToneNoiseFreeTol);
    EXPECT_NEAR(fit.tones[1].amplitude(c), b.amplitude[c], kToneNoiseFreeTol);
    EXPECT_LT(PhaseError(fit.tones[0].phase_rad(c), a.phase[c]), kToneNoiseFreeTol);
    EXPECT_LT(PhaseError(fit.tones[1].phase_rad(c), b.phase[c]), kToneNoiseFreeTol);
  }
}

std::vector<Tone> FiveTones() {
  return {{50.0 + std::sqrt(2.0) / 7.0, {1.0, 0.2}, {0.1, 0.2}},
          {123.4567, {0.4, 0.7}, {-1.3, 3.0}},
          {241.0 + std::sqrt(7.0) / 13.0, {0.05, 1.5}, {2.2, -0.4}},
          {333.333, {0.8, 0.01}, {-3.0, 1.7}},
          {777.7 + std::sqrt(11.0) / 10.0, {0.3, 0.3}, {0.0, -2.2}}};
}

TEST(ToneFit, FitsFiveTonesOnTwoChannelsWithoutNoise) {
  const Eigen::Index n = 6000;
  const std::vector<Tone> tones = FiveTones();
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, tones, {-0.5, 1.25});
  std::vector<double> start;
  const double bin = kToneFitFs / n;
  for (size_t t = 0; t < tones.size(); ++t)
    start.push_back(tones[t].f + (t % 2 ? 0.3 : -0.3) * bin);
  const ToneFitResult fit = FitTones(s, kToneFitFs, start, ToneFitOptions{});
  EXPECT_TRUE(fit.converged) << fit.BriefReport();
  for (size_t t = 0; t < tones.size(); ++t) {
    EXPECT_NEAR(fit.tones[t].frequency_hz, tones[t].f, kNoiseFreeFreqTolHz) << t;
    for (Eigen::Index c = 0; c < 2; ++c) {
      EXPECT_NEAR(fit.tones[t].amplitude(c), tones[t].amplitude[c], kToneNoiseFreeTol) << t;
      EXPECT_LT(PhaseError(fit.tones[t].phase_rad(c), tones[t].phase[c]), kToneNoiseFreeTol) << t;
    }
  }
  EXPECT_NEAR(fit.bias(0), -0.5, kToneNoiseFreeTol);
  EXPECT_NEAR(fit.bias(1), 1.25, kToneNoiseFreeTol);
}

TEST(ToneFit, EvaluateTonesReproducesNoiseFreeSignal) {
  const Eigen::Index n = 6000;
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, FiveTones(), {-0.5, 1.25});
  std::vector<double> start;
  for (const Tone& t : FiveTones()) start.push_back(t.f + 0.2 * kToneFitFs / n);
  const ToneFitResult fit = FitTones(s, kToneFitFs, start, ToneFitOptions{});
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_TRUE(MatrixNear(EvaluateTones(fit, n), s, kToneNoiseFreeTol));
  EXPECT_EQ(EvaluateTones(fit, 0).rows(), 0);
}

TEST(ToneFit, WithoutBiasReportsZeroBiasAndFitsZeroMeanSignal) {
  const Eigen::Index n = 3000;
  const Tone tone{kOffBinHz, {0.6, 1.1}, {1.0, -0.3}};
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, {tone}, {0.0, 0.0});
  ToneFitOptions opt;
  opt.fit_bias = false;
  const ToneFitResult fit = FitTones(s, kToneFitFs, {kOffBinHz + 0.25 * kToneFitFs / n}, opt);
  EXPECT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_NEAR(fit.tones[0].frequency_hz, kOffBinHz, kNoiseFreeFreqTolHz);
  EXPECT_NEAR(fit.tones[0].amplitude(1), 1.1, kToneNoiseFreeTol);
  EXPECT_EQ(fit.bias, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(fit.bias_se, Eigen::VectorXd::Zero(2));
}

TEST(ToneFit, WithoutBiasAnOffsetIsLeftInTheResidual) {
  const Eigen::Index n = 3000;
  const Tone tone{kOffBinHz, {0.6}, {1.0}};
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, {tone}, {0.4});
  ToneFitOptions opt;
  opt.fit_bias = false;
  const ToneFitResult fit = FitTones(s, kToneFitFs, {kOffBinHz}, opt);
  // The offset is (nearly) orthogonal to the tone, so it stays in e(k): RMS ~ 0.4.
  EXPECT_NEAR(fit.residual_rms(0), 0.4, 1e-3);
}

TEST(ToneFit, PhaseNearPlusMinusPiIsWrappedIntoHalfOpenInterval) {
  const Eigen::Index n = 4000;
  const Tone tone{
      kOffBinHz, {1.0, 1.0, 1.0}, {testing::kPi - 1e-4, -testing::kPi + 1e-4, testing::kPi}};
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, {tone}, {0.0, 0.0, 0.0});
  const ToneFitResult fit =
      FitTones(s, kToneFitFs, {kOffBinHz - 0.3 * kToneFitFs / n}, ToneFitOptions{});
  ASSERT_TRUE(fit.converged) << fit.BriefReport();
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double phi = fit.tones[0].phase_rad(c);
    EXPECT_GT(phi, -testing::kPi) << c;
    EXPECT_LE(phi, testing::kPi) << c;
    EXPECT_LT(PhaseError(phi, tone.phase[c]), kToneNoiseFreeTol) << c;
  }
  EXPECT_GT(fit.tones[0].phase_rad(0), 3.0);   // stays just below +pi
  EXPECT_LT(fit.tones[0].phase_rad(1), -3.0);  // stays just above -pi
}

TEST(ToneFit, ChannelWithoutTheToneDoesNotBreakTheFit) {
  // Channel 2 holds only a bias: its frequency column is identically zero.
  const Eigen::Index n = 4000;
  const Tone tone{kOffBinHz, {0.9, 0.0}, {0.3, 0.0}};
  const Eigen::MatrixXd s = MakeSignal(n, kToneFitFs, {tone}, {0.0, 2.0});
  const ToneFitResult fit =
      FitTones(s, kToneFitFs, {kOffBinHz + 0.3 * kToneFitFs / n}, ToneFitOptions{});
  EXPECT_TRUE(fit.converged) << fit.BriefReport();
  EXPECT_NEAR(fit.tones[0].frequency_hz, kOffBinHz, kNoiseFreeFreqTolHz);
  EXPECT_NEAR(fit.tones[0].amplitude(1), 0.0, kToneNoiseFreeTol);
  EXPECT_NEAR(fit.bias(1), 2.0, kToneNoiseFreeTol);
}

TEST(ToneFit, StartFiveBinsOffIsReportedUnconvergedWithoutThrowing) {
  std::mt19937_64 rng(5);
  Eigen::MatrixXd s = MakeSignal(kRealisticN, kToneFitFs, {kRealisticTone}, kRealisticBias);
  AddNoise(kRealisticSigma, rng, &s);
  const double start = kOffBinHz + 5.0 * kToneFitFs / kRealisticN;
  ToneFitResult fit;
  ASSERT_NO_THROW(fit = FitTones(s, kToneFitFs, {start}, ToneFitOptions{}));
  EXPECT_FALSE(fit.converged) << fit.BriefReport();
  EXPECT_FALSE(fit.tones[0].converged);
  EXPECT_GE(fit.tones[0].nearby_residual_ratio, 1.0);
  EXPECT_THAT(fit.BriefReport(), HasSubstr("NOT converged"));
}

TEST(ToneFit, StartOneBinOffIsRescuedByTheStartScan) {
  // One bin off, the least-squares amplitude at the start sits on the Dirichlet kernel's null:
  // without the scan the frequency gradient vanishes and the fit wanders off (3.5 bins here).
  std::mt19937_64 rng(8);
  Eigen::MatrixXd s = MakeSignal(kRealisticN, kToneFitFs, {kRealisticTone}, kRealisticBias);
  AddNoise(kRealisticSigma, rng, &s);
  const double start = kOffBinHz + 1.0 * kToneFitFs / kRealisticN;
  const ToneFitResult scanned = FitTones(s, kToneFitFs, {start}, ToneFitOptions{});
  EXPECT_TRUE(scanned.converged) << scanned.BriefReport();
  EXPECT_LT(std::abs(scanned.tones[0].frequency_hz - kOffBinHz), kRealisticFreqTolHz);
  ToneFitOptions no_scan;
  no_scan.start_scan_bins = 0.0;
  const ToneFitResult plain = FitTones(s, kToneFitFs, {start}, no_scan);
  EXPECT_FALSE(plain.converged) << plain.BriefReport();
}

TEST(ToneFit, FoundToneHasSmallNearbyResidualRatio) {
  std::mt19937_64 rng(6);
  Eigen::MatrixXd s = MakeSignal(kRealisticN, kToneFitFs, {kRealisticTone}, kRealisticBias);
  AddNoise(kRealisticSigma, rng, &s);
  const ToneFitResult fit = FitTones(s, kToneFitFs, {kOffBinHz}, ToneFitOptions{});
  // Residual amplitude ~2 sigma / sqrt(N) per channel against |A| = 1.75 (RSS of 3 channels).
  EXPECT_LT(fit.tones[0].nearby_residual_ratio, 0.02);
}

TEST(ToneFit, RejectsStartFrequencyOutsideOpenNyquistBand) {
  const Eigen::MatrixXd s = MakeSignal(1000, kToneFitFs, {{100.0, {1.0}, {0.0}}}, {0.0});
  for (double bad : {0.0, -5.0, 1000.0, 1500.0, std::nan("")}) {
    ExpectErrorNaming(
        [&] {
          FitTones(s, kToneFitFs, {100.0, bad}, ToneFitOptions{});
        },
        ErrorKind::kUsage, "start_hz[1]");
  }
}

TEST(ToneFit, RejectsBadSampleRateAndOptions) {
  const Eigen::MatrixXd s = MakeSignal(1000, kToneFitFs, {{100.0, {1.0}, {0.0}}}, {0.0});
  const auto expect_usage = [&](double fs, const ToneFitOptions& o, const char* name) {
    ExpectErrorNaming([&] { FitTones(s, fs, {100.0}, o); }, ErrorKind::kUsage, name);
  };
  expect_usage(0.0, {}, "fs");
  ToneFitOptions o;
  o.max_iterations = 0;
  expect_usage(kToneFitFs, o, "max_iterations");
  o = {};
  o.max_shift_bins = 0.0;
  expect_usage(kToneFitFs, o, "max_shift_bins");
  o = {};
  o.parameter_tolerance = -1.0;
  expect_usage(kToneFitFs, o, "parameter_tolerance");
  o = {};
  o.start_scan_bins = -0.5;
  expect_usage(kToneFitFs, o, "start_scan_bins");
  ExpectErrorNaming([&] { FitTones(s, kToneFitFs, {}, ToneFitOptions{}); }, ErrorKind::kUsage,
                    "start_hz");
}

TEST(ToneFit, RejectsTooFewSamplesForTheParameterCount) {
  // 2 tones, 1 channel, bias: P = 2 + 5 = 7 parameters, so N = 7 is one too few.
  const Eigen::MatrixXd s = MakeSignal(7, kToneFitFs, {{100.0, {1.0}, {0.0}}}, {0.0});
  ExpectErrorNaming(
      [&] {
        FitTones(s, kToneFitFs, {100.0, 300.0}, ToneFitOptions{});
      },
      ErrorKind::kInput, "too few samples");
  const Eigen::MatrixXd eight = MakeSignal(8, kToneFitFs, {{100.0, {1.0}, {0.0}}}, {0.0});
  EXPECT_NO_THROW(FitTones(eight, kToneFitFs, {100.0, 300.0}, ToneFitOptions{}));
}

TEST(ToneFit, RejectsNonFiniteSampleNamingChannelAndSample) {
  Eigen::MatrixXd s = MakeSignal(1000, kToneFitFs, {{100.0, {1.0, 1.0}, {0.0, 0.0}}}, {0.0, 0.0});
  s(17, 1) = std::nan("");
  ExpectErrorNaming([&] { FitTones(s, kToneFitFs, {100.0}, ToneFitOptions{}); }, ErrorKind::kInput,
                    "channel 2 sample 17");
}

TEST(ToneFit, BriefReportListsEachToneWithItsStandardError) {
  const Eigen::MatrixXd s = MakeSignal(4000, kToneFitFs, FiveTones(), {0.0, 0.0});
  std::vector<double> start;
  for (const Tone& t : FiveTones()) start.push_back(t.f);
  const std::string report = FitTones(s, kToneFitFs, start, ToneFitOptions{}).BriefReport();
  EXPECT_THAT(report, HasSubstr("tone 5: 778.031662"));
  EXPECT_THAT(report, HasSubstr("+-"));
  EXPECT_THAT(report, HasSubstr("ch2: amplitude"));
}

}  // namespace
}  // namespace vibiso
