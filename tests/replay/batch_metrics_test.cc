// The batch methods' metrics of a replay (replay/batch_metrics.h): nothing for a controller
// without repetitions, and the decay fit along a predicted direction stopped at the noise floor
// so that a known noise does not flatten the measured contraction.
#include "vibiso/replay/batch_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace vibiso {
namespace {

constexpr double kFs = 100.0;
constexpr int kR = 100;      // one repetition = 1 s = 5 whole periods of the 5 Hz tone
constexpr double kF = 5.0;   // Hz
constexpr double kMu = 0.5;  // contraction per repetition
constexpr int kReps = 20;
constexpr double kNoise = 1e-3;  // amplitude of the noise tone (quadrature to the error)
// Above the floor (3 x 1e-3) the error is >= 3x the noise: ln |c| off by <= 1/18 at the last
// point of the fit, so the fitted factor is within a few percent of 0.5.
constexpr double kFittedTol = 0.03;

struct Record {
  Eigen::MatrixXd y, y0, noise;
  std::vector<DirectionPrediction> predictions;
};

// One sensor: error tone mu^r cos(2 pi f t) over repetition r (r = 0 uncontrolled) plus a noise
// tone kNoise sin(2 pi f t) in every repetition.
Record Decaying() {
  Record d;
  const int n = kR * kReps;
  d.y.resize(n, 1);
  d.y0.resize(n, 1);
  d.noise.resize(n, 1);
  for (int k = 0; k < n; ++k) {
    const double t = k / kFs;
    d.noise(k, 0) = kNoise * std::sin(2 * testing::kPi * kF * t);
    d.y0(k, 0) = std::cos(2 * testing::kPi * kF * t) + d.noise(k, 0);
    d.y(k, 0) = std::pow(kMu, k / kR) * std::cos(2 * testing::kPi * kF * t) + d.noise(k, 0);
  }
  DirectionPrediction p;
  p.frequency_hz = kF;
  p.coordinates = Eigen::MatrixXcd::Identity(1, 1);
  p.contraction = Eigen::VectorXd::Constant(1, kMu);
  d.predictions = {p};
  return d;
}

TEST(ComputeBatchMetrics, GivesNothingWithoutWholeRepetitions) {
  const Record d = Decaying();
  const BatchMetrics none = ComputeBatchMetrics(d.y, d.y0, d.noise, kFs, 0, d.predictions);
  EXPECT_FALSE(none.repetitions.has_value());
  EXPECT_TRUE(none.directions.empty());
  const BatchMetrics too_short = ComputeBatchMetrics(d.y.topRows(50), d.y0.topRows(50),
                                                     d.noise.topRows(50), kFs, kR, d.predictions);
  EXPECT_FALSE(too_short.repetitions.has_value());
  EXPECT_TRUE(too_short.directions.empty());
}

TEST(ComputeBatchMetrics, ReportsEveryRepetitionAndThePredictedTone) {
  const Record d = Decaying();
  const BatchMetrics b = ComputeBatchMetrics(d.y, d.y0, d.noise, kFs, kR, d.predictions);
  ASSERT_TRUE(b.repetitions.has_value());
  EXPECT_EQ(b.repetitions->repetitions, kReps);
  EXPECT_EQ(b.repetitions->frequencies_hz, std::vector<double>{kF});
  ASSERT_EQ(b.directions.size(), 1u);
  EXPECT_EQ(b.directions[0].frequency_hz, kF);
  EXPECT_EQ(b.directions[0].magnitude.rows(), kReps);
}

TEST(ComputeBatchMetrics, StopsTheDecayFitAtTheNoiseFloor) {
  const Record d = Decaying();
  const double with_noise = ComputeBatchMetrics(d.y, d.y0, d.noise, kFs, kR, d.predictions)
                                .directions[0]
                                .measured_contraction(0);
  EXPECT_NEAR(with_noise, kMu, kFittedTol);
  // Without the noise the fit runs through the repetitions where the error is the noise's
  // 1e-3, and the measured factor flattens towards 1.
  const double without = ComputeBatchMetrics(d.y, d.y0, Eigen::MatrixXd(), kFs, kR, d.predictions)
                             .directions[0]
                             .measured_contraction(0);
  EXPECT_GT(without, kMu + 0.1);
}

}  // namespace
}  // namespace vibiso
