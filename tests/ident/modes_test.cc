#include "vibiso/ident/modes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "arx_test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/arx.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/ident/disturbance_free.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
// Roots of a degree-10 polynomial with well separated roots (closest pair ~0.05 apart on the unit
// disc): the QR eigenvalue error is ~eps / separation^k, observed < 1e-12; 1e-9 gives margin.
constexpr double kFrequencyRelTol = 1e-9;
constexpr double kDampingTol = 1e-9;
// Closed-form residues and the ln(z) mapping: a few operations, rounding only.
constexpr double kResidueTol = 1e-12;

constexpr double kFs = 2000.0;

struct Pole {
  double f_hz, zeta;
};

// z = exp(s / fs) for s = -zeta wn +- i wn sqrt(1 - zeta^2): |s| = wn exactly.
std::vector<cd> PairFor(Pole p) {
  const double wn = 2 * testing::kPi * p.f_hz;
  const cd s(-p.zeta * wn, wn * std::sqrt(1 - p.zeta * p.zeta));
  return {std::exp(s / kFs), std::exp(std::conj(s) / kFs)};
}

// Monic polynomial prod (z - z_i) -> ARX alpha (scalar): y(k) = -a_1 y(k-1) - ... - a_p y(k-p).
std::vector<double> AlphaFromPoles(const std::vector<cd>& poles) {
  std::vector<cd> c{1.0};
  for (cd z : poles) {
    std::vector<cd> next(c.size() + 1, 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= z * c[i];
    }
    c = next;
  }
  std::vector<double> alpha;
  for (size_t i = 1; i < c.size(); ++i) alpha.push_back(-c[i].real());
  return alpha;
}

const std::vector<Pole> kPlant = {{50.0, 0.02}, {123.0, 0.1}, {310.0, 0.05}, {520.0, 0.03}};
const std::vector<Pole> kTones = {{60.0, 0.0}, {180.0, 0.0}};

// Two-output diagonal ARX: output 1 carries the plant poles 1-2 and tone 1, output 2 the rest.
ArxModel KnownPoleModel(std::mt19937_64& rng) {
  std::vector<cd> p1, p2;
  for (auto z : PairFor(kPlant[0])) p1.push_back(z);
  for (auto z : PairFor(kPlant[1])) p1.push_back(z);
  for (auto z : PairFor(kTones[0])) p1.push_back(z);
  for (auto z : PairFor(kPlant[2])) p2.push_back(z);
  for (auto z : PairFor(kPlant[3])) p2.push_back(z);
  for (auto z : PairFor(kTones[1])) p2.push_back(z);
  const std::vector<double> a1 = AlphaFromPoles(p1), a2 = AlphaFromPoles(p2);
  ArxModel model;
  model.dt = 1.0 / kFs;
  for (size_t i = 0; i < a1.size(); ++i) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2, 2);
    a(0, 0) = a1[i];
    a(1, 1) = a2[i];
    model.alpha.push_back(a);
    model.beta.push_back(testing::RandomNormal(2, 2, rng));
  }
  return model;
}

TEST(DecomposeModes, RecoversKnownFrequenciesAndDamping) {
  std::mt19937_64 rng(31);
  const ModalDecomposition md = DecomposeModes(ArxCanonical(KnownPoleModel(rng)), ModesOptions{});
  ASSERT_EQ(md.modes.size(), 12u);
  std::vector<Pole> all = kPlant;
  all.insert(all.end(), kTones.begin(), kTones.end());
  std::sort(all.begin(), all.end(), [](Pole a, Pole b) { return a.f_hz < b.f_hz; });
  for (size_t j = 0; j < all.size(); ++j) {
    for (size_t k : {2 * j, 2 * j + 1}) {
      const Mode& m = md.modes[k];
      EXPECT_NEAR(m.frequency_hz, all[j].f_hz, kFrequencyRelTol * all[j].f_hz) << k;
      EXPECT_NEAR(m.damping_ratio, all[j].zeta, kDampingTol) << k;
      EXPECT_EQ(m.pair, static_cast<int>(k % 2 == 0 ? k + 1 : k - 1));
      EXPECT_EQ(m.z, std::conj(md.modes[m.pair].z));
    }
  }
}

