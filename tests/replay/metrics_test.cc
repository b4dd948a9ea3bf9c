#include "vibiso/replay/metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using ::testing::HasSubstr;

// A ratio of mean squares of g x and x: exact but for rounding of the squares and sums.
constexpr double kExactRatioDb = 1e-9;
// Hann main-lobe sum: >= 99.91 % of an off-bin tone's power (worst case, half a bin off), i.e.
// within 0.004 dB; leakage of the other test tone (70 bins away) is below -100 dB.
constexpr double kLobeCaptureDb = 0.01;
// Line reduction of two tones with different gains: the lobe sums differ only by the other
// tone's leakage (< -100 dB, scaled by a gain ratio of 5) and rounding.
constexpr double kToneSeparationDb = 1e-3;
// Convergence time: linear interpolation in dB between block centres 50 ms apart errs by at most
// Tb^2 / (8 tau (1 + x)) = 0.3 ms here, the block mean versus the centre value by 0.2 ms.
constexpr double kConvergenceTolS = 1e-3;
// Mean squares of two independent white records of 20000 samples: each relative std
// sqrt(2/N) = 1 %, the ratio 0.06 dB (1 sigma); 5 sigma.
constexpr double kIndependentNoiseDb = 0.3;
// Line power (4-5 correlated bins, 389 Welch averages) of white noise against the median floor,
// summed over 4 independent sensors: spread 0.08 dB (1 sigma, measured over 10 seeds; 0.2 dB
// for one sensor), the median's bias < 0.01 dB at this many averages; about 6 sigma.
constexpr double kMedianFloorDb = 0.5;
// A tone 11 dB over white noise against the median floor: the noise inside the lobe and the
// floor estimate spread the ratio by 0.09 dB (1 sigma, 10 seeds); about 5 sigma.
constexpr double kToneOverFloorDb = 0.5;
// Sample sums of sin^2 over whole periods: exact but for rounding.
constexpr double kSumTol = 1e-12;
// The share of the residual uses the band-limited after RMS: the edges' start-up and the
// passband loss at ten times the edge change it by far less than 1e-3 of its 0.02.
constexpr double kBandShareTol = 1e-5;

MatrixXd Tone(Index n, double fs, double f, double amplitude, double phase = 0.3) {
  MatrixXd x(n, 1);
  for (Index k = 0; k < n; ++k) {
    x(k, 0) = amplitude * std::sin(2 * testing::kPi * f * static_cast<double>(k) / fs + phase);
  }
  return x;
}

MatrixXd White(Index n, Index cols, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, sigma);
  MatrixXd x(n, cols);
  for (Index c = 0; c < cols; ++c) {
    for (Index k = 0; k < n; ++k) x(k, c) = normal(rng);
  }
  return x;
}

AttenuationInputs Inputs(double fs, std::vector<double> tones = {}) {
  AttenuationInputs in;
  in.fs = fs;
  in.tone_hz = std::move(tones);
  return in;
}

AttenuationOptions WholeRecord() {
  AttenuationOptions o;
  o.steady_start_s = 0.0;
  return o;
}

const MatrixXd kNoU(0, 0);

// Exponential decay of the controlled power to a floor: P(t) = Pf + dP exp(-t / tau), carried
// by a 100 Hz tone (5 periods per 50 ms block); the uncontrolled power is Pf + dP.
struct Decay {
  double fs = 1000.0;
  Index n = 10000;
  double pf = 1e-4;
  double dp = 0.1;
  double tau = 0.5;
  MatrixXd before, after;
  Decay() {
    before.resize(n, 1);
    after.resize(n, 1);
    for (Index k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / fs;
      const double s = std::sqrt(2.0) * std::sin(2 * testing::kPi * 100.0 * t + 0.2);
      before(k, 0) = std::sqrt(pf + dp) * s;
      after(k, 0) = std::sqrt(pf + dp * std::exp(-t / tau)) * s;
    }
  }
  // P(t) = Pf 10^(margin/10) solved for t.
  double ClosedForm(double margin_db) const {
    return tau * std::log(dp / (pf * (std::pow(10.0, margin_db / 10.0) - 1.0)));
  }
};

