#include "vibiso/ident/okid.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <complex>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using ::testing::HasSubstr;
using testing::RandomNormal;

// Noise-free data and p q = n: the regression is exact and its least-squares solution unique.
// Its error is ~eps cond(Phi)^2 (Cholesky; cond < 1e3 asserted, measured 57) and the Markov
// recursion and ERA add little: measured 1e-14 (MIMO) and 7e-13 (lightly damped SISO). 1e-8
// relative, the brief's figure, is far above rounding and far below any modelling error.
constexpr double kMarkovTol = 1e-8;
// Simple, well-separated eigenvalues of a well-conditioned modal basis (cond(T) <= 4): the
// eigenvalue error is about the perturbation of A (measured 6e-14 and 2e-13).
constexpr double kEigenvalueTol = 1e-8;
// A - K C is nilpotent in exact arithmetic; a nilpotent block of index s perturbed by delta has
// eigenvalues ~delta^(1/s) (measured 1e-5 for s = 3, 3e-4 for s = 4), so below 1e-2 is deadbeat;
// a wrong sign of K gives a radius near or above that of A (> 0.5).
constexpr double kDeadbeatRadius = 1e-2;
// Once the deadbeat observer has converged (after p steps) its one-step prediction error on
// noise-free data is rounding only, relative to the output scale (measured 4e-12).
constexpr double kPredictionTol = 1e-7;
// Era on exact Markov parameters: SVD and products in double, error ~eps cond (measured 2e-15).
constexpr double kEraTol = 1e-9;
// Reference values from tests/ident/reference/okid_reference.py (numpy lstsq + svd, written
// independently in Juang's sign convention). The numpy solution is accurate to ~eps cond(Phi);
// this library's default (Cholesky of the Gram) to ~eps cond(Phi)^2, with cond(Phi) = 9.4e3 on
// the CD-player arm: ~2e-8 worst case, measured 1.1e-9 for the Markov parameters, 1e-9 for the
// eigenvalues, < 3e-10 for the singular values (dryer, cond 115: 1e-14). Tolerances: singular
// values 1e-8 relative to each retained value, Markov parameters 1e-7 relative to the largest,
// eigenvalues 1e-7 absolute (|lambda| < 1; the nearest-match pairing is safe because the
// reference's smallest eigenvalue gap, asserted, is > 100 times that).
constexpr double kRefSigmaTol = 1e-8;
constexpr double kRefMarkovTol = 1e-7;
constexpr double kRefEigTol = 1e-7;

// x(k+1) = A x + B u, y = C x + D u, with A = T blockdiag(modes) T^-1 and T = Q diag(s), Q random
// orthogonal, s in [0.5, 2] (cond(T) <= 4). Complex pairs r e^{+-i theta}, theta in [0.3, 2.8];
// an odd n adds a real pole. Radii in [r_min, r_max].
StateSpace RandomStableDiscrete(int n, int m, int q, double r_min, double r_max, bool feedthrough,
                                std::mt19937_64& rng) {
  std::uniform_real_distribution<double> radius(r_min, r_max), angle(0.3, 2.8), scale(0.5, 2.0);
  Eigen::MatrixXd modal = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; i += 2) {
    const double r = radius(rng), th = angle(rng);
    modal.block<2, 2>(i, i) << r * std::cos(th), r * std::sin(th), -r * std::sin(th),
        r * std::cos(th);
  }
  if (n % 2 == 1) modal(n - 1, n - 1) = radius(rng) * (angle(rng) > 1.5 ? -1.0 : 1.0);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(RandomNormal(n, n, rng));
  Eigen::MatrixXd t = qr.householderQ();
  for (int j = 0; j < n; ++j) t.col(j) *= scale(rng);
  StateSpace sys;
  sys.A = t * modal * t.inverse();
  sys.B = RandomNormal(n, m, rng);
  sys.C = RandomNormal(q, n, rng);
  sys.D = feedthrough ? Eigen::MatrixXd(RandomNormal(q, m, rng)) : Eigen::MatrixXd::Zero(q, m);
  sys.dt = 1e-3;
  return sys;
}

