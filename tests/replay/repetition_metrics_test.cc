#include "vibiso/replay/repetition_metrics.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "test_util.h"
#include "vibiso/control/batch/adjoint_rc.h"
#include "vibiso/control/batch/learning_gain.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::RandomNormal;
using Complex = std::complex<double>;

// Noise-free records: tones over whole periods (FFT bins) or the joint fit, both exact for
// steady tones, so only rounding separates the measured numbers from the closed forms.
constexpr double kExactTol = 1e-10;
// Floor of the noise-free decay fits: the phasors' rounding is ~1e-16 of the largest component,
// so a direction's points below 1e-6 carry relative errors above 1e-10 (the 0.3 direction reaches
// 1e-16 after 30 repetitions); the floor keeps the fit on exact points.
constexpr double kRoundingFloor = 1e-6;
// Noisy decay: white noise sigma = 0.003 against |c_i(0)| ~ 1, phasor spread s = 2 sigma |w_i| /
// sqrt(R) per direction (w_i the coordinates' row), floor = 4 max s. Each point's ln |c| is off
// by about s / |c|, so the points near the floor dominate: the 0.9 direction has ~25 points,
// the 0.3 direction only ~4. Measured over the 20 seeds: worst |measured - true| 0.00056 (0.9),
// 0.018 (0.6), 0.029 (0.3); the tolerances leave a margin of about 3.
constexpr double kNoisySlowTol = 0.002;
// The adjoint controller's causal form in a per-sample loop contracts by |1 - b lambda_i| only to
// first order in b (control/adjoint_rc.h; tests/control/batch/adjoint_rc_test.cc measures 0.012 at
// b = 0.3 / lambda_max per period); the fit over the periods here: worst 0.008 measured.
constexpr double kAdjointCausalTol = 0.03;
constexpr double kNoisyFastTol = 0.08;

// Adds Re(a e^{i w k}) (a: q, k absolute) to rows [start, start + rows) of y.
void AddTone(Eigen::MatrixXd* y, Eigen::Index start, Eigen::Index rows, double f, double fs,
             const Eigen::VectorXcd& a) {
  for (Eigen::Index k = start; k < start + rows; ++k) {
    const double w = 2.0 * M_PI * f * static_cast<double>(k) / fs;
    y->row(k) += (a * Complex(std::cos(w), std::sin(w))).real().transpose();
  }
}

TEST(RepetitionMetrics, ErrorRmsIsTheClosedFormOfTonesOverWholePeriods) {
  const double fs = 1000.0;
  const int R = 100;  // 5 periods of 50 Hz
  const int reps = 5;
  // 5.5 repetitions: the half repetition at the end is not used.
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(reps * R + R / 2, 2);
  Eigen::MatrixXd y0 = Eigen::MatrixXd::Zero(y.rows(), 2);
  std::vector<Eigen::Vector2d> amplitude;
  for (int r = 0; r <= reps; ++r) {
    const Eigen::Vector2d a(std::pow(0.5, r), 0.2 * r + 0.1);
    amplitude.push_back(a);
    const Eigen::Index rows = std::min<Eigen::Index>(R, y.rows() - r * R);
    AddTone(&y, r * R, rows, 50.0, fs, a.cast<Complex>() * Complex(0.0, -1.0));
    AddTone(&y0, r * R, rows, 50.0, fs, Eigen::Vector2cd(Complex(3.0, 0.0), Complex(0.0, 4.0)));
  }
  const RepetitionMetrics m = ComputeRepetitionMetrics(y, y0, fs, R, {});
  ASSERT_EQ(m.repetitions, reps);
  EXPECT_EQ(m.repetition_samples, R);
  EXPECT_EQ(m.fs, fs);
  for (int r = 0; r < reps; ++r) {
    // Mean of sin^2 over whole periods is 1/2: rms = sqrt(sum_c A_c^2 / 2).
    EXPECT_NEAR(m.error_rms(r), std::sqrt(amplitude[r].squaredNorm() / 2.0), kExactTol) << r;
    EXPECT_NEAR(m.uncontrolled_rms(r), std::sqrt(25.0 / 2.0), kExactTol) << r;
    EXPECT_DOUBLE_EQ(m.time_s(r), r * R / fs);
  }
  EXPECT_EQ(m.tone_residual.cols(), 0);
  EXPECT_EQ(m.final_tone_attenuation_db.size(), 0);
}

