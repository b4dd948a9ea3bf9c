#include "vibiso/control/plant_fir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "ident/arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/plant/simulate.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::MatrixNear;
using testing::RandomNormal;
using testing::RandomStableArx;

// Markov parameters by repeated products vs a^(j-1) b in closed form: a few roundings per tap.
constexpr double kClosedFormTol = 1e-14;
// Truncation energy: geometric sums of a few hundred terms vs the closed form, ~1e-16 relative
// per term; the continuation stops when a block adds < 1e-15 of the energy.
constexpr double kEnergyTol = 1e-12;
// ARX recursion vs powers of the canonical companion matrix: the same sums in another order,
// over 40 taps of a model with spectral radius 0.9 (entries O(10)).
constexpr double kArxCanonicalTol = 1e-10;
// FIR convolution vs the state-space recursion on a record shorter than J (the FIR is then exact).
constexpr double kSimulationTol = 1e-11;
// Tail sums of a 2000-tap response accumulated backwards vs two forward sums subtracted
// (FirFrequencyResponse): both round at ~1e-16 of the whole per tap.
constexpr double kResponseTol = 1e-10;
// Perturbation: scale by s then by 1/s, each a single rounding.
constexpr double kRoundTripTol = 1e-15;

StateSpace FirstOrder(double a, double b, double c, double d) {
  StateSpace s;
  s.A = Eigen::MatrixXd::Constant(1, 1, a);
  s.B = Eigen::MatrixXd::Constant(1, 1, b);
  s.C = Eigen::MatrixXd::Constant(1, 1, c);
  s.D = Eigen::MatrixXd::Constant(1, 1, d);
  s.dt = 1e-3;
  return s;
}

// A chain of n unit delays: y(k) = u(k - n).
StateSpace DelayChain(int n) {
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(n, n);
  s.A.bottomLeftCorner(n - 1, n - 1).setIdentity();
  s.B = Eigen::MatrixXd::Zero(n, 1);
  s.B(0, 0) = 1.0;
  s.C = Eigen::MatrixXd::Zero(1, n);
  s.C(0, n - 1) = 1.0;
  s.D = Eigen::MatrixXd::Zero(1, 1);
  s.dt = 1e-3;
  return s;
}

TEST(FirFromStateSpace, FirstOrderTapsAreDThenPowersOfA) {
  const double a = 0.7, b = 2.0, c = -1.5, d = 0.25;
  const FirModel fir = FirFromStateSpace(FirstOrder(a, b, c, d), 12);
  ASSERT_EQ(fir.length(), 12);
  EXPECT_EQ(fir.dt, 1e-3);
  EXPECT_NEAR(fir.taps[0](0, 0), d, kClosedFormTol);
  for (int j = 1; j < 12; ++j) {
    EXPECT_NEAR(fir.taps[j](0, 0), c * std::pow(a, j - 1) * b, kClosedFormTol) << "tap " << j;
  }
}

TEST(FirFromStateSpace, TruncationErrorIsTheGeometricTailEnergy) {
  const double a = 0.8, b = 1.0, c = 1.0, d = 0.5;
  const int taps = 10;
  const FirModel fir = FirFromStateSpace(FirstOrder(a, b, c, d), taps);
  // sum_{n>=J} (c b a^(n-1))^2 = c^2 b^2 a^(2(J-1)) / (1 - a^2); total adds d^2 + c^2 b^2 /
  // (1-a^2).
  const double tail = c * c * b * b * std::pow(a, 2 * (taps - 1)) / (1 - a * a);
  const double total = d * d + c * c * b * b / (1 - a * a);
  EXPECT_NEAR(fir.truncation_error(0, 0), tail / total, kEnergyTol);
}