// Two lightly damped modes (0.05 and 0.13 cycles per sample, damping 0.01 and 0.03) in a SISO
// plant with D = 0, in a random real basis.
StateSpace LightlyDampedTwoMode(std::mt19937_64& rng) {
  Eigen::MatrixXd modal = Eigen::MatrixXd::Zero(4, 4);
  const double f[2] = {0.05, 0.13}, zeta[2] = {0.01, 0.03};
  for (int i = 0; i < 2; ++i) {
    const double w = 2.0 * M_PI * f[i];
    const double r = std::exp(-zeta[i] * w), th = w * std::sqrt(1.0 - zeta[i] * zeta[i]);
    modal.block<2, 2>(2 * i, 2 * i) << r * std::cos(th), r * std::sin(th), -r * std::sin(th),
        r * std::cos(th);
  }
  const Eigen::MatrixXd t = Eigen::MatrixXd::Identity(4, 4) + 0.3 * RandomNormal(4, 4, rng);
  StateSpace sys;
  sys.A = t * modal * t.inverse();
  sys.B = RandomNormal(4, 1, rng);
  sys.C = RandomNormal(1, 4, rng);
  sys.D = Eigen::MatrixXd::Zero(1, 1);
  sys.dt = 1.0;
  return sys;
}

// Simulation written out here (not plant/simulate) so the test data is independent of vibiso.
Eigen::MatrixXd OkidSimulate(const StateSpace& sys, const Eigen::MatrixXd& u) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
  Eigen::MatrixXd y(u.rows(), sys.C.rows());
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    y.row(k) = (sys.C * x + sys.D * u.row(k).transpose()).transpose();
    x = sys.A * x + sys.B * u.row(k).transpose();
  }
  return y;
}

// Y_0 = D, Y_k = C A^(k-1) B for k = 1 .. last.
std::vector<Eigen::MatrixXd> MarkovOf(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                      const Eigen::MatrixXd& c, const Eigen::MatrixXd& d,
                                      int last) {
  std::vector<Eigen::MatrixXd> y{d};
  Eigen::MatrixXd ak_b = b;
  for (int k = 1; k <= last; ++k, ak_b = a * ak_b) y.push_back(c * ak_b);
  return y;
}

// max_k |Y_k - T_k|_F / max_k |T_k|_F over the common range.
double MarkovError(const std::vector<Eigen::MatrixXd>& y, const std::vector<Eigen::MatrixXd>& t) {
  double err = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < std::min(y.size(), t.size()); ++k) {
    err = std::max(err, (y[k] - t[k]).norm());
    scale = std::max(scale, t[k].norm());
  }
  return err / scale;
}

// Greedy nearest matching of two eigenvalue sets of equal size: max |a_i - b_match(i)| / |b|.
double EigenvalueMismatch(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  std::vector<bool> used(b.size(), false);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < b.size(); ++j) {
      if (!used[j] && (best < 0 || std::abs(a(i) - b(j)) < std::abs(a(i) - b(best)))) best = j;
    }
    used[best] = true;
    worst = std::max(worst, std::abs(a(i) - b(best)) / std::max(1e-300, std::abs(b(best))));
  }
  return worst;
}

Eigen::VectorXcd Eigenvalues(const Eigen::MatrixXd& a) { return a.eigenvalues(); }

double SpectralRadius(const Eigen::MatrixXd& a) { return a.eigenvalues().cwiseAbs().maxCoeff(); }

struct OkidData {
  StateSpace truth;
  Eigen::MatrixXd u, y;
};