TEST(RepetitionMetrics, ToneResidualsAndFinalAttenuationFollowTheTones) {
  const double fs = 1000.0;
  const std::vector<double> f = {50.0, 120.0};
  std::mt19937_64 rng(3);
  for (int R : {100, 137}) {  // whole periods of both tones (FFT bins), and not (joint fit)
    const int reps = 4;
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(reps * R, 3);
    Eigen::MatrixXd y0 = Eigen::MatrixXd::Zero(reps * R, 3);
    const Eigen::VectorXcd a1 = RandomNormal(3, 1, rng).col(0).cast<Complex>() +
                                Complex(0, 1) * RandomNormal(3, 1, rng).col(0).cast<Complex>();
    const Eigen::VectorXcd a2 = RandomNormal(3, 1, rng).col(0).cast<Complex>();
    // Tone 1 falls by 10 dB per repetition (30 dB at the last), tone 2 by 4 dB (12 dB).
    for (int r = 0; r < reps; ++r) {
      AddTone(&y0, r * R, R, f[0], fs, a1);
      AddTone(&y0, r * R, R, f[1], fs, a2);
      AddTone(&y, r * R, R, f[0], fs, a1 * std::pow(10.0, -10.0 * r / 20.0));
      AddTone(&y, r * R, R, f[1], fs, a2 * std::pow(10.0, -4.0 * r / 20.0) * Complex(0, 1));
    }
    const RepetitionMetrics m = ComputeRepetitionMetrics(y, y0, fs, R, f);
    ASSERT_EQ(m.tone_residual.rows(), reps);
    ASSERT_EQ(m.tone_residual.cols(), 2);
    for (int r = 0; r < reps; ++r) {
      EXPECT_NEAR(m.tone_residual(r, 0), a1.norm() * std::pow(10.0, -10.0 * r / 20.0), kExactTol);
      EXPECT_NEAR(m.tone_residual(r, 1), a2.norm() * std::pow(10.0, -4.0 * r / 20.0), kExactTol);
      EXPECT_NEAR(m.tone_uncontrolled(r, 0), a1.norm(), kExactTol);
      EXPECT_NEAR(m.tone_uncontrolled(r, 1), a2.norm(), kExactTol);
    }
    EXPECT_NEAR(m.final_tone_attenuation_db(0), 30.0, 1e-8) << "R = " << R;
    EXPECT_NEAR(m.final_tone_attenuation_db(1), 12.0, 1e-8) << "R = " << R;
  }
}

// y = s_r x y0 over repetition r.
RepetitionMetrics ScaledRecord(const std::vector<double>& scale) {
  const int R = 20;
  std::mt19937_64 rng(5);
  const Eigen::MatrixXd y0 = RandomNormal(static_cast<Eigen::Index>(scale.size()) * R, 2, rng);
  Eigen::MatrixXd y = y0;
  for (std::size_t r = 0; r < scale.size(); ++r) y.middleRows(r * R, R) *= scale[r];
  return ComputeRepetitionMetrics(y, y0, 100.0, R, {});
}

TEST(RepetitionMetrics, RepetitionsTo20dbIsTheFirstFromWhichTheErrorStaysLow) {
  // Relative to the first repetition's uncontrolled RMS; the dip at repetition 2 does not count.
  const RepetitionMetrics dip = ScaledRecord({1.0, 0.5, 0.09, 0.2, 0.08, 0.05});
  const double ref = dip.uncontrolled_rms(0);
  // The scales act on each repetition's own y0: check the premise on the RMS itself.
  ASSERT_GT(dip.error_rms(3), 0.1 * ref);
  ASSERT_LE(dip.error_rms(4), 0.1 * ref);
  ASSERT_LE(dip.error_rms(5), 0.1 * ref);
  EXPECT_EQ(dip.repetitions_to_20db, 4);
  EXPECT_EQ(ScaledRecord({1.0, 0.5, 0.3, 0.2}).repetitions_to_20db, -1);
  EXPECT_EQ(ScaledRecord({0.01, 0.01, 0.01}).repetitions_to_20db, 0);
}

// A record whose error phasor at f is E_r = W (mu^r .* c0) over repetition r (plus `noise`).
struct DecayRecord {
  Eigen::MatrixXd y;
  DirectionPrediction prediction;
  Eigen::VectorXd true_contraction;
};