TEST(AttenuationRms, KnownFactorGivesExactlyThatDb) {
  const double fs = 1000.0, g = 0.05;
  const MatrixXd before = Tone(5000, fs, 37.0, 2.0);
  const MatrixXd after = g * before;
  const AttenuationReport r = ComputeAttenuation(before, after, kNoU, Inputs(fs), WholeRecord());
  EXPECT_NEAR(r.steady.sensors[0].attenuation_db, -20.0 * std::log10(g), kExactRatioDb);
  EXPECT_NEAR(r.steady.overall.attenuation_db, -20.0 * std::log10(g), kExactRatioDb);
}

TEST(AttenuationRms, OverallIsRootOfSummedMeanSquares) {
  const double fs = 1000.0;
  MatrixXd before(4000, 2), after(4000, 2);
  before << Tone(4000, fs, 50.0, 1.0), Tone(4000, fs, 50.0, 3.0);  // mean squares 1/2, 9/2
  after << 0.1 * before.col(0), 0.5 * before.col(1);
  const AttenuationReport r = ComputeAttenuation(before, after, kNoU, Inputs(fs), WholeRecord());
  const double ms_before = 0.5 + 4.5, ms_after = 0.5 * 0.01 + 4.5 * 0.25;
  EXPECT_NEAR(r.steady.overall.before_rms, std::sqrt(ms_before), kSumTol);
  EXPECT_NEAR(r.steady.overall.after_rms, std::sqrt(ms_after), kSumTol);
  EXPECT_NEAR(r.steady.overall.attenuation_db, 10 * std::log10(ms_before / ms_after),
              kExactRatioDb);
}

// Two tones, 50 Hz on a bin and 120.5 Hz half a bin off (fs 1024 Hz, 1 Hz bins), attenuated by
// different factors: each line shows its own factor, the RMS the power-weighted mixture.
TEST(ToneReduction, OnBinAndOffBinTonesEachGiveTheirFactor) {
  const double fs = 1024.0, g1 = 0.1, g2 = 0.5;
  const Index n = 16384;
  const MatrixXd t1 = Tone(n, fs, 50.0, 1.0, 0.4), t2 = Tone(n, fs, 120.5, 2.0, 1.1);
  const MatrixXd before = t1 + t2, after = g1 * t1 + g2 * t2;
  const AttenuationReport r =
      ComputeAttenuation(before, after, kNoU, Inputs(fs, {50.0, 120.5}), WholeRecord());
  ASSERT_EQ(r.steady.psd_bin_hz, 1.0);
  ASSERT_EQ(r.steady.tones.size(), 2u);
  EXPECT_NEAR(r.steady.tones[0].overall.tone_reduction_db, -20 * std::log10(g1), kToneSeparationDb);
  EXPECT_NEAR(r.steady.tones[1].overall.tone_reduction_db, -20 * std::log10(g2), kToneSeparationDb);
  EXPECT_NEAR(r.steady.tones[1].sensors[0].tone_reduction_db, -20 * std::log10(g2),
              kToneSeparationDb);
}

TEST(ToneReduction, OffBinLineRmsIsTheToneRms) {
  const double fs = 1024.0, amplitude = 3.0;
  const MatrixXd x = Tone(16384, fs, 120.5, amplitude);  // half a bin off: worst case
  const AttenuationReport r =
      ComputeAttenuation(x, 0.5 * x, kNoU, Inputs(fs, {120.5}), WholeRecord());
  const double line = r.steady.tones[0].sensors[0].before_line_rms;
  EXPECT_NEAR(20 * std::log10(line / (amplitude / std::sqrt(2.0))), 0.0, kLobeCaptureDb);
  EXPECT_EQ(r.steady.tones[0].bins, 4);  // 118.5 .. 122.5 exclusive of the +-2.5 bin ends
}