OkidData MimoData(std::uint64_t seed, bool feedthrough = true, Eigen::Index n = 2000) {
  std::mt19937_64 rng(seed);
  OkidData d;
  d.truth = RandomStableDiscrete(6, 2, 2, 0.5, 0.9, feedthrough, rng);
  d.u = RandomNormal(n, 2, rng);
  d.y = OkidSimulate(d.truth, d.u);
  return d;
}

OkidOptions ExactOptions(int p) {
  OkidOptions opt;
  opt.observer_order = p;
  opt.plant_order_bound = 8;
  opt.hankel_rows = 6;
  opt.hankel_cols = 6;
  return opt;
}

TEST(Okid, RecoversMarkovParametersOfRandomMimoPlant) {
  const OkidData d = MimoData(31);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  ASSERT_LT(r.condition, 1e3);
  ASSERT_EQ(r.markov.size(), 13u);  // Y_0 .. Y_{alpha + beta}
  const auto truth = MarkovOf(d.truth.A, d.truth.B, d.truth.C, d.truth.D, 12);
  EXPECT_LT(MarkovError(r.markov, truth), kMarkovTol);
  EXPECT_GT(truth[0].norm(), 0.1);  // feedthrough really there
  // The realised model reproduces them too (beyond the Hankel window: k up to 30).
  const auto realised = MarkovOf(r.model.A, r.model.B, r.model.C, r.model.D, 30);
  EXPECT_LT(MarkovError(realised, MarkovOf(d.truth.A, d.truth.B, d.truth.C, d.truth.D, 30)),
            kMarkovTol);
}

TEST(Okid, RecoversEigenvaluesOfRandomMimoPlant) {
  const OkidData d = MimoData(32);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  EXPECT_LT(EigenvalueMismatch(Eigenvalues(r.model.A), Eigenvalues(d.truth.A)), kEigenvalueTol);
}

TEST(Okid, AutomaticOrderEqualsTrueStateDimension) {
  const OkidData d = MimoData(33);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  EXPECT_EQ(r.order, 6);
  EXPECT_EQ(r.model.A.rows(), 6);
  EXPECT_THAT(r.order_rule, HasSubstr("largest gap log10(sigma_6 / sigma_7)"));
  ASSERT_EQ(r.singular_values.size(), 12);  // min(6 q, 6 (m + q))
  EXPECT_LT(r.singular_values(6), 1e-9 * r.singular_values(0));
  EXPECT_GT(r.singular_values(5), 1e-4 * r.singular_values(0));
}

TEST(Okid, ObserverGainMakesAMinusKCDeadbeat) {
  const OkidData d = MimoData(34);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  ASSERT_EQ(r.observer_gain.rows(), 6);
  ASSERT_EQ(r.observer_gain.cols(), 2);
  EXPECT_LT(SpectralRadius(r.model.A - r.observer_gain * r.model.C), kDeadbeatRadius);
  EXPECT_GT(SpectralRadius(r.model.A), 0.5);  // the plant itself is not deadbeat
  EXPECT_NEAR(r.observer_spectral_radius, SpectralRadius(r.model.A - r.observer_gain * r.model.C),
              1e-15);
}

// The sign convention of K: run xhat(k+1) = A xhat + B u + K (y - C xhat - D u) from xhat = 0 on
// the data; the prediction error must vanish after p steps.
TEST(Okid, IdentifiedObserverPredictsOutputsAfterPSteps) {
  const OkidData d = MimoData(35);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  const StateSpace& s = r.model;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(s.A.rows());
  double worst = 0.0;
  for (Eigen::Index k = 0; k < 200; ++k) {
    const Eigen::VectorXd uk = d.u.row(k).transpose(), yk = d.y.row(k).transpose();
    const Eigen::VectorXd innovation = yk - s.C * x - s.D * uk;
    if (k >= 10) worst = std::max(worst, innovation.norm());
    x = s.A * x + s.B * uk + r.observer_gain * innovation;
  }
  EXPECT_LT(worst, kPredictionTol * d.y.topRows(200).rowwise().norm().maxCoeff());
}

