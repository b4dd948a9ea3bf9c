// Frequency-domain identification at a few frequencies (ident/frequency_points.h): against the
// true plant's G, within the estimate's own standard error, with a disturbance tone at the same
// frequency that a plain cross-spectral estimate would have to average out.
#include "vibiso/ident/frequency_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vibiso/core/error.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/random_mimo.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {
namespace {

constexpr double kFpTestFs = 1000.0;

struct FpRecord {
  StateSpace plant;
  Eigen::MatrixXd u, y;
};

// A 2 x 3 random plant, white excitation of unit variance on every input, white output noise of
// `noise` RMS, and a tone of amplitude 5 at 60 Hz on every output (stronger than the plant's
// response to the excitation there).
FpRecord MakeFpRecord(double noise, Eigen::Index samples, std::uint64_t seed) {
  RandomMimoParams p;
  p.states = 8;
  p.inputs = 2;
  p.outputs = 3;
  p.seed = 7;
  FpRecord r;
  r.plant = DiscretizeZoh(MakeRandomMimo(p).plant, 1.0 / kFpTestFs);
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  r.u.resize(samples, 2);
  for (Eigen::Index k = 0; k < r.u.size(); ++k) r.u.data()[k] = normal(gen);
  r.y = SimulateDiscrete(r.plant, r.u);
  for (Eigen::Index k = 0; k < samples; ++k) {
    for (Eigen::Index i = 0; i < 3; ++i) {
      r.y(k, i) += noise * normal(gen) +
                   5.0 * std::cos(2 * M_PI * 60.0 * static_cast<double>(k) / kFpTestFs + i);
    }
  }
  return r;
}

TEST(FrequencyPoints, MatchesTheTruePlantWithinItsStandardError) {
  const FpRecord r = MakeFpRecord(0.05, 60000, 11);
  const std::vector<double> f = {23.0, 60.0, 121.5, 180.0};
  const FrequencyPointEstimate e = EstimateFrequencyPoints(r.y, r.u, kFpTestFs, f);
  ASSERT_EQ(e.response.size(), f.size());
  EXPECT_GT(e.blocks, 30);
  // Normalised errors |G_hat - G| / se: for a complex Gaussian error of the stated RMS, E[z^2] = 1
  // and P(z > 3.5) = e^-12.25 ~ 5e-6 per entry. The mean of z^2 over the 24 entries is within
  // [0.3, 3] unless se is misstated by more than a factor sqrt(3) (its own sampling spread over
  // 24 entries is about +-0.2): the test fails for an over- as well as an under-stated error.
  constexpr double kFpMaxNormalisedError = 3.5;
  double sum_z2 = 0.0;
  int count = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    const Eigen::MatrixXcd g = FrequencyResponse(r.plant, f[i]);
    for (Eigen::Index a = 0; a < g.rows(); ++a) {
      for (Eigen::Index b = 0; b < g.cols(); ++b) {
        const double z = std::abs(e.response[i](a, b) - g(a, b)) / e.standard_error[i](a, b);
        EXPECT_LT(z, kFpMaxNormalisedError) << f[i] << " Hz, entry " << a << "," << b;
        sum_z2 += z * z;
        ++count;
      }
    }
  }
  EXPECT_GT(sum_z2 / count, 0.3);
  EXPECT_LT(sum_z2 / count, 3.0);
}

TEST(FrequencyPoints, RecoversTheDisturbancePhasorAtItsFrequency) {
  const FpRecord r = MakeFpRecord(0.05, 60000, 12);
  const FrequencyPointEstimate e = EstimateFrequencyPoints(r.y, r.u, kFpTestFs, {60.0, 90.0});
  // The tone 5 cos(w k + i) has the phasor 5 e^{i i}; the error in D is of the order of se.
  constexpr double kFpDisturbanceTol = 0.05;
  for (Eigen::Index i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::abs(e.disturbance[0](i) - std::polar(5.0, static_cast<double>(i))), 0.0,
                kFpDisturbanceTol);
    EXPECT_NEAR(std::abs(e.disturbance[1](i)), 0.0, kFpDisturbanceTol);
  }
}

TEST(FrequencyPoints, StandardErrorFallsWithTheNoise) {
  const FpRecord quiet = MakeFpRecord(0.01, 30000, 13);
  const FpRecord loud = MakeFpRecord(0.1, 30000, 13);
  const FrequencyPointEstimate a = EstimateFrequencyPoints(quiet.y, quiet.u, kFpTestFs, {40.0});
  const FrequencyPointEstimate b = EstimateFrequencyPoints(loud.y, loud.u, kFpTestFs, {40.0});
  EXPECT_LT(a.standard_error[0].maxCoeff(), b.standard_error[0].maxCoeff());
}

TEST(FrequencyPoints, RefusesCollinearInputsAndShortRecords) {
  FpRecord r = MakeFpRecord(0.05, 20000, 14);
  r.u.col(1) = 2.0 * r.u.col(0);
  EXPECT_THROW(EstimateFrequencyPoints(r.y, r.u, kFpTestFs, {40.0}), Error);
  const FpRecord s = MakeFpRecord(0.05, 100, 15);
  try {
    EstimateFrequencyPoints(s.y, s.u, kFpTestFs, {40.0}, {64, 0.5});
    FAIL() << "expected an InputError";
  } catch (const Error& err) {
    EXPECT_EQ(err.kind(), ErrorKind::kInput);
  }
  EXPECT_THROW(EstimateFrequencyPoints(s.y, s.u, kFpTestFs, {600.0}), Error);
}

}  // namespace
}  // namespace vibiso