TEST(Convergence, ExponentialDecayMatchesClosedForm) {
  const Decay d;
  const AttenuationReport r = ComputeAttenuation(d.before, d.after, kNoU, Inputs(d.fs), {});
  EXPECT_NEAR(r.convergence_time_s, d.ClosedForm(3.0), kConvergenceTolS);
  EXPECT_NEAR(r.sensor_convergence_time_s(0), d.ClosedForm(3.0), kConvergenceTolS);
}

TEST(Convergence, MarginOptionMovesTheTime) {
  const Decay d;
  AttenuationOptions o;
  o.convergence_margin_db = 1.0;
  const AttenuationReport r = ComputeAttenuation(d.before, d.after, kNoU, Inputs(d.fs), o);
  EXPECT_NEAR(r.convergence_time_s, d.ClosedForm(1.0), kConvergenceTolS);
}

TEST(Convergence, LastBlockOutsideTheBandIsNever) {
  const double fs = 1000.0;
  const MatrixXd before = Tone(5000, fs, 100.0, 1.0);
  MatrixXd after = 0.1 * before;
  after.bottomRows(50) *= 10.0;  // the last 50 ms block jumps 20 dB
  const AttenuationReport r = ComputeAttenuation(before, after, kNoU, Inputs(fs), {});
  EXPECT_TRUE(std::isnan(r.convergence_time_s));
  EXPECT_EQ(r.steady_source, "final_span");
  EXPECT_NEAR(r.steady.start_s, r.final_span_start_s, 1e-12);
  EXPECT_TRUE(r.ToJson()["convergence_time_s"].is_null());
}

TEST(NoiseFloor, WhiteResidualOverIndependentNoiseRecordIsZeroDb) {
  const double fs = 1000.0;
  const MatrixXd before = 10.0 * White(20000, 2, 1.0, 1);
  const MatrixXd after = White(20000, 2, 0.01, 2);
  const MatrixXd noise = White(20000, 2, 0.01, 3);
  const AttenuationReport r =
      ComputeAttenuation(before, after, kNoU, Inputs(fs), WholeRecord(), noise);
  EXPECT_NEAR(r.steady.sensors[0].residual_over_noise_db, 0.0, kIndependentNoiseDb);
  EXPECT_NEAR(r.steady.sensors[1].residual_over_noise_db, 0.0, kIndependentNoiseDb);
  EXPECT_NEAR(r.steady.overall.residual_over_noise_db, 0.0, kIndependentNoiseDb);
}

TEST(NoiseFloor, GivenNoiseRmsIsUsedWithoutARecord) {
  const double fs = 1000.0;
  const MatrixXd before = Tone(4000, fs, 50.0, 1.0);
  AttenuationInputs in = Inputs(fs);
  in.noise_rms = Eigen::VectorXd::Constant(1, 0.01 / std::sqrt(2.0));
  const AttenuationReport r = ComputeAttenuation(before, 0.1 * before, kNoU, in, WholeRecord());
  EXPECT_NEAR(r.steady.sensors[0].residual_over_noise_db, 20.0, kExactRatioDb);
}

TEST(NoiseFloor, MedianFloorOfWhiteNoiseHasNoLine) {
  const double fs = 1000.0;
  const MatrixXd after = White(200000, 4, 0.1, 4);
  const AttenuationReport r =
      ComputeAttenuation(10 * after, after, kNoU, Inputs(fs, {100.0, 233.3, 371.9}), WholeRecord());
  EXPECT_EQ(r.steady.floor_source, "median of after PSD");
  for (const ToneMetrics& t : r.steady.tones) {
    EXPECT_NEAR(t.overall.after_over_floor_db, 0.0, kMedianFloorDb) << t.frequency_hz << " Hz";
  }
}