TEST(Okid, GainMarkovParametersAreThoseOfTheRealisedObserver) {
  const OkidData d = MimoData(36);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  const auto realised = MarkovOf(r.model.A, r.observer_gain, r.model.C, Eigen::MatrixXd::Zero(2, 2),
                                 12);  // C A^(k-1) K
  std::vector<Eigen::MatrixXd> stored{Eigen::MatrixXd::Zero(2, 2)};
  stored.insert(stored.end(), r.gain_markov.begin(), r.gain_markov.end());
  EXPECT_LT(MarkovError(realised, stored), kMarkovTol);
}

// Observer Markov parameters are C (A - K C)^(i-1) [B - K D, K] of the identified observer.
TEST(Okid, ObserverMarkovParametersMatchIdentifiedObserver) {
  const OkidData d = MimoData(37);
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, ExactOptions(3));
  const Eigen::MatrixXd& k = r.observer_gain;
  const Eigen::MatrixXd abar = r.model.A - k * r.model.C;
  Eigen::MatrixXd bbar(6, 4);
  bbar << r.model.B - k * r.model.D, k;
  ASSERT_EQ(r.observer_markov.size(), 3u);
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(6, 6);
  double err = 0.0, scale = 0.0;
  for (int i = 0; i < 3; ++i, power = abar * power) {
    err = std::max(err, (r.observer_markov[i] - r.model.C * power * bbar).norm());
    scale = std::max(scale, r.observer_markov[i].norm());
  }
  EXPECT_LT(err, kMarkovTol * scale);
}

TEST(Okid, SisoLightlyDampedTwoModePlant) {
  std::mt19937_64 rng(41);
  const StateSpace truth = LightlyDampedTwoMode(rng);
  const Eigen::MatrixXd u = RandomNormal(3000, 1, rng);
  const Eigen::MatrixXd y = OkidSimulate(truth, u);
  OkidOptions opt;
  opt.observer_order = 4;  // p q = n
  opt.plant_order_bound = 4;
  const OkidResult r = IdentifyOkid(y, u, 1.0, opt);
  EXPECT_EQ(r.hankel_rows, 9);  // max(p, 2 n / q) + 1
  EXPECT_EQ(r.order, 4);
  EXPECT_LT(MarkovError(r.markov, MarkovOf(truth.A, truth.B, truth.C, truth.D, 18)), kMarkovTol);
  EXPECT_LT(EigenvalueMismatch(Eigenvalues(r.model.A), Eigenvalues(truth.A)), kEigenvalueTol);
  EXPECT_LT(SpectralRadius(r.model.A - r.observer_gain * r.model.C), kDeadbeatRadius);
  EXPECT_LT(r.feedthrough.norm(), kMarkovTol * r.markov[1].norm());  // D = 0 found as 0
}

TEST(Okid, StrictlyProperFitFixesFeedthroughAtZero) {
  const OkidData d = MimoData(38, /*feedthrough=*/false);
  OkidOptions opt = ExactOptions(3);
  opt.estimate_feedthrough = false;
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, opt);
  EXPECT_EQ(r.model.D.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.observer_markov[0].cols(), 4);
  EXPECT_LT(MarkovError(r.markov, MarkovOf(d.truth.A, d.truth.B, d.truth.C, d.truth.D, 12)),
            kMarkovTol);
}

TEST(Okid, GivenOrderIsRespected) {
  const OkidData d = MimoData(39);
  OkidOptions opt = ExactOptions(3);
  opt.order = 4;
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, opt);
  EXPECT_EQ(r.order, 4);
  EXPECT_EQ(r.order_rule, "given");
  EXPECT_EQ(r.model.A.rows(), 4);
  EXPECT_EQ(r.model.B.rows(), 4);
  EXPECT_EQ(r.model.C.cols(), 4);
  EXPECT_EQ(r.observer_gain.rows(), 4);
  EXPECT_EQ(r.model.dt, 1e-3);
}