DecayRecord MakeDecay(int R, int reps, double sigma, std::mt19937_64& rng) {
  const double fs = 1000.0, f = 60.0;
  const int q = 3;
  Eigen::MatrixXcd W = RandomNormal(q, q, rng).cast<Complex>() +
                       Complex(0, 1) * RandomNormal(q, q, rng).cast<Complex>();
  for (int i = 0; i < q; ++i) W.col(i).normalize();
  const Eigen::Vector3cd mu(0.9, std::polar(0.6, 0.3), -0.3);
  const Eigen::Vector3cd c0(Complex(1.0, 0.5), Complex(-0.8, 0.2), Complex(0.3, 1.1));
  DecayRecord d;
  d.y = sigma * RandomNormal(static_cast<Eigen::Index>(reps) * R, q, rng);
  for (int r = 0; r < reps; ++r) {
    Eigen::VectorXcd c(q);
    for (int i = 0; i < q; ++i) c(i) = std::pow(mu(i), r) * c0(i);
    AddTone(&d.y, static_cast<Eigen::Index>(r) * R, R, f, fs, W * c);
  }
  d.prediction.frequency_hz = f;
  d.prediction.coordinates = W.inverse();
  d.true_contraction = mu.cwiseAbs();
  d.prediction.contraction = d.true_contraction;
  d.prediction.plant_eigenvalues = Eigen::Vector3d(1.0, 2.0, 3.0);
  return d;
}

TEST(DirectionDecay, NoiseFreeDecayIsMeasuredExactly) {
  std::mt19937_64 rng(7);
  for (int R : {50, 137}) {  // 3 whole periods of 60 Hz at 1 kHz (FFT bin), and not (joint fit)
    const int reps = 30;
    const DecayRecord d = MakeDecay(R, reps, 0.0, rng);
    const DirectionDecay decay =
        MeasureDirectionDecay(d.y, 1000.0, R, d.prediction, 1, kRoundingFloor);
    ASSERT_EQ(decay.magnitude.rows(), reps);
    EXPECT_TRUE(testing::MatrixNear(decay.measured_contraction, d.true_contraction, kExactTol))
        << "R = " << R;
    const Eigen::VectorXd mag0 = decay.magnitude.row(0).transpose();
    for (int r = 0; r < reps; ++r) {
      const Eigen::VectorXd expected = d.true_contraction.array().pow(r) * mag0.array();
      ASSERT_TRUE(testing::MatrixNear(decay.magnitude.row(r).transpose(), expected, kExactTol))
          << "R = " << R << ", repetition " << r;
    }
    // 0.9^22 < 0.1 < 0.9^21, 0.6^5 < 0.1 < 0.6^4, 0.3^2 < 0.1: 22, 5, 2 repetitions.
    const Eigen::Vector3d reps20(22, 5, 2);
    EXPECT_TRUE(testing::MatrixNear(decay.observed_repetitions_to_20db, reps20, 0.0));
    EXPECT_TRUE(testing::MatrixNear(decay.predicted_repetitions_to_20db, reps20, 0.0));
    EXPECT_TRUE(testing::MatrixNear(decay.measured_repetitions_to_20db, reps20, 0.0));
    EXPECT_TRUE(testing::MatrixNear(decay.plant_eigenvalues, d.prediction.plant_eigenvalues, 0.0));
    EXPECT_EQ(decay.frequency_hz, 60.0);
  }
}

TEST(DirectionDecay, NoisyDecayIsMeasuredWithinToleranceAboveTheFloor) {
  const int R = 50, reps = 30;
  const double sigma = 0.003;
  double worst_slow = 0.0, worst_mid = 0.0, worst_fast = 0.0, worst_unfloored = 0.0;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(100 + seed);
    const DecayRecord d = MakeDecay(R, reps, sigma, rng);
    const double spread =
        2.0 * sigma * d.prediction.coordinates.rowwise().norm().maxCoeff() / std::sqrt(R);
    const DirectionDecay decay =
        MeasureDirectionDecay(d.y, 1000.0, R, d.prediction, 1, 4.0 * spread);
    worst_slow = std::max(worst_slow, std::abs(decay.measured_contraction(0) - 0.9));
    worst_mid = std::max(worst_mid, std::abs(decay.measured_contraction(1) - 0.6));
    worst_fast = std::max(worst_fast, std::abs(decay.measured_contraction(2) - 0.3));
    EXPECT_NEAR(decay.measured_contraction(0), 0.9, kNoisySlowTol) << "seed " << seed;
    EXPECT_NEAR(decay.measured_contraction(1), 0.6, kNoisyFastTol) << "seed " << seed;
    EXPECT_NEAR(decay.measured_contraction(2), 0.3, kNoisyFastTol) << "seed " << seed;
    const DirectionDecay unfloored = MeasureDirectionDecay(d.y, 1000.0, R, d.prediction, 1, 0.0);
    worst_unfloored = std::max(worst_unfloored, unfloored.measured_contraction(2) - 0.3);
  }
  std::printf(
      "noisy decay: worst error %.3g (0.9 direction), %.3g (0.6), %.3g (0.3); without "
      "the floor the 0.3 direction reads up to %.3g too high\n",
      worst_slow, worst_mid, worst_fast, worst_unfloored);
  // Without the floor the fit runs into the noise plateau and reads far too slow a decay.
  EXPECT_GT(worst_unfloored, 0.3);
}