// A tone over white noise: the line stands 10 log10((A^2/2 + Pn) / Pn) above the floor, Pn the
// white density 2 sigma^2 / fs over the lobe's bins.
TEST(NoiseFloor, ToneOverMedianFloorMatchesWhiteDensity) {
  const double fs = 1000.0, sigma = 0.1, f = 150.3;
  const MatrixXd noise = White(200000, 1, sigma, 5);
  const MatrixXd tone = Tone(200000, fs, f, 0.05);
  const AttenuationReport r =
      ComputeAttenuation(10 * tone + noise, tone + noise, kNoU, Inputs(fs, {f}), WholeRecord());
  const ToneMetrics& t = r.steady.tones[0];
  const double pn = 2 * sigma * sigma / fs * t.bins * r.steady.psd_bin_hz;
  const double expected = 10 * std::log10((0.05 * 0.05 / 2 + pn) / pn);
  EXPECT_NEAR(t.sensors[0].after_over_floor_db, expected, kToneOverFloorDb);
}

TEST(SteadyWindow, GivenBoundariesSelectExactlyTheirSamples) {
  const double fs = 100.0;
  MatrixXd before = MatrixXd::Constant(1000, 1, 10.0);
  MatrixXd after = MatrixXd::Constant(1000, 1, 100.0);
  after.middleRows(30, 40).setConstant(1.0);  // [0.3, 0.7) s; 0.3 * 100 rounds above 30
  AttenuationOptions o;
  o.steady_start_s = 0.3;
  o.steady_end_s = 0.7;
  const AttenuationReport r = ComputeAttenuation(before, after, kNoU, Inputs(fs), o);
  EXPECT_EQ(r.steady.samples, 40);
  EXPECT_EQ(r.steady_source, "given");
  EXPECT_DOUBLE_EQ(r.steady.overall.after_rms, 1.0);
  EXPECT_NEAR(r.steady.overall.attenuation_db, 20.0, kExactRatioDb);
}

TEST(SteadyWindow, AutomaticStartIsTheConvergenceTime) {
  const Decay d;  // converges at 3.46 s, after the minimum start 2.5 s
  const AttenuationReport r = ComputeAttenuation(d.before, d.after, kNoU, Inputs(d.fs), {});
  EXPECT_EQ(r.steady_source, "convergence");
  EXPECT_GE(r.steady.start_s, r.convergence_time_s);
  EXPECT_LT(r.steady.start_s, r.convergence_time_s + 1.0 / d.fs);
  EXPECT_DOUBLE_EQ(r.steady.end_s, 10.0);
}

TEST(SteadyWindow, AutomaticStartIsAtLeastTheMinimumFraction) {
  const double fs = 1000.0;
  const MatrixXd before = Tone(8000, fs, 100.0, 1.0);
  const AttenuationReport r = ComputeAttenuation(before, 0.1 * before, kNoU, Inputs(fs), {});
  EXPECT_EQ(r.convergence_time_s, 0.0);  // steady from the start
  EXPECT_EQ(r.steady_source, "min_fraction");
  EXPECT_DOUBLE_EQ(r.steady.start_s, 0.25 * 8.0);
  EXPECT_EQ(r.steady.samples, 6000);
}

TEST(EvaluationWindows, AreReportedByNameWithTheirOwnAttenuation) {
  const double fs = 1000.0;
  const MatrixXd before = Tone(10000, fs, 40.0, 1.0);
  MatrixXd after = 0.1 * before;
  after.middleRows(4000, 2000) = 0.5 * before.middleRows(4000, 2000);
  AttenuationOptions o = WholeRecord();
  o.windows.push_back({"ramp", 4.0, 6.0});
  const AttenuationReport r = ComputeAttenuation(before, after, kNoU, Inputs(fs), o);
  ASSERT_EQ(r.windows.size(), 1u);
  EXPECT_EQ(r.windows[0].samples, 2000);
  EXPECT_NEAR(r.windows[0].overall.attenuation_db, -20 * std::log10(0.5), kExactRatioDb);
  EXPECT_NEAR(r.ToJson()["windows"]["ramp"]["attenuation_db"].get<double>(), -20 * std::log10(0.5),
              kExactRatioDb);
}