TEST(FirFromStateSpace, MatchesStateSpaceSimulationWithinTheTaps) {
  std::mt19937_64 rng(7);
  StateSpace s;
  s.A = RandomNormal(4, 4, rng);
  s.A *= 0.9 / s.A.eigenvalues().cwiseAbs().maxCoeff();
  s.B = RandomNormal(4, 2, rng);
  s.C = RandomNormal(3, 4, rng);
  s.D = RandomNormal(3, 2, rng);
  s.dt = 5e-4;
  const int taps = 30;
  const FirModel fir = FirFromStateSpace(s, taps);
  const Eigen::MatrixXd u = RandomNormal(taps, 2, rng);  // N <= J: the FIR holds all of it
  EXPECT_TRUE(MatrixNear(SimulateFir(fir, u), SimulateDiscrete(s, u), kSimulationTol));
}

TEST(FirFromStateSpace, DelayBeyondTheTapsIsAllTruncated) {
  const FirModel fir = FirFromStateSpace(DelayChain(5), 4);
  for (const auto& g : fir.taps) EXPECT_EQ(g(0, 0), 0.0);
  EXPECT_EQ(fir.truncation_error(0, 0), 1.0);
}

TEST(FirFromStateSpace, DoesNotStopBeforeALongDelayArrives) {
  // Output zero for the first 40 samples: only the state shows that more is coming.
  const FirModel fir = FirFromStateSpace(DelayChain(40), 4);
  EXPECT_EQ(fir.truncation_error(0, 0), 1.0);
}

TEST(FirFromStateSpace, PairWithoutResponseHasZeroError) {
  StateSpace s = FirstOrder(0.5, 1.0, 1.0, 0.0);
  s.B = Eigen::MatrixXd::Zero(1, 1);
  const FirModel fir = FirFromStateSpace(s, 3);
  EXPECT_EQ(fir.truncation_error(0, 0), 0.0);
}

TEST(FirFromStateSpace, RejectsContinuousModelAndTooFewTaps) {
  StateSpace s = FirstOrder(0.5, 1.0, 1.0, 0.0);
  ExpectErrorNaming([&] { FirFromStateSpace(s, 0); }, ErrorKind::kUsage, "taps must be >= 1");
  s.dt = 0.0;
  ExpectErrorNaming([&] { FirFromStateSpace(s, 4); }, ErrorKind::kUsage, "continuous");
}

TEST(FirFromStateSpace, RejectsInvalidModel) {
  StateSpace s = FirstOrder(0.5, 1.0, 1.0, 0.0);
  s.C = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_EQ(testing::CaughtFrom([&] { FirFromStateSpace(s, 4); }).kind(), ErrorKind::kInput);
}

TEST(FirFromArx, FirstOrderTapsAreZeroThenPowersOfAlpha) {
  ArxModel arx;
  const double a = -0.6, b = 3.0;
  arx.alpha = {Eigen::MatrixXd::Constant(1, 1, a)};
  arx.beta = {Eigen::MatrixXd::Constant(1, 1, b)};
  arx.dt = 2e-3;
  const FirModel fir = FirFromArx(arx, 10);
  EXPECT_EQ(fir.dt, 2e-3);
  EXPECT_EQ(fir.taps[0](0, 0), 0.0);
  for (int j = 1; j < 10; ++j) {
    EXPECT_NEAR(fir.taps[j](0, 0), std::pow(a, j - 1) * b, kClosedFormTol) << "tap " << j;
  }
  // Tail energy b^2 a^(2(J-1)) / (1 - a^2) over the total b^2 / (1 - a^2).
  EXPECT_NEAR(fir.truncation_error(0, 0), std::pow(a, 2 * 9), kEnergyTol);
}

TEST(FirFromArx, EqualsTheCanonicalStateSpaceFir) {
  std::mt19937_64 rng(11);
  const ArxModel arx = RandomStableArx(3, 2, 3, 0.9, rng);
  const FirModel from_arx = FirFromArx(arx, 40);
  const FirModel from_ss = FirFromStateSpace(ArxCanonical(arx), 40);
  ASSERT_EQ(from_arx.length(), from_ss.length());
  for (int j = 0; j < 40; ++j) {
    EXPECT_TRUE(MatrixNear(from_arx.taps[j], from_ss.taps[j], kArxCanonicalTol)) << "tap " << j;
  }
  EXPECT_TRUE(MatrixNear(from_arx.truncation_error, from_ss.truncation_error, kArxCanonicalTol));
}