TEST(DecomposeModes, DefaultThresholdFlagsOnlyTheTones) {
  std::mt19937_64 rng(32);
  const ModalDecomposition md = DecomposeModes(ArxCanonical(KnownPoleModel(rng)), ModesOptions{});
  EXPECT_EQ(md.threshold_used, 0.01);
  for (const Mode& m : md.modes) {
    const bool tone =
        std::abs(m.frequency_hz - 60.0) < 1e-6 || std::abs(m.frequency_hz - 180.0) < 1e-6;
    EXPECT_EQ(m.disturbance, tone) << m.frequency_hz;
  }
}

TEST(DecomposeModes, GapRuleSeparatesTonesFromPlantModes) {
  std::mt19937_64 rng(33);
  ModesOptions opt;
  opt.automatic_threshold = true;
  opt.damping_threshold = 0.5;  // would flag everything: the gap rule must override it
  const ModalDecomposition md = DecomposeModes(ArxCanonical(KnownPoleModel(rng)), opt);
  ASSERT_TRUE(std::isfinite(md.suggested_threshold));
  EXPECT_LT(md.suggested_threshold, 0.02);  // below the least damped plant mode
  EXPECT_EQ(md.threshold_used, md.suggested_threshold);
  int flagged = 0;
  for (const Mode& m : md.modes) flagged += m.disturbance;
  EXPECT_EQ(flagged, 4);
}

TEST(SuggestDampingThreshold, PicksGeometricMidpointOfLargestGap) {
  // log10: -5, -4.8, -1.7, -1.5, -1  -> largest gap (-4.8, -1.7), midpoint -3.25.
  const double t =
      SuggestDampingThreshold({1e-5, std::pow(10, -4.8), 0.02, std::pow(10, -1.5), 0.1}, 1.0);
  EXPECT_NEAR(std::log10(t), -3.25, 1e-12 + std::log10(0.02) + 1.7 + 1e-3);
}

TEST(SuggestDampingThreshold, NoGapGivesNaN) {
  EXPECT_TRUE(std::isnan(SuggestDampingThreshold({0.02, 0.03, 0.05, 0.1}, 1.0)));
  EXPECT_TRUE(std::isnan(SuggestDampingThreshold({0.02}, 1.0)));
}

TEST(ModeFromEigenvalue, RealNegativePoleIsAtNyquistWithClosedFormDamping) {
  const Mode m = ModeFromEigenvalue(cd(-0.5, -0.0), kFs);
  const double l = std::log(0.5);
  EXPECT_NEAR(m.frequency_hz, std::hypot(l, testing::kPi) * kFs / (2 * testing::kPi),
              kResidueTol * kFs);
  EXPECT_GE(m.frequency_hz, kFs / 2);
  EXPECT_NEAR(m.damping_ratio, -l / std::hypot(l, testing::kPi), kResidueTol);
}

TEST(ModeFromEigenvalue, SpecialPoints) {
  const Mode one = ModeFromEigenvalue(cd(1.0, 0.0), kFs);
  EXPECT_EQ(one.frequency_hz, 0.0);
  EXPECT_EQ(one.damping_ratio, 0.0);
  const Mode zero = ModeFromEigenvalue(cd(0.0, 0.0), kFs);
  EXPECT_TRUE(std::isinf(zero.frequency_hz));
  EXPECT_EQ(zero.damping_ratio, 1.0);
  const Mode real = ModeFromEigenvalue(cd(0.9, 0.0), kFs);
  EXPECT_NEAR(real.damping_ratio, 1.0, kResidueTol);
  EXPECT_NEAR(real.frequency_hz, -std::log(0.9) * kFs / (2 * testing::kPi), kResidueTol * kFs);
  const Mode unstable = ModeFromEigenvalue(std::polar(1.01, 0.3), kFs);
  EXPECT_LT(unstable.damping_ratio, 0.0);
}