// With output noise p = 0 picks p q >= 4 n_bound and the Hankel size follows; the dominant
// dynamics are still found (noise 1e-3 of the output scale: eigenvalues to ~1e-2).
TEST(Okid, DefaultsFollowTheDocumentedRules) {
  OkidData d = MimoData(40, true, 4000);
  std::mt19937_64 rng(7);
  d.y += 1e-3 * d.y.norm() / std::sqrt(8000.0) * RandomNormal(4000, 2, rng);
  OkidOptions opt;
  opt.plant_order_bound = 6;
  opt.order = 6;
  const OkidResult r = IdentifyOkid(d.y, d.u, 1e-3, opt);
  EXPECT_EQ(r.observer_order, 12);  // ceil(4 x 6 / 2)
  EXPECT_EQ(r.hankel_rows, 13);     // max(12, ceil(2 x 6 / 2)) + 1
  EXPECT_EQ(r.hankel_cols, 13);
  EXPECT_EQ(r.markov.size(), 27u);
  EXPECT_EQ(r.gain_markov.size(), 26u);
  EXPECT_EQ(r.observer_markov.size(), 12u);
  EXPECT_LT(EigenvalueMismatch(Eigenvalues(r.model.A), Eigenvalues(d.truth.A)), 1e-2);
  EXPECT_LT(SpectralRadius(r.model.A - r.observer_gain * r.model.C), 1.0);
}

TEST(Era, RealisesExactMarkovParameters) {
  std::mt19937_64 rng(51);
  const StateSpace truth = RandomStableDiscrete(5, 2, 3, 0.4, 0.95, true, rng);
  const auto markov = MarkovOf(truth.A, truth.B, truth.C, truth.D, 10);
  const EraResult r = Era(markov, 5, 5, 0, 1e-10, 0.01);
  ASSERT_EQ(r.order, 5);
  EXPECT_EQ(r.model.dt, 0.01);
  EXPECT_TRUE(testing::MatrixNear(r.model.D, truth.D, 0.0));
  // Markov parameters well beyond the 10 used, and the transfer function at a few frequencies.
  EXPECT_LT(MarkovError(MarkovOf(r.model.A, r.model.B, r.model.C, r.model.D, 40),
                        MarkovOf(truth.A, truth.B, truth.C, truth.D, 40)),
            kEraTol);
  for (double w : {0.0, 0.7, 2.0, M_PI}) {
    const std::complex<double> z = std::polar(1.0, w);
    const auto tf = [&](const StateSpace& s) {
      const Eigen::MatrixXcd zi =
          z * Eigen::MatrixXcd::Identity(s.A.rows(), s.A.rows()) - s.A.cast<std::complex<double>>();
      return Eigen::MatrixXcd(s.C.cast<std::complex<double>>() *
                                  zi.partialPivLu().solve(s.B.cast<std::complex<double>>()) +
                              s.D.cast<std::complex<double>>());
    };
    EXPECT_LT((tf(r.model) - tf(truth)).norm(), kEraTol * tf(truth).norm()) << "w = " << w;
  }
  EXPECT_LT(EigenvalueMismatch(Eigenvalues(r.model.A), Eigenvalues(truth.A)), kEigenvalueTol);
}

TEST(Era, TooFewMarkovParametersIsAUsageError) {
  const std::vector<Eigen::MatrixXd> markov(8, Eigen::MatrixXd::Ones(1, 1));
  // Four Hankel rows and columns need Markov parameters 0 .. 8.
  ExpectErrorNaming([&] { Era(markov, 4, 4, 0, 1e-8, 1.0); }, ErrorKind::kUsage,
                    "need Markov parameters 0 .. 8, got 8");
}

TEST(OkidErrors, NoInputsIsAnInputError) {
  const Eigen::MatrixXd y = Eigen::MatrixXd::Ones(100, 2);
  ExpectErrorNaming([&] { IdentifyOkid(y, Eigen::MatrixXd(100, 0), 1.0, ExactOptions(2)); },
                    ErrorKind::kInput, "OKID needs input channels");
}