TEST(FirFromArx, ShortTapsStillSeeTheLateInputTerms) {
  // J = 1 < p = 3: the continuation must not stop before beta_3 has entered.
  ArxModel arx;
  arx.alpha.assign(3, Eigen::MatrixXd::Zero(1, 1));
  arx.beta = {Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1),
              Eigen::MatrixXd::Constant(1, 1, 1.0)};
  const FirModel fir = FirFromArx(arx, 1);
  EXPECT_EQ(fir.truncation_error(0, 0), 1.0);
}

TEST(FirFromArx, RejectsArModelAndEmptyModel) {
  ArxModel ar;
  ar.alpha = {Eigen::MatrixXd::Constant(1, 1, 0.5)};
  ar.beta = {Eigen::MatrixXd::Zero(1, 0)};
  ExpectErrorNaming([&] { FirFromArx(ar, 4); }, ErrorKind::kInput, "no inputs");
  EXPECT_THROW(FirFromArx(ArxModel{}, 4), Error);
  std::mt19937_64 rng(1);
  EXPECT_THROW(FirFromArx(RandomStableArx(2, 1, 1, 0.5, rng), 0), Error);
}

FirModel RandomFir(int taps, Eigen::Index q, Eigen::Index m, std::mt19937_64& rng) {
  FirModel fir;
  fir.dt = 1e-3;
  for (int j = 0; j < taps; ++j) fir.taps.push_back(RandomNormal(q, m, rng));
  fir.truncation_error = Eigen::MatrixXd::Constant(q, m, 0.01);
  return fir;
}

// Two first-order pairs side by side (q = 1, m = 2): y = g_1 * u_1 + g_2 * u_2 with
// g_i(0) = 0, g_i(n) = c_i a_i^(n-1).
StateSpace TwoPoles(double a1, double c1, double a2, double c2) {
  StateSpace s;
  s.A = Eigen::Vector2d(a1, a2).asDiagonal();
  s.B = Eigen::MatrixXd::Identity(2, 2);
  s.C = Eigen::RowVector2d(c1, c2);
  s.D = Eigen::MatrixXd::Zero(1, 2);
  s.dt = 1e-3;
  return s;
}

TEST(CoverOfFirstTaps, LostFractionIsTheEnergyWeightedGeometricTail) {
  // E_i(n >= J) = c_i^2 a_i^(2(J-1)) / (1 - a_i^2), E_i = c_i^2 / (1 - a_i^2).
  const double a1 = 0.95, c1 = 1.0, a2 = 0.5, c2 = 3.0;
  const int taps = 20;
  const FirModel long_fir = FirFromStateSpace(TwoPoles(a1, c1, a2, c2), 16 * taps);
  const FirEnergyCover cover = CoverOfFirstTaps(long_fir, taps, 0.99);
  const double e1 = c1 * c1 / (1 - a1 * a1), e2 = c2 * c2 / (1 - a2 * a2);
  const double t1 = e1 * std::pow(a1, 2 * (taps - 1)), t2 = e2 * std::pow(a2, 2 * (taps - 1));
  EXPECT_NEAR(cover.lost_fraction, (t1 + t2) / (e1 + e2), kEnergyTol);
  // The slow pole's pair loses the most of its own energy, whatever its share of the total.
  EXPECT_NEAR(cover.worst_pair_lost, std::pow(a1, 2 * (taps - 1)), kEnergyTol);
  EXPECT_EQ(cover.worst_output, 0);
  EXPECT_EQ(cover.worst_input, 0);
}