TEST(DirectionDecay, FewerThanThreeRepetitionsAboveTheFloorGiveNaN) {
  std::mt19937_64 rng(9);
  const DecayRecord d = MakeDecay(50, 4, 0.0, rng);
  // Direction 3 (|mu| = 0.3): |c| = 1.14, 0.34, 0.10, 0.03: with floor 0.2 only repetition 1 is
  // fitted (skip 1).
  const DirectionDecay decay = MeasureDirectionDecay(d.y, 1000.0, 50, d.prediction, 1, 0.2);
  EXPECT_TRUE(std::isnan(decay.measured_contraction(2)));
  EXPECT_TRUE(std::isnan(decay.measured_repetitions_to_20db(2)));
  EXPECT_FALSE(std::isnan(decay.measured_contraction(0)));
}

TEST(RepetitionMetrics, JsonHoldsEveryFieldWithNullForNonFinite) {
  const double fs = 1000.0;
  const int R = 100;
  Eigen::MatrixXd y0 = Eigen::MatrixXd::Zero(2 * R, 1);
  AddTone(&y0, 0, 2 * R, 50.0, fs, Eigen::VectorXcd::Constant(1, 1.0));
  const Eigen::MatrixXd y = Eigen::MatrixXd::Zero(2 * R, 1);  // fully cancelled: infinite dB
  const nlohmann::json j = ComputeRepetitionMetrics(y, y0, fs, R, {50.0}).ToJson();
  for (const char* key :
       {"fs", "repetition_samples", "repetitions", "time_s", "error_rms", "uncontrolled_rms",
        "frequencies_hz", "tone_residual", "tone_uncontrolled", "final_tone_attenuation_db",
        "repetitions_to_20db"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["repetitions"], 2);
  EXPECT_EQ(j["error_rms"].size(), 2u);
  EXPECT_EQ(j["tone_residual"].size(), 2u);     // one array per repetition
  EXPECT_EQ(j["tone_residual"][0].size(), 1u);  // one entry per tone
  EXPECT_TRUE(j["final_tone_attenuation_db"][0].is_null());
  EXPECT_EQ(j["repetitions_to_20db"], 0);

  std::mt19937_64 rng(11);
  const DecayRecord d = MakeDecay(50, 5, 0.0, rng);
  const nlohmann::json dj = MeasureDirectionDecay(d.y, 1000.0, 50, d.prediction).ToJson();
  for (const char* key :
       {"frequency_hz", "magnitude", "predicted_contraction", "measured_contraction",
        "predicted_repetitions_to_20db", "measured_repetitions_to_20db",
        "observed_repetitions_to_20db", "plant_eigenvalues"}) {
    EXPECT_TRUE(dj.contains(key)) << key;
  }
  EXPECT_EQ(dj["magnitude"].size(), 5u);
  EXPECT_EQ(dj["magnitude"][0].size(), 3u);
  EXPECT_TRUE(dj["observed_repetitions_to_20db"][0].is_null());  // 0.9^4 > 0.1
  EXPECT_NEAR(dj["measured_contraction"][0].get<double>(), 0.9, kExactTol);
}

TEST(DirectionDecay, AdjointControllerDecaysAsPredicted) {
  // A 3 x 3 FIR with one sample of delay, G_1 = 1.5 I plus decaying random coupling; a 2-cycle
  // disturbance over the period N = 24 at 1 kHz; the causal adjoint law with b = 0.3 / lambda_max.
  std::mt19937_64 rng(21);
  const int q = 3, N = 24, J = 12, periods = 25;
  const double fs = 1000.0, f = 2.0 * fs / N;
  FirModel fir;
  fir.dt = 1.0 / fs;
  fir.taps.push_back(Eigen::MatrixXd::Zero(q, q));
  for (int j = 1; j < J; ++j) {
    Eigen::MatrixXd g = 0.3 * std::pow(0.6, j - 1) * RandomNormal(q, q, rng) / std::sqrt(q);
    if (j == 1) g += 1.5 * Eigen::MatrixXd::Identity(q, q);
    fir.taps.push_back(g);
  }
  AdjointRcOptions options;
  options.period = N;
  options.gain = 0.3 * CheckProposition1(fir, 1.0).gain_bound;
  AdjointRepetitiveController c(fir, fs, options);
  const Eigen::VectorXcd a = RandomNormal(q, 1, rng).col(0).cast<Complex>() +
                             Complex(0, 1) * RandomNormal(q, 1, rng).col(0).cast<Complex>();
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(periods * N, q);
  AddTone(&d, 0, periods * N, f, fs, a);
  Eigen::MatrixXd y(periods * N, q), u(periods * N, q);
  Eigen::VectorXd x(0), ut(q);
  for (int t = 0; t < periods * N; ++t) {
    c.Command(x, ut);
    u.row(t) = ut.transpose();
    Eigen::VectorXd yt = d.row(t).transpose();
    for (int j = 0; j < J && j <= t; ++j) yt += fir.taps[j] * u.row(t - j).transpose();
    y.row(t) = yt.transpose();
    c.Observe(yt, ut);
  }
  const AdjointConvergencePrediction p = PredictAdjointConvergence(fir, options.gain, f);
  DirectionPrediction prediction;
  prediction.frequency_hz = f;
  prediction.coordinates = p.iteration.coordinates;
  prediction.contraction = p.iteration.contraction;
  prediction.plant_eigenvalues = p.plant_eigenvalues;
  const DirectionDecay decay =
      MeasureDirectionDecay(y, fs, N, prediction, 1, kRoundingFloor * a.norm());
  for (int i = 0; i < q; ++i) {
    std::printf("adjoint direction %d: lambda %.4g, predicted %.4f, measured %.4f\n", i,
                p.plant_eigenvalues(i), decay.predicted_contraction(i),
                decay.measured_contraction(i));
    EXPECT_NEAR(decay.measured_contraction(i), decay.predicted_contraction(i), kAdjointCausalTol)
        << "direction " << i;
  }
}

TEST(RepetitionMetrics, RejectsBadArgumentsNamingThem) {
  const Eigen::MatrixXd y = Eigen::MatrixXd::Ones(100, 2);
  testing::ExpectErrorNaming([&] { ComputeRepetitionMetrics(y, y, 1000.0, 0, {}); },
                             ErrorKind::kUsage, "repetition_samples");
  testing::ExpectErrorNaming([&] { ComputeRepetitionMetrics(y, y, 1000.0, 101, {}); },
                             ErrorKind::kUsage, "fewer than one whole repetition");
  testing::ExpectErrorNaming([&] { ComputeRepetitionMetrics(y, y, 0.0, 10, {}); },
                             ErrorKind::kUsage, "fs");
  testing::ExpectErrorNaming(
      [&] { ComputeRepetitionMetrics(y, Eigen::MatrixXd::Ones(100, 3), 1000.0, 10, {}); },
      ErrorKind::kInput, "y0");
  Eigen::MatrixXd bad = y;
  bad(5, 1) = std::nan("");
  testing::ExpectErrorNaming([&] { ComputeRepetitionMetrics(bad, y, 1000.0, 10, {}); },
                             ErrorKind::kInput, "non-finite");
  EXPECT_THROW(ComputeRepetitionMetrics(y, y, 1000.0, 10, {600.0}), Error);  // above fs / 2

  std::mt19937_64 rng(13);
  DecayRecord d = MakeDecay(50, 4, 0.0, rng);
  testing::ExpectErrorNaming([&] { MeasureDirectionDecay(d.y, 1000.0, 50, d.prediction, -1); },
                             ErrorKind::kUsage, "skip");
  testing::ExpectErrorNaming([&] { MeasureDirectionDecay(d.y, 1000.0, 50, d.prediction, 1, -1.0); },
                             ErrorKind::kUsage, "floor");
  DirectionPrediction wrong = d.prediction;
  wrong.coordinates = Eigen::MatrixXcd::Identity(2, 2);
  testing::ExpectErrorNaming([&] { MeasureDirectionDecay(d.y, 1000.0, 50, wrong); },
                             ErrorKind::kInput, "coordinates");
  wrong = d.prediction;
  wrong.contraction = Eigen::VectorXd::Ones(2);
  testing::ExpectErrorNaming([&] { MeasureDirectionDecay(d.y, 1000.0, 50, wrong); },
                             ErrorKind::kInput, "contraction");
  wrong = d.prediction;
  wrong.plant_eigenvalues = Eigen::VectorXd::Ones(4);
  testing::ExpectErrorNaming([&] { MeasureDirectionDecay(d.y, 1000.0, 50, wrong); },
                             ErrorKind::kInput, "plant_eigenvalues");
}

}  // namespace
}  // namespace vibiso