TEST(OkidErrors, TooFewSamplesForObserverOrderIsAnInputError) {
  const OkidData d = MimoData(42, true, 40);
  // Observer order 8: r = 2 + 8 x 4 = 34, so N >= 42 is needed.
  ExpectErrorNaming([&] { IdentifyOkid(d.y, d.u, 1.0, ExactOptions(8)); }, ErrorKind::kInput,
                    "N >= 42, got N = 40");
}

TEST(OkidErrors, NonFiniteSampleIsAnInputErrorNamingIt) {
  OkidData d = MimoData(43, true, 300);
  d.y(17, 1) = std::numeric_limits<double>::infinity();
  ExpectErrorNaming([&] { IdentifyOkid(d.y, d.u, 1.0, ExactOptions(3)); }, ErrorKind::kInput,
                    "y2 sample 17 is not finite");
}

TEST(OkidErrors, OrderAboveHankelRankIsANumericalError) {
  const OkidData d = MimoData(44);
  OkidOptions opt = ExactOptions(3);
  opt.order = 7;  // the true n is 6: sigma_7 ~ 1e-14 sigma_1
  ExpectErrorNaming([&] { IdentifyOkid(d.y, d.u, 1.0, opt); }, ErrorKind::kNumerical,
                    "exceeds the numerical rank 6");
}

TEST(OkidErrors, OrderAboveHankelSizeIsAUsageErrorNamingTheOptions) {
  const OkidData d = MimoData(45);
  OkidOptions opt = ExactOptions(3);
  opt.hankel_rows = 3;
  opt.order = 7;  // alpha q = 6 < 7
  ExpectErrorNaming([&] { IdentifyOkid(d.y, d.u, 1.0, opt); }, ErrorKind::kUsage, "hankel_rows");
}

TEST(OkidErrors, OverParameterisedNoiseFreeObserverIsSingular) {
  const OkidData d = MimoData(46);
  OkidOptions opt = ExactOptions(5);  // p q = 10 > n = 6: many exact solutions
  opt.solver = ArxSolver::kCholesky;
  ExpectErrorNaming([&] { IdentifyOkid(d.y, d.u, 1.0, opt); }, ErrorKind::kNumerical,
                    "observer_order");
}

TEST(OkidErrors, AutomaticSizesWithoutPlantOrderBoundIsAUsageError) {
  const OkidData d = MimoData(47, true, 200);
  OkidOptions opt;
  ExpectErrorNaming([&] { IdentifyOkid(d.y, d.u, 1.0, opt); }, ErrorKind::kUsage,
                    "plant_order_bound");
}

// ---- Measured data: DaISy CD-player arm and dryer against okid_reference.py ----

std::map<std::string, std::vector<double>> ReadReference(const std::string& name) {
  const std::string path =
      std::string(VIBISO_DATA_DIR) + "/../tests/ident/reference/okid_" + name + ".txt";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::map<std::string, std::vector<double>> values;
  std::string line, key;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    fields >> key;
    double v;
    while (fields >> v) values[key].push_back(v);
  }
  return values;
}