// H(z) = (b1 z + b2) / ((z - z1)(z - z2)): residue at z1 is (b1 z1 + b2) / (z1 - z2).
TEST(DecomposeModes, MagnitudeIsTheResidueNorm) {
  const std::vector<cd> poles = PairFor({200.0, 0.05});
  const std::vector<double> a = AlphaFromPoles(poles);
  ArxModel model;
  model.dt = 1.0 / kFs;
  const double b1 = 0.7, b2 = -0.3;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, a[0]), Eigen::MatrixXd::Constant(1, 1, a[1])};
  model.beta = {Eigen::MatrixXd::Constant(1, 1, b1), Eigen::MatrixXd::Constant(1, 1, b2)};
  const ModalDecomposition md = DecomposeModes(ArxCanonical(model), ModesOptions{});
  ASSERT_EQ(md.modes.size(), 2u);
  const double expected = std::abs((b1 * poles[0] + b2) / (poles[0] - poles[1]));
  EXPECT_NEAR(md.modes[0].magnitude, expected, kResidueTol * 1e3 * expected);
  EXPECT_NEAR(md.modes[1].magnitude, expected, kResidueTol * 1e3 * expected);
}

TEST(DecomposeModes, ContinuousModelIsAUsageError) {
  StateSpace ss;
  ss.A = Eigen::MatrixXd::Identity(1, 1);
  ss.B = ss.C = ss.A;
  ss.D = Eigen::MatrixXd::Zero(1, 1);
  try {
    DecomposeModes(ss, ModesOptions{});
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

TEST(DecomposeModes, IdentifiedModelFindsTonesInDisturbedData) {
  // End to end through FitArx: a 2-mode plant with an additive 60 Hz output tone. The ARX of
  // order (n + 2 f + 1) / q = 4 + 2 + 1 -> 7 (q = 1) captures the tone as an undamped pair.
  std::mt19937_64 rng(34);
  std::vector<cd> poles;
  for (auto z : PairFor(kPlant[0])) poles.push_back(z);
  for (auto z : PairFor(kPlant[1])) poles.push_back(z);
  const std::vector<double> a = AlphaFromPoles(poles);
  ArxModel plant;
  plant.dt = 1.0 / kFs;
  for (double ai : a) {
    plant.alpha.push_back(Eigen::MatrixXd::Constant(1, 1, ai));
    plant.beta.push_back(testing::RandomNormal(1, 1, rng));
  }
  const Eigen::MatrixXd u = testing::RandomNormal(4000, 1, rng);
  Eigen::MatrixXd y = SimulateArx(plant, u);
  for (Eigen::Index k = 0; k < y.rows(); ++k)
    y(k, 0) += 2.0 * std::sin(2 * testing::kPi * 60.0 * k / kFs + 0.4);
  ArxOptions opt;
  opt.plant_order_bound = 4;
  opt.disturbance_frequency_bound = 1;
  opt.order = 6;  // exact: plant order 4 plus one tone pair; eq. (10)'s +1 would over-parameterise
  // 40 samples per period of the 50 Hz mode make the lagged outputs nearly collinear
  // (cond(Phi) ~1e8): beyond what the normal equations can take, within QR's reach.
  opt.solver = ArxSolver::kAuto;
  const ArxFit fit = FitArx(y, u, 1.0 / kFs, opt);
  ASSERT_GT(fit.condition, 1e6);
  ModesOptions mo;
  mo.automatic_threshold = true;
  const ModalDecomposition md = DecomposeModes(ArxCanonical(fit.model), mo);
  int tones = 0;
  for (const Mode& m : md.modes) {
    if (m.disturbance) {
      ++tones;
      EXPECT_NEAR(m.frequency_hz, 60.0, 1e-6);
    }
  }
  EXPECT_EQ(tones, 2);
}

// A discrete model whose eigenvalues are the pairs r e^{+-i theta} (2x2 rotation-scaling blocks).
StateSpace PairsAtRadii(const std::vector<double>& radii, double theta) {
  const Eigen::Index n = 2 * static_cast<Eigen::Index>(radii.size());
  StateSpace ss;
  ss.A = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0; i < radii.size(); ++i) {
    const Eigen::Index j = 2 * static_cast<Eigen::Index>(i);
    const double r = radii[i];
    ss.A.block<2, 2>(j, j) << r * std::cos(theta), -r * std::sin(theta), r * std::sin(theta),
        r * std::cos(theta);
  }
  ss.B = Eigen::MatrixXd::Ones(n, 1);
  ss.C = Eigen::MatrixXd::Ones(1, n);
  ss.D = Eigen::MatrixXd::Zero(1, 1);
  ss.dt = 1.0 / kFs;
  return ss;
}

TEST(IsDisturbanceMode, OnlyModesOnOrJustInsideTheCircle) {
  // At a quarter of the sample rate, |z| = 0.99 has damping 0.0064 (a lightly damped tone
  // candidate), 1.0 is undamped, 1.0005 is within the radius tolerance, and 1.01 has damping
  // -0.0064: below any threshold, but a growing mode, never a disturbance.
  const double theta = testing::kPi / 2;
  const ModalDecomposition md =
      DecomposeModes(PairsAtRadii({0.99, 1.0, 1.0005, 1.01}, theta), ModesOptions{});
  ASSERT_EQ(md.modes.size(), 8u);
  for (const Mode& m : md.modes) {
    const double r = std::abs(m.z);
    EXPECT_LT(m.damping_ratio, 0.01) << r;
    EXPECT_EQ(m.disturbance, r < 1.005) << r;
    EXPECT_EQ(IsDisturbanceMode(m, 0.01), m.disturbance) << r;
  }
  // The plant part is the 1.01 pair alone.
  EXPECT_NEAR(PlantSpectralRadius(md), 1.01, kResidueTol);
  // A stricter threshold leaves 0.99 (damping 0.0064) to the plant.
  ModesOptions strict;
  strict.damping_threshold = 0.005;
  const ModalDecomposition s = DecomposeModes(PairsAtRadii({0.99, 1.0}, theta), strict);
  for (const Mode& m : s.modes) EXPECT_EQ(m.disturbance, std::abs(m.z) > 0.995) << m.z;
  EXPECT_NEAR(PlantSpectralRadius(s), 0.99, kResidueTol);
}

TEST(IsDisturbanceMode, RemovalFollowsTheSameRule) {
  // The disturbance-free model removes exactly the modes the table flags: the 1.01 pair stays.
  const double theta = testing::kPi / 2;
  ArxModel arx;
  arx.dt = 1.0 / kFs;
  std::vector<cd> poles;
  for (double r : {0.9, 1.0, 1.01}) {
    poles.push_back(std::polar(r, theta));
    poles.push_back(std::polar(r, -theta));
  }
  for (double a : AlphaFromPoles(poles)) {
    arx.alpha.push_back(Eigen::MatrixXd::Constant(1, 1, a));
    arx.beta.push_back(Eigen::MatrixXd::Constant(1, 1, 1.0));
  }
  const ModalDecomposition md = DecomposeModes(ArxCanonical(arx), ModesOptions{});
  int flagged = 0;
  for (const Mode& m : md.modes) flagged += m.disturbance ? 1 : 0;
  EXPECT_EQ(flagged, 2);
  const DisturbanceFreeModel free = RemoveDisturbanceModes(arx, 0.01);
  EXPECT_EQ(free.removed_modes, 2);
}

}  // namespace
}  // namespace vibiso