TEST(CoverOfFirstTaps, TapsHoldingIsTheSmallestJThatKeepsTheFraction) {
  // One pole: the first J taps hold 1 - a^(2(J-1)) of the energy.
  const double a = 0.9;
  const FirModel long_fir = FirFromStateSpace(FirstOrder(a, 1.0, 1.0, 0.0), 400);
  for (double keep : {0.5, 0.9, 0.99, 0.999}) {
    const int expected = 1 + static_cast<int>(std::ceil(std::log(1 - keep) / (2 * std::log(a))));
    const FirEnergyCover cover = CoverOfFirstTaps(long_fir, 5, keep);
    EXPECT_EQ(cover.taps_holding, expected) << "keep " << keep;
    EXPECT_GE(1 - std::pow(a, 2 * (cover.taps_holding - 1)), keep);
    EXPECT_LT(1 - std::pow(a, 2 * (cover.taps_holding - 2)), keep);
  }
  // 400 taps of a pole at 0.999 hold 1 - 0.999^798 = 55 %: not 99 %.
  const FirModel slow = FirFromStateSpace(FirstOrder(0.999, 1.0, 1.0, 0.0), 400);
  EXPECT_EQ(CoverOfFirstTaps(slow, 5, 0.99).taps_holding, 0);
}

TEST(CoverOfFirstTaps, GrowingResponseLosesEverything) {
  // The estimate continues to 16 x 64 taps, where the response has grown 1.01^1023 = 2.6e4
  // times: all but ~1e-9 of that energy lies beyond tap 8.
  const FirModel fir = FirFromStateSpace(FirstOrder(1.01, 1.0, 1.0, 0.0), 64);
  const FirEnergyCover cover = CoverOfFirstTaps(fir, 8, 0.99);
  EXPECT_GT(cover.lost_fraction, 1.0 - 1e-6);
  EXPECT_EQ(cover.taps_holding, 0);
}

TEST(CoverOfFirstTaps, PlantWithoutResponseLosesNothingAndRejectsBadArguments) {
  const FirModel none = FirFromStateSpace(FirstOrder(0.5, 0.0, 1.0, 0.0), 8);
  EXPECT_EQ(CoverOfFirstTaps(none, 4, 0.99).lost_fraction, 0.0);
  ExpectErrorNaming([&] { CoverOfFirstTaps(none, 9, 0.99); }, ErrorKind::kUsage, "long FIR");
  ExpectErrorNaming([&] { CoverOfFirstTaps(none, 0, 0.99); }, ErrorKind::kUsage, "1 <= J");
  ExpectErrorNaming([&] { CoverOfFirstTaps(none, 4, 0.0); }, ErrorKind::kUsage, "keep");
}

TEST(ResponseCoverOfFirstTaps, FirstOrderErrorIsAToTheJMinusOneAtEveryFrequency) {
  // g(n) = a^(n-1), n >= 1: sum_{n>=J} g(n) z^n = a^(J-1) z^J / (1 - a z) and the whole sum is
  // z / (1 - a z), so |tail / whole| = a^(J-1) whatever the frequency; J' = 1 + ceil(ln tol /
  // ln a) is where it stays below the tolerance.
  const double a = 0.9, tol = 0.02;
  const int taps = 10;
  const FirModel long_fir = FirFromStateSpace(FirstOrder(a, 1.0, 1.0, 0.0), 400);
  const FirResponseCover cover = ResponseCoverOfFirstTaps(long_fir, taps, {5.0, 120.0, 400.0}, tol);
  EXPECT_NEAR(cover.worst_error, std::pow(a, taps - 1), kEnergyTol);
  EXPECT_EQ(cover.taps_within, 1 + static_cast<int>(std::ceil(std::log(tol) / std::log(a))));
}