TEST(Actuators, RmsPeakAndSaturatedFractionPerActuatorAndTheLargest) {
  const double fs = 1000.0;
  const MatrixXd y = Tone(4000, fs, 50.0, 1.0);
  MatrixXd u(4000, 2);
  u << Tone(4000, fs, 10.0, 2.0, 0.0), MatrixXd::Constant(4000, 1, -3.0);  // peak 2 at 25 ms
  AttenuationInputs in = Inputs(fs);
  in.saturated_fraction = Eigen::Vector2d(0.1, 0.3);
  const AttenuationReport r = ComputeAttenuation(y, 0.1 * y, u, in, WholeRecord());
  ASSERT_EQ(r.actuators.size(), 2u);
  EXPECT_NEAR(r.actuators[0].rms, std::sqrt(2.0), kSumTol);
  EXPECT_NEAR(r.actuators[0].peak, 2.0, kSumTol);
  EXPECT_NEAR(r.actuators[1].peak, 3.0, kSumTol);
  // The overall figures are the largest actuator's, each a per-actuator figure: RMS <= peak.
  EXPECT_EQ(r.actuator_overall.name, "largest");
  EXPECT_NEAR(r.actuator_overall.rms, 3.0, kSumTol);
  EXPECT_NEAR(r.actuator_overall.steady_rms, 3.0, kSumTol);
  EXPECT_NEAR(r.actuator_overall.peak, 3.0, kSumTol);
  EXPECT_LE(r.actuator_overall.rms, r.actuator_overall.peak);
  EXPECT_NEAR(r.actuator_overall.saturated_fraction, 0.2, kSumTol);
}

TEST(AttenuationBand, KeepsAnOffsetOutOfTheBroadbandFiguresButNotOutOfTheTones) {
  // A 50 Hz tone reduced tenfold on a 10-unit offset nobody removed: over the whole record the
  // offset is the attenuation (0.04 dB); over 5 Hz and up the tone's 20 dB, to the band edge's
  // passband error at 50 Hz (1e-16 relative for 8th order at ten times the edge).
  const double fs = 1000.0;
  const MatrixXd tone = Tone(20000, fs, 50.0, 1.0);
  const MatrixXd before = tone.array() + 10.0, after = 0.1 * tone.array() + 10.0;
  AttenuationOptions whole = WholeRecord();
  const AttenuationReport w =
      ComputeAttenuation(before, after, MatrixXd(), Inputs(fs, {50.0}), whole);
  EXPECT_LT(w.steady.overall.attenuation_db, 0.1);
  AttenuationOptions banded = WholeRecord();
  banded.band_lo_hz = 5.0;
  AttenuationInputs in = Inputs(fs, {50.0});
  in.band_source = "--band";
  in.model_error_band_ms = Eigen::VectorXd::Constant(1, 1e-4);
  in.model_error_total_ms = Eigen::VectorXd::Constant(1, 4e-4);
  const AttenuationReport r = ComputeAttenuation(before, after, MatrixXd(), in, banded);
  EXPECT_NEAR(r.steady.overall.attenuation_db, 20.0, kLobeCaptureDb);
  EXPECT_DOUBLE_EQ(r.band_lo_hz, 5.0);
  EXPECT_DOUBLE_EQ(r.band_hi_hz, fs / 2);
  // The tone figures are the whole record's either way.
  EXPECT_NEAR(r.steady.tones[0].overall.tone_reduction_db,
              w.steady.tones[0].overall.tone_reduction_db, kExactRatioDb);
  // The model error against the controlled residual in the band: 1e-4 / (0.1^2 / 2).
  ASSERT_TRUE(r.model_error.estimated);
  EXPECT_NEAR(r.model_error.share_of_residual, 1e-4 / 0.005, kBandShareTol);
  EXPECT_NEAR(r.model_error.overall_total_rms, 0.02, kSumTol);
  const nlohmann::json j = r.ToJson();
  EXPECT_EQ(j["band"]["source"], "--band");
  EXPECT_NEAR(j["model_error"]["share_of_residual"].get<double>(), 0.02, kBandShareTol);
  EXPECT_TRUE(w.ToJson()["model_error"].is_null());
}