void CompareWithReference(const std::string& name, const Eigen::MatrixXd& u,
                          const Eigen::MatrixXd& y) {
  auto ref = ReadReference(name);
  ASSERT_FALSE(ref["singular_values"].empty());
  OkidOptions opt;
  opt.observer_order = static_cast<int>(ref["observer_order"][0]);
  opt.hankel_rows = static_cast<int>(ref["hankel_rows"][0]);
  opt.hankel_cols = static_cast<int>(ref["hankel_cols"][0]);
  opt.order = static_cast<int>(ref["order"][0]);
  opt.sv_floor = ref["sv_floor"][0];
  const OkidResult r = IdentifyOkid(y, u, 1.0, opt);

  // Singular values above the floor (the rest are rounding noise, ~1e-17 sigma_1, in both).
  const std::vector<double>& sv = ref["singular_values"];
  ASSERT_EQ(r.singular_values.size(), static_cast<Eigen::Index>(sv.size()));
  int compared = 0;
  for (std::size_t i = 0; i < sv.size(); ++i) {
    if (!(sv[i] > opt.sv_floor * sv[0])) break;
    EXPECT_NEAR(r.singular_values(i), sv[i], kRefSigmaTol * sv[i]) << "sigma_" << i + 1;
    ++compared;
  }
  EXPECT_GT(compared, opt.order);  // the truncation really discards some

  const std::vector<double>& ev = ref["eigenvalues"];
  ASSERT_EQ(ev.size(), 2u * opt.order);
  Eigen::VectorXcd expected(opt.order);
  for (int i = 0; i < opt.order; ++i) expected(i) = {ev[2 * i], ev[2 * i + 1]};
  const Eigen::VectorXcd got = Eigenvalues(r.model.A);
  std::vector<bool> used(opt.order, false);
  for (int i = 0; i < opt.order; ++i) {  // nearest match; gaps >> tolerance (file records it)
    int best = -1;
    for (int j = 0; j < opt.order; ++j) {
      if (!used[j] &&
          (best < 0 || std::abs(got(j) - expected(i)) < std::abs(got(best) - expected(i)))) {
        best = j;
      }
    }
    used[best] = true;
    EXPECT_LT(std::abs(got(best) - expected(i)), kRefEigTol) << "eigenvalue " << expected(i);
  }
  ASSERT_GT(ref["min_eigenvalue_gap"][0], 100 * kRefEigTol);

  const std::vector<double>& mk = ref["markov"];
  const int count = static_cast<int>(ref["markov_count"][0]);
  const Eigen::Index q = y.cols(), m = u.cols();
  ASSERT_EQ(mk.size(), static_cast<std::size_t>(count * q * m));
  double err = 0.0, scale = 0.0;
  for (int k = 0; k < count; ++k) {
    for (Eigen::Index i = 0; i < q; ++i) {
      for (Eigen::Index j = 0; j < m; ++j) {
        const double want = mk[(k * q + i) * m + j];  // row-major Y_k
        err = std::max(err, std::abs(r.markov[k](i, j) - want));
        scale = std::max(scale, std::abs(want));
      }
    }
  }
  EXPECT_LT(err, kRefMarkovTol * scale);
  for (Eigen::Index i = 0; i < q; ++i) {
    EXPECT_NEAR(r.residual_rms(i), ref["residual_rms"][i], kRefSigmaTol * ref["residual_rms"][i]);
  }
  EXPECT_NEAR(r.observer_spectral_radius, ref["observer_spectral_radius"][0], kRefEigTol);

  // The automatic order rule, same bound.
  opt.order = 0;
  opt.plant_order_bound = static_cast<int>(ref["automatic_order_bound"][0]);
  EXPECT_EQ(IdentifyOkid(y, u, 1.0, opt).order, static_cast<int>(ref["automatic_order"][0]));
}

TEST(OkidReference, CdPlayerArmMatchesIndependentNumpyImplementation) {
  const Eigen::MatrixXd d = testing::ReadDatColumns("daisy_cd_player_arm.dat", 4, /*centred=*/true);
  ASSERT_EQ(d.rows(), 2048);
  CompareWithReference("cd_player", d.leftCols(2), d.rightCols(2));
}

TEST(OkidReference, DryerMatchesIndependentNumpyImplementation) {
  const Eigen::MatrixXd d = testing::ReadDatColumns("daisy_dryer.dat", 2, /*centred=*/true);
  ASSERT_EQ(d.rows(), 1000);
  CompareWithReference("dryer", d.leftCols(1), d.rightCols(1));
}

}  // namespace
}  // namespace vibiso