TEST(ResponseCoverOfFirstTaps, WorstFrequencyAgreesWithTheFirFrequencyResponse) {
  // A random lightly damped 3 x 2 ARX: the error at each frequency recomputed from
  // FirFrequencyResponse of the long FIR and of its first J taps.
  std::mt19937_64 rng(11);
  const ArxModel arx = RandomStableArx(3, 3, 2, 0.97, rng);
  const FirModel long_fir = FirFromArx(arx, 2000);
  const int taps = 30;
  FirModel head = long_fir;
  head.taps.resize(taps);
  const std::vector<double> freqs = {3.0, 40.0, 95.0, 210.0, 333.0};
  double worst = 0.0, worst_f = 0.0;
  for (double f : freqs) {
    const Eigen::MatrixXcd h = FirFrequencyResponse(long_fir, f);
    const double err = (h - FirFrequencyResponse(head, f)).norm() / h.norm();
    if (err > worst) std::tie(worst, worst_f) = std::make_tuple(err, f);
  }
  const FirResponseCover cover = ResponseCoverOfFirstTaps(long_fir, taps, freqs, 0.01);
  EXPECT_NEAR(cover.worst_error, worst, kResponseTol);
  EXPECT_EQ(cover.worst_frequency_hz, worst_f);
  // From J' on, every frequency is within the tolerance; just before it, one is not.
  ASSERT_GT(cover.taps_within, 1);
  head = long_fir;
  head.taps.resize(cover.taps_within - 1);
  double before = 0.0;
  for (double f : freqs) {
    const Eigen::MatrixXcd h = FirFrequencyResponse(long_fir, f);
    before = std::max(before, (h - FirFrequencyResponse(head, f)).norm() / h.norm());
  }
  EXPECT_GT(before, 0.01);
  for (int j : {cover.taps_within, cover.taps_within + 7}) {
    head = long_fir;
    head.taps.resize(j);
    for (double f : freqs) {
      const Eigen::MatrixXcd h = FirFrequencyResponse(long_fir, f);
      EXPECT_LE((h - FirFrequencyResponse(head, f)).norm(), 0.01 * h.norm()) << j << " " << f;
    }
  }
}

TEST(PerturbFir, ScalesAndDelaysTheTaps) {
  std::mt19937_64 rng(3);
  const FirModel original = RandomFir(8, 2, 3, rng);
  FirModel fir = original;
  PerturbFir(&fir, -2.0, 3);
  ASSERT_EQ(fir.length(), 8);
  for (int j = 0; j < 3; ++j) EXPECT_TRUE(fir.taps[j].isZero(0.0)) << "tap " << j;
  for (int j = 3; j < 8; ++j) {
    EXPECT_TRUE(MatrixNear(fir.taps[j], -2.0 * original.taps[j - 3], 0.0)) << "tap " << j;
  }
  EXPECT_TRUE(MatrixNear(fir.truncation_error, original.truncation_error, 0.0));
}

TEST(PerturbFir, NegativeDelayAdvancesTheTaps) {
  std::mt19937_64 rng(4);
  const FirModel original = RandomFir(6, 1, 2, rng);
  FirModel fir = original;
  PerturbFir(&fir, 1.0, -2);
  for (int j = 0; j < 4; ++j) EXPECT_TRUE(MatrixNear(fir.taps[j], original.taps[j + 2], 0.0));
  for (int j = 4; j < 6; ++j) EXPECT_TRUE(fir.taps[j].isZero(0.0));
}

TEST(PerturbFir, InverseRestoresAModelWithZeroTail) {
  std::mt19937_64 rng(5);
  FirModel original = RandomFir(10, 3, 2, rng);
  for (int j = 7; j < 10; ++j) original.taps[j].setZero();
  FirModel fir = original;
  PerturbFir(&fir, 3.0, 3);
  PerturbFir(&fir, 1.0 / 3.0, -3);
  for (int j = 0; j < 10; ++j) {
    EXPECT_TRUE(MatrixNear(fir.taps[j], original.taps[j], kRoundTripTol)) << "tap " << j;
  }
}

TEST(PerturbFir, RejectsDelayAsLongAsTheModel) {
  std::mt19937_64 rng(6);
  FirModel fir = RandomFir(4, 1, 1, rng);
  ExpectErrorNaming([&] { PerturbFir(&fir, 1.0, -4); }, ErrorKind::kUsage, "delay");
  EXPECT_THROW(PerturbFir(nullptr, 1.0, 0), Error);
  EXPECT_THROW(PerturbFir(&fir, std::nan(""), 0), Error);
}

}  // namespace
}  // namespace vibiso