TEST(AttenuationJson, HasTheDocumentedKeys) {
  const double fs = 1024.0;
  const MatrixXd before = Tone(16384, fs, 50.0, 1.0);
  MatrixXd b2(16384, 2), a2(16384, 2);
  b2 << before, 2 * before;
  a2 = 0.1 * b2;
  AttenuationInputs in = Inputs(fs, {50.0});
  in.sensor_names = {"z_top", "z_base"};
  in.sensor_units = {"m/s2", "m/s2"};
  in.saturated_fraction = Eigen::VectorXd::Zero(1);
  AttenuationOptions o = WholeRecord();
  o.windows.push_back({"late", 8.0, 16.0});
  const nlohmann::json j = ComputeAttenuation(b2, a2, MatrixXd::Ones(16384, 1), in, o).ToJson();
  for (const char* key : {"sample_rate_hz",
                          "n_samples",
                          "samples",
                          "duration_s",
                          "start_s",
                          "end_s",
                          "before_rms",
                          "after_rms",
                          "attenuation_db",
                          "noise_rms",
                          "residual_over_noise_db",
                          "sensors",
                          "tones",
                          "psd",
                          "steady_window",
                          "convergence_time_s",
                          "convergence",
                          "windows",
                          "actuators",
                          "actuator_rms",
                          "actuator_steady_rms",
                          "actuator_peak",
                          "saturated_fraction"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["sensors"]["z_base"].contains("attenuation_db"));
  EXPECT_TRUE(j["sensors"]["z_base"].contains("convergence_time_s"));
  EXPECT_EQ(j["sensors"]["z_base"]["unit"], "m/s2");
  EXPECT_TRUE(j["tones"][0].contains("tone_reduction_db"));
  EXPECT_TRUE(j["tones"][0]["sensors"]["z_top"].contains("tone_reduction_db"));
  EXPECT_TRUE(j["tones"][0].contains("after_over_floor_db"));
  EXPECT_TRUE(j["actuators"]["u1"].contains("actuator_peak"));
  EXPECT_TRUE(j["actuators"]["u1"].contains("saturated_fraction"));
  EXPECT_TRUE(j["windows"]["late"].contains("attenuation_db"));
  EXPECT_TRUE(j["steady_window"].contains("source"));
  EXPECT_TRUE(j["noise_rms"].is_null());  // unknown noise is null, not a number
}

TEST(AttenuationJson, ExactCancellationIsNullNotInfinity) {
  const double fs = 1000.0;
  const MatrixXd before = Tone(4000, fs, 50.0, 1.0);
  const AttenuationReport r =
      ComputeAttenuation(before, MatrixXd::Zero(4000, 1), kNoU, Inputs(fs), WholeRecord());
  EXPECT_TRUE(std::isinf(r.steady.overall.attenuation_db));
  EXPECT_TRUE(r.ToJson()["attenuation_db"].is_null());
  EXPECT_EQ(r.convergence_time_s, 0.0);  // floored at -120 dB: zero is its own final level
}

TEST(AttenuationErrors, AfterShapeIsNamed) {
  const MatrixXd before = MatrixXd::Ones(1000, 2);
  testing::ExpectErrorNaming(
      [&] { ComputeAttenuation(before, MatrixXd::Ones(1000, 1), kNoU, Inputs(100), {}); },
      ErrorKind::kInput, "after");
}

TEST(AttenuationErrors, NoiseShapeIsNamed) {
  const MatrixXd before = MatrixXd::Ones(1000, 2);
  testing::ExpectErrorNaming(
      [&] { ComputeAttenuation(before, before, kNoU, Inputs(100), {}, MatrixXd::Ones(999, 2)); },
      ErrorKind::kInput, "noise");
}

// Options `o` on a 10 s record at 100 Hz: a usage error naming `option`.
void ExpectRecordOptionNamed(const AttenuationOptions& o, const std::string& option) {
  const MatrixXd before = MatrixXd::Ones(1000, 1);
  testing::ExpectErrorNaming([&] { ComputeAttenuation(before, before, kNoU, Inputs(100), o); },
                             ErrorKind::kUsage, option);
}

TEST(AttenuationErrors, SteadyEndOutsideTheRecordIsNamed) {
  AttenuationOptions o;
  o.steady_start_s = 2.0;
  o.steady_end_s = 12.0;
  ExpectRecordOptionNamed(o, "steady_end_s");
}

TEST(AttenuationErrors, SteadyStartOutsideTheRecordIsNamed) {
  AttenuationOptions o;
  o.steady_start_s = 10.0;
  ExpectRecordOptionNamed(o, "steady_start_s");
}

TEST(AttenuationErrors, EvaluationWindowOutsideTheRecordIsNamed) {
  AttenuationOptions o;
  o.windows.push_back({"ramp", 4.0, 16.0});
  ExpectRecordOptionNamed(o, "windows.ramp.end_s");
}

TEST(AttenuationErrors, WindowTooShortForThePsdIsNamed) {
  const MatrixXd before = Tone(1000, 1000.0, 50.0, 1.0);
  AttenuationOptions o;
  o.steady_start_s = 0.95;  // 50 samples < 8 averages of 16
  testing::ExpectErrorNaming(
      [&] { ComputeAttenuation(before, before, kNoU, Inputs(1000, {50.0}), o); }, ErrorKind::kInput,
      "welch.segment_length");
}

TEST(AttenuationErrors, ToneAboveNyquistIsNamed) {
  const MatrixXd before = Tone(1000, 1000.0, 50.0, 1.0);
  testing::ExpectErrorNaming(
      [&] { ComputeAttenuation(before, before, kNoU, Inputs(1000, {600.0}), {}); },
      ErrorKind::kUsage, "tones");
}

TEST(AttenuationErrors, SensorNameCountIsNamed) {
  const MatrixXd before = Tone(1000, 1000.0, 50.0, 1.0);
  AttenuationInputs in = Inputs(1000);
  in.sensor_names = {"a", "b"};
  testing::ExpectErrorNaming([&] { ComputeAttenuation(before, before, kNoU, in, {}); },
                             ErrorKind::kInput, "sensor_names");
}

TEST(AttenuationBrief, ListsSensorsTonesConvergenceAndActuators) {
  const double fs = 1024.0;
  const MatrixXd before = Tone(16384, fs, 50.0, 1.0);
  const std::string text =
      ComputeAttenuation(before, 0.1 * before, MatrixXd::Ones(16384, 1), Inputs(fs, {50.0}), {})
          .BriefReport();
  EXPECT_THAT(text, HasSubstr("y1"));
  EXPECT_THAT(text, HasSubstr("20.00"));  // the attenuation in dB
  EXPECT_THAT(text, HasSubstr("Convergence"));
  EXPECT_THAT(text, HasSubstr("u1"));
}

TEST(PowerEnvelope, IsTheBlockMeanSquareSummedOverChannelsDroppingTheTail) {
  MatrixXd x(7, 2);
  x << 1, 0, 1, 0, 2, 2, 2, 2, 3, 1, 3, 1, 9, 9;
  const Eigen::VectorXd p = PowerEnvelope(x, 2);
  ASSERT_EQ(p.size(), 3);
  EXPECT_TRUE(testing::MatrixNear(p, Eigen::Vector3d(1.0, 8.0, 10.0), 0.0));
}

TEST(LobeBins, OnBinToneIncludesBothZeroBinsOffBinOnlyTheInterior) {
  EXPECT_EQ(LobeBins(50.0, 1.0, 2, 513), std::make_pair(Index{48}, Index{53}));
  EXPECT_EQ(LobeBins(120.5, 1.0, 2, 513), std::make_pair(Index{119}, Index{123}));
  EXPECT_EQ(LobeBins(1.0, 1.0, 2, 513), std::make_pair(Index{0}, Index{4}));  // clipped at DC
}

}  // namespace
}  // namespace vibiso
