#include "vibiso/control/batch/learning_gain.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using cd = std::complex<double>;

// L is built from an eigen/SVD decomposition of a random, moderately conditioned G and then G L
// is decomposed again: two O(cond * eps) steps, with cond up to ~1e3 for these draws.
constexpr double kGainTol = 1e-9;
// |imag| of an eigenvalue of G L that is real by construction, relative to gamma.
constexpr double kRealTol = 1e-9;
// Error-iteration coordinates: 30 products of T with a random vector, each exact to rounding.
constexpr double kDecouplingTol = 1e-10;
// Closed forms for the contraction from one SVD/eigen decomposition: rounding only.
constexpr double kClosedFormTol = 1e-10;

Eigen::MatrixXcd RandomComplex(Eigen::Index r, Eigen::Index c, std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXcd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j) {
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = cd(n(*rng), n(*rng));
  }
  return m;
}

Eigen::VectorXcd Eigenvalues(const Eigen::MatrixXcd& m) {
  return Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(m, false).eigenvalues();
}

double SpectralRadius(const Eigen::MatrixXcd& m) { return Eigenvalues(m).cwiseAbs().maxCoeff(); }

std::vector<double> Sorted(const Eigen::VectorXd& v) {
  std::vector<double> s(v.data(), v.data() + v.size());
  std::sort(s.begin(), s.end());
  return s;
}

Eigen::MatrixXcd IMinusGL(const Eigen::MatrixXcd& G, const Eigen::MatrixXcd& L) {
  return Eigen::MatrixXcd::Identity(G.rows(), G.rows()) - G * L;
}

LearningGainOptions Options(LearningLaw law, double gain, double floor = 0.0) {
  LearningGainOptions o;
  o.law = law;
  o.gain = gain;
  o.magnitude_floor = floor;
  return o;
}

TEST(LearningLaw, NamesRoundTripAndUnknownNameIsUsageError) {
  for (LearningLaw law :
       {LearningLaw::kPhaseCancellation, LearningLaw::kSvd, LearningLaw::kRegularizedInverse,
        LearningLaw::kAdjoint, LearningLaw::kEq32}) {
    EXPECT_EQ(LearningLawFromString(ToString(law), "--law"), law);
  }
  ExpectErrorNaming([&] { LearningLawFromString("inverse", "--law"); }, ErrorKind::kUsage, "--law");
  EXPECT_EQ(ToString(LearningLaw::kEq32), "eq32");
}

// Eq. (32) as printed (gamma = 1, g0 = 1 plant units): an exact model cancels an eigenvalue of
// magnitude >= 1 in one repetition and contracts one below 1 by 1 - |lambda| per repetition.
TEST(Eq32Gain, CancelsAtOrAboveOnePlantUnitAndContractsByOneMinusTheMagnitudeBelow) {
  std::mt19937_64 rng(32);
  LearningGainOptions o = Options(LearningLaw::kEq32, kEq32Gain, kEq32MagnitudeFloor);
  for (double mag : {0.01, 0.2, 0.9, 1.0, 3.0, 250.0}) {
    const Eigen::MatrixXcd G = Eigen::MatrixXcd::Constant(1, 1, std::polar(mag, 1.234));
    const IterationAnalysis a = AnalyseIteration(G, LearningGain(G, o));
    EXPECT_NEAR(a.contraction(0), std::max(0.0, 1.0 - mag), kClosedFormTol) << mag;
    EXPECT_NEAR(std::abs(a.gain_eigenvalues(0).imag()), 0.0, kRealTol) << mag;
    // The phase law at the same gamma and g0 is the same matrix.
    o.law = LearningLaw::kPhaseCancellation;
    EXPECT_TRUE(testing::MatrixNear(
        LearningGain(G, o), LearningGain(G, Options(LearningLaw::kEq32, 1.0, 1.0)), kGainTol));
    o.law = LearningLaw::kEq32;
  }
  // MIMO: per eigenvalue, on both sides of 1.
  const Eigen::MatrixXcd V = RandomComplex(3, 3, &rng);
  Eigen::VectorXcd lambda(3);
  lambda << std::polar(0.05, 0.3), std::polar(0.5, -2.0), std::polar(4.0, 1.0);
  const Eigen::MatrixXcd G = V * lambda.asDiagonal() * V.inverse();
  const IterationAnalysis a = AnalyseIteration(G, LearningGain(G, o));
  const std::vector<double> sorted = Sorted(a.contraction), want = {0.0, 0.5, 0.95};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sorted[i], want[i], kClosedFormTol) << i;
}

// Hatonen et al. 2007, Remark 1: with more sensors than actuators (q > m) the error iteration
// E_j = (I - G L) E_{j-1} cannot reach zero; for the laws that act on range(G) only (svd,
// reginv, adjoint: G L = U diag(mu_i) U^H with mu_i in (0, 2) on range(G), 0 off it) it
// converges to the least-squares limit E_inf = (I - G G^+) E_0, the part of the disturbance
// outside range(G), which is the residual of min_U |E_0 + G U|_2.
TEST(LearningGain, TallPlantErrorConvergesToTheLeastSquaresResidual) {
  std::mt19937_64 rng(61);
  // 300 repetitions: the slowest direction of the three laws contracts by at most 0.9 here
  // (adjoint b = 1 / s_max^2 gives 1 - s_min^2 / s_max^2), 0.9^300 ~ 2e-14.
  constexpr int kRepetitionsForLsLimit = 300;
  constexpr double kLsLimitTol = 1e-9;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::MatrixXcd G = RandomComplex(3, 2, &rng);
    const Eigen::VectorXcd E0 = RandomComplex(3, 1, &rng);
    const Eigen::MatrixXcd pinv = G.completeOrthogonalDecomposition().pseudoInverse();
    const Eigen::VectorXcd limit = E0 - G * (pinv * E0);
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G);
    const double smax = svd.singularValues()(0), smin = svd.singularValues()(1);
    if (smin < 0.3 * smax) continue;  // keep the adjoint's slowest direction within 0.91
    LearningGainOptions adjoint = Options(LearningLaw::kAdjoint, 0.5);
    adjoint.adjoint_gain = 1.0 / (smax * smax);
    for (const LearningGainOptions& o : {Options(LearningLaw::kSvd, 0.5),
                                         Options(LearningLaw::kRegularizedInverse, 0.5), adjoint}) {
      const Eigen::MatrixXcd L = LearningGain(G, o);
      const Eigen::MatrixXcd T = IMinusGL(G, L);
      Eigen::VectorXcd E = E0;
      for (int j = 0; j < kRepetitionsForLsLimit; ++j) E = T * E;
      EXPECT_LT((E - limit).norm(), kLsLimitTol * E0.norm())
          << ToString(o.law) << " trial " << trial;
      // The limit is orthogonal to range(G) and is the residual E0 + G U of U = -G^+ E0.
      EXPECT_LT((G.adjoint() * E).norm(), kLsLimitTol * E0.norm() * smax) << ToString(o.law);
      // One eigenvalue of T is exactly 1 (the direction outside range(G)): spectral radius 1.
      EXPECT_NEAR(AnalyseIteration(G, L).spectral_radius, 1.0, kClosedFormTol) << ToString(o.law);
    }
  }
}

TEST(PhaseCancellationGain, SisoPutsLGOnRealSegmentBelowGammaOnBothSidesOfTheFloor) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> phase(-testing::kPi, testing::kPi);
  std::uniform_real_distribution<double> logmag(-2.0, 2.0);
  const double gamma = 0.7, g0 = 1.0;
  int below = 0, above = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double mag = std::pow(10.0, logmag(rng));
    const cd g = std::polar(mag, phase(rng));
    Eigen::MatrixXcd G(1, 1);
    G(0, 0) = g;
    const Eigen::MatrixXcd L = LearningGain(G, Options(LearningLaw::kPhaseCancellation, gamma, g0));
    const cd lg = L(0, 0) * g;
    // Eq. (32) with the phase correction: gamma below the floor scaled by |G| / g0.
    const double expected = mag <= g0 ? gamma * mag / g0 : gamma;
    if (mag <= g0) {
      ++below;
    } else {
      ++above;
    }
    EXPECT_NEAR(lg.imag(), 0.0, kRealTol * gamma) << "G = " << g;
    EXPECT_NEAR(lg.real(), expected, kGainTol * gamma) << "G = " << g;
    EXPECT_GT(lg.real(), 0.0);
    EXPECT_LE(lg.real(), gamma * (1.0 + kGainTol));
    EXPECT_LT(std::abs(1.0 - lg), 1.0);
    const IterationAnalysis a = AnalyseIteration(G, L);
    EXPECT_LT(a.spectral_radius, 1.0);
    EXPECT_TRUE(a.converges());
  }
  EXPECT_GT(below, 20);
  EXPECT_GT(above, 20);
}

TEST(PhaseCancellationGain, ZeroFloorNormalisesToGammaOverG) {
  Eigen::MatrixXcd G(1, 1);
  G(0, 0) = cd(0.003, -0.004);  // |G| = 0.005, far below 1
  const Eigen::MatrixXcd L = LearningGain(G, Options(LearningLaw::kPhaseCancellation, 0.5));
  EXPECT_NEAR(std::abs(L(0, 0) * G(0, 0) - 0.5), 0.0, kGainTol);
}

TEST(PhaseCancellationGain, MimoEigenvaluesOfGLAreRealInZeroGammaAndFollowTheFloor) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> phase(-testing::kPi, testing::kPi);
  std::uniform_real_distribution<double> logmag(-1.5, 1.5);
  const double gamma = 0.6, g0 = 1.0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index q = 2 + trial % 5;
    // G = V diag(lambda) V^-1 with known eigenvalues on both sides of the floor.
    Eigen::MatrixXcd V = RandomComplex(q, q, &rng) + 2.0 * Eigen::MatrixXcd::Identity(q, q);
    Eigen::VectorXcd lambda(q);
    for (Eigen::Index i = 0; i < q; ++i) {
      lambda(i) = std::polar(std::pow(10.0, logmag(rng)), phase(rng));
    }
    const Eigen::MatrixXcd G = V * lambda.asDiagonal() * V.inverse();
    const Eigen::MatrixXcd L = LearningGain(G, Options(LearningLaw::kPhaseCancellation, gamma, g0));
    Eigen::VectorXd expected(q);
    for (Eigen::Index i = 0; i < q; ++i) {
      expected(i) = gamma * std::min(1.0, std::abs(lambda(i)) / g0);
    }
    const Eigen::VectorXcd mu = Eigenvalues(G * L);
    for (Eigen::Index i = 0; i < q; ++i) {
      EXPECT_NEAR(mu(i).imag(), 0.0, kRealTol * gamma) << "trial " << trial;
      EXPECT_GT(mu(i).real(), 0.0);
      EXPECT_LE(mu(i).real(), gamma * (1.0 + kGainTol));
    }
    const std::vector<double> got = Sorted(mu.real());
    const std::vector<double> want = Sorted(expected);
    for (Eigen::Index i = 0; i < q; ++i) EXPECT_NEAR(got[i], want[i], kGainTol * gamma);
    EXPECT_LT(SpectralRadius(IMinusGL(G, L)), 1.0);
    EXPECT_TRUE(AnalyseIteration(G, L).converges());
  }
}

TEST(PhaseCancellationGain, RandomSquareGWithZeroFloorGivesGammaTimesInverse) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index q = 2 + trial % 6;
    const Eigen::MatrixXcd G = RandomComplex(q, q, &rng);
    const Eigen::MatrixXcd L = LearningGain(G, Options(LearningLaw::kPhaseCancellation, 0.5));
    const Eigen::MatrixXcd want = 0.5 * G.inverse();
    const double cond = Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0) /
                        Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(q - 1);
    EXPECT_LT((L - want).norm(), 1e3 * kGainTol * cond * want.norm()) << "trial " << trial;
    const IterationAnalysis a = AnalyseIteration(G, L);
    EXPECT_NEAR(a.spectral_radius, 0.5, kGainTol * cond);
    EXPECT_LT(a.spectral_radius, 1.0);
  }
}

TEST(SvdGain, NonSquareGLIsHermitianWithEigenvaluesInZeroGamma) {
  std::mt19937_64 rng(14);
  const double gamma = 0.8, g0 = 1.5;
  for (const auto& [q, m] : std::vector<std::pair<int, int>>{{6, 3}, {3, 6}, {5, 4}, {2, 7}}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::MatrixXcd G = RandomComplex(q, m, &rng);
      const Eigen::MatrixXcd L = LearningGain(G, Options(LearningLaw::kSvd, gamma, g0));
      ASSERT_EQ(L.rows(), m);
      ASSERT_EQ(L.cols(), q);
      const Eigen::MatrixXcd GL = G * L;
      EXPECT_TRUE(testing::MatrixNear(GL, Eigen::MatrixXcd(GL.adjoint()), kGainTol));
      const Eigen::VectorXd mu =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(GL, Eigen::EigenvaluesOnly).eigenvalues();
      // Closed form: gamma s_i / max(s_i, g0) on the min(q, m) singular directions, 0 elsewhere.
      const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues();
      Eigen::VectorXd want = Eigen::VectorXd::Zero(q);
      for (Eigen::Index i = 0; i < s.size(); ++i) want(i) = gamma * s(i) / std::max(s(i), g0);
      const std::vector<double> got = Sorted(mu), expect = Sorted(want);
      for (int i = 0; i < q; ++i) {
        EXPECT_GE(got[i], -kGainTol);
        EXPECT_LE(got[i], gamma * (1.0 + kGainTol));
        EXPECT_NEAR(got[i], expect[i], kGainTol) << q << "x" << m;
      }
      const IterationAnalysis a = AnalyseIteration(G, L);
      // q > m leaves q - m directions outside range(G) untouched (contraction 1).
      if (q <= m) {
        EXPECT_TRUE(a.converges());
      } else {
        EXPECT_NEAR(a.spectral_radius, 1.0, kClosedFormTol);
      }
      EXPECT_LE(a.norm, 1.0 + kClosedFormTol);
    }
  }
}

TEST(RegularizedInverseGain, ContractionMatchesClosedFormPerSingularDirection) {
  std::mt19937_64 rng(15);
  for (const auto& [q, m] : std::vector<std::pair<int, int>>{{4, 4}, {3, 5}, {6, 2}}) {
    LearningGainOptions o = Options(LearningLaw::kRegularizedInverse, 0.9);
    o.regularization = 0.05;
    Eigen::MatrixXcd G = RandomComplex(q, m, &rng);
    // Spread the singular values so that eps matters for the small ones.
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::MatrixXcd S = Eigen::MatrixXcd::Zero(q, m);
    const Eigen::Index r = std::min(q, m);
    for (Eigen::Index i = 0; i < r; ++i) S(i, i) = std::pow(10.0, -1.0 * i);
    G = svd.matrixU() * S * svd.matrixV().adjoint();
    const Eigen::MatrixXcd L = LearningGain(G, o);
    const double smax = 1.0;
    Eigen::VectorXd want = Eigen::VectorXd::Ones(q);
    for (Eigen::Index i = 0; i < r; ++i) {
      const double s = S(i, i).real();
      want(i) = 1.0 - o.gain * s * s / (s * s + o.regularization * smax * smax);
    }
    const IterationAnalysis a = AnalyseIteration(G, L);
    const std::vector<double> got = Sorted(a.contraction), expect = Sorted(want);
    for (int i = 0; i < q; ++i) EXPECT_NEAR(got[i], expect[i], kClosedFormTol) << q << "x" << m;
    // Also against the defining formula gamma (G^H G + eps s_max^2 I)^-1 G^H.
    const Eigen::MatrixXcd direct =
        o.gain * (G.adjoint() * G + o.regularization * Eigen::MatrixXcd::Identity(m, m)).inverse() *
        G.adjoint();
    EXPECT_TRUE(testing::MatrixNear(L, direct, kGainTol));
  }
}

TEST(AdjointGain, ContractionIsOneMinusBTimesEigenvaluesOfGGH) {
  std::mt19937_64 rng(16);
  for (const auto& [q, m] : std::vector<std::pair<int, int>>{{3, 3}, {2, 5}, {5, 2}}) {
    const Eigen::MatrixXcd G = RandomComplex(q, m, &rng);
    LearningGainOptions o = Options(LearningLaw::kAdjoint, 0.5);
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(G * G.adjoint(), Eigen::EigenvaluesOnly)
            .eigenvalues();
    o.adjoint_gain = 1.0 / ev.maxCoeff();  // b lambda_max = 1
    const Eigen::MatrixXcd L = LearningGain(G, o);
    EXPECT_TRUE(testing::MatrixNear(L, Eigen::MatrixXcd(o.adjoint_gain * G.adjoint()), 0.0));
    Eigen::VectorXd want(q);
    for (Eigen::Index i = 0; i < q; ++i) want(i) = std::abs(1.0 - o.adjoint_gain * ev(i));
    const IterationAnalysis a = AnalyseIteration(G, L);
    const std::vector<double> got = Sorted(a.contraction), expect = Sorted(want);
    for (int i = 0; i < q; ++i) EXPECT_NEAR(got[i], expect[i], kClosedFormTol) << q << "x" << m;
    // Too large a b diverges in the strongest direction: |1 - 3| = 2.
    o.adjoint_gain *= 3.0;
    EXPECT_NEAR(AnalyseIteration(G, LearningGain(G, o)).spectral_radius, 2.0, kClosedFormTol);
  }
}

TEST(PhaseCancellationGain, TwentyPercentGainErrorStillConvergesWithHalfGain) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Index q = 2 + trial % 4;
    const Eigen::MatrixXcd model = RandomComplex(q, q, &rng);
    const Eigen::MatrixXcd L = LearningGain(model, Options(LearningLaw::kPhaseCancellation, 0.5));
    // Pure gain error: G L = 0.6 I, so T = 0.4 I.
    const IterationAnalysis scaled = AnalyseIteration(1.2 * model, L);
    EXPECT_NEAR(scaled.spectral_radius, 0.4, kGainTol * 100);
    // Gain and 30 degree phase error: |1 - 0.6 e^{i 30 deg}|.
    const cd rot = std::polar(1.2, testing::kPi / 6.0);
    EXPECT_NEAR(AnalyseIteration(rot * model, L).spectral_radius, std::abs(1.0 - 0.5 * rot),
                kGainTol * 100);
    // Multiplicative perturbation G = G_model (I + 0.2 R), ||R||_2 = 1: G L = 0.5 (I + 0.2 R),
    // every eigenvalue of T within 0.5 + 0.1 of the origin.
    Eigen::MatrixXcd R = RandomComplex(q, q, &rng);
    R /= Eigen::JacobiSVD<Eigen::MatrixXcd>(R).singularValues()(0);
    const Eigen::MatrixXcd truth = model * (Eigen::MatrixXcd::Identity(q, q) + 0.2 * R);
    const IterationAnalysis a = AnalyseIteration(truth, L);
    EXPECT_LE(a.spectral_radius, 0.6 + 1e-8);
    // And the error really decays when iterated on the true plant.
    Eigen::VectorXcd e = RandomComplex(q, 1, &rng);
    const double e0 = e.norm();
    const Eigen::MatrixXcd T = IMinusGL(truth, L);
    for (int j = 0; j < 60; ++j) e = T * e;
    EXPECT_LT(e.norm(), 1e-6 * e0);
  }
}

TEST(IterationAnalysis, CoordinatesDecoupleTheIterationByEigenvalue) {
  std::mt19937_64 rng(18);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Index q = 2 + trial;
    const Eigen::MatrixXcd model = RandomComplex(q, q, &rng);
    // Non-normal T: the law from the model applied to a different plant.
    const Eigen::MatrixXcd truth = model + 0.3 * RandomComplex(q, q, &rng);
    const Eigen::MatrixXcd L = LearningGain(model, Options(LearningLaw::kPhaseCancellation, 0.5));
    const IterationAnalysis a = AnalyseIteration(truth, L);
    ASSERT_TRUE(testing::MatrixNear(a.coordinates * a.directions, Eigen::MatrixXcd::Identity(q, q),
                                    kDecouplingTol));
    for (Eigen::Index k = 0; k < q; ++k) {
      EXPECT_NEAR(a.directions.col(k).norm(), 1.0, kDecouplingTol);
      EXPECT_NEAR(std::abs(a.eigenvalues(k) - (1.0 - a.gain_eigenvalues(k))), 0.0, 0.0);
      EXPECT_EQ(a.contraction(k), std::abs(a.eigenvalues(k)));
      if (k > 0) {
        EXPECT_GE(a.contraction(k - 1), a.contraction(k));
      }
    }
    const Eigen::MatrixXcd T = IMinusGL(truth, L);
    Eigen::VectorXcd e = RandomComplex(q, 1, &rng);
    Eigen::VectorXcd c = a.coordinates * e;
    for (int j = 0; j < 30; ++j) {
      e = T * e;
      const Eigen::VectorXcd next = a.coordinates * e;
      const Eigen::VectorXcd want = a.eigenvalues.cwiseProduct(c);
      // Relative to the current size: a plant this far from the model may diverge.
      const double scale = c.cwiseAbs().maxCoeff();
      EXPECT_LT((next - want).cwiseAbs().maxCoeff(), kDecouplingTol * scale)
          << "trial " << trial << " repetition " << j;
      c = next;
    }
  }
}

TEST(IterationAnalysis, NormalIterationHasOrthonormalDirections) {
  // G L = 0.5 I exactly up to rounding: every eigenvalue repeated, the case where back-substituted
  // eigenvectors are arbitrary. The Schur vectors must still be an orthonormal basis.
  std::mt19937_64 rng(19);
  const Eigen::MatrixXcd G = RandomComplex(5, 5, &rng);
  const Eigen::MatrixXcd L = LearningGain(G, Options(LearningLaw::kPhaseCancellation, 0.5));
  const IterationAnalysis a = AnalyseIteration(G, L);
  EXPECT_TRUE(testing::MatrixNear(Eigen::MatrixXcd(a.directions.adjoint() * a.directions),
                                  Eigen::MatrixXcd::Identity(5, 5), kDecouplingTol));
  EXPECT_TRUE(testing::MatrixNear(Eigen::MatrixXcd(a.coordinates * a.directions),
                                  Eigen::MatrixXcd::Identity(5, 5), kDecouplingTol));
  EXPECT_NEAR(a.norm, 0.5, 1e-9);
  for (Eigen::Index k = 0; k < 5; ++k) {
    EXPECT_NEAR(a.repetitions_to_20db(k), 4.0, 0.0);  // 0.5^4 = 0.0625 <= 0.1 < 0.5^3
    EXPECT_NEAR(a.repetitions_to_40db(k), 7.0, 0.0);  // 0.5^7 = 0.0078 <= 0.01 < 0.5^6
  }
}

TEST(RepetitionsToReach, MatchesClosedForms) {
  EXPECT_EQ(RepetitionsToReach(0.1, -20.0), 1.0);
  EXPECT_EQ(RepetitionsToReach(0.1, -40.0), 2.0);
  EXPECT_EQ(RepetitionsToReach(0.01, -40.0), 1.0);
  EXPECT_EQ(RepetitionsToReach(0.5, -20.0), 4.0);
  EXPECT_EQ(RepetitionsToReach(0.9, -20.0), 22.0);  // 0.9^22 = 0.098, 0.9^21 = 0.109
  EXPECT_EQ(RepetitionsToReach(0.0, -40.0), 1.0);
  EXPECT_EQ(RepetitionsToReach(1.0, -20.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(RepetitionsToReach(1.7, -20.0), std::numeric_limits<double>::infinity());
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> u(0.01, 0.999);
  for (int i = 0; i < 200; ++i) {
    const double c = u(rng);
    const double n = RepetitionsToReach(c, -20.0);
    EXPECT_LE(std::pow(c, n), 0.1 * (1.0 + 1e-9)) << c;
    if (n > 1.0) {
      EXPECT_GT(std::pow(c, n - 1.0), 0.1) << c;
    }
  }
  EXPECT_THROW(RepetitionsToReach(0.5, 0.0), Error);
  EXPECT_THROW(RepetitionsToReach(-0.5, -20.0), Error);
}

ErrorKind KindOf(const Eigen::MatrixXcd& G, const LearningGainOptions& o, std::string* what) {
  try {
    LearningGain(G, o);
  } catch (const Error& e) {
    *what = e.what();
    return e.kind();
  }
  *what = "no throw";
  return static_cast<ErrorKind>(0);
}

TEST(LearningGain, PhaseLawRejectsNonSquareSingularAndDefectiveG) {
  std::mt19937_64 rng(21);
  std::string what;
  const LearningGainOptions o = Options(LearningLaw::kPhaseCancellation, 0.5);
  EXPECT_EQ(KindOf(RandomComplex(3, 2, &rng), o, &what), ErrorKind::kNumerical) << what;
  EXPECT_NE(what.find("square"), std::string::npos) << what;
  // Rank 2 of 3: one zero eigenvalue.
  const Eigen::MatrixXcd singular = RandomComplex(3, 2, &rng) * RandomComplex(2, 3, &rng);
  EXPECT_EQ(KindOf(singular, o, &what), ErrorKind::kNumerical) << what;
  EXPECT_NE(what.find("singular"), std::string::npos) << what;
  Eigen::MatrixXcd jordan(2, 2);
  jordan << 1.0, 1.0, 0.0, 1.0;
  EXPECT_EQ(KindOf(jordan, o, &what), ErrorKind::kNumerical) << what;
  EXPECT_NE(what.find("diagonalizable"), std::string::npos) << what;
  EXPECT_EQ(KindOf(Eigen::MatrixXcd::Zero(1, 1), o, &what), ErrorKind::kNumerical) << what;
  // The SVD law handles the rank-deficient G by acting on range(G) only.
  const Eigen::MatrixXcd L = LearningGain(singular, Options(LearningLaw::kSvd, 0.5));
  EXPECT_TRUE(L.allFinite());
  EXPECT_NEAR(AnalyseIteration(singular, L).spectral_radius, 1.0, kClosedFormTol);
  EXPECT_EQ(KindOf(Eigen::MatrixXcd::Zero(2, 3), Options(LearningLaw::kSvd, 0.5), &what),
            ErrorKind::kNumerical)
      << what;
}

TEST(LearningGain, InvalidOptionsAreUsageErrorsNamingTheOption) {
  const Eigen::MatrixXcd G = Eigen::MatrixXcd::Identity(2, 2);
  std::string what;
  struct Case {
    LearningGainOptions options;
    const char* name;
  };
  std::vector<Case> cases;
  LearningGainOptions o;
  o.gain = 0.0;
  cases.push_back({o, "learning.gain"});
  o.gain = 1.5;
  cases.push_back({o, "learning.gain"});
  o = {};
  o.magnitude_floor = -1.0;
  cases.push_back({o, "learning.magnitude_floor"});
  o = {};
  o.law = LearningLaw::kRegularizedInverse;
  o.regularization = 0.0;
  cases.push_back({o, "learning.regularization"});
  o = {};
  o.law = LearningLaw::kAdjoint;  // adjoint_gain left at 0
  cases.push_back({o, "learning.adjoint_gain"});
  for (const Case& c : cases) {
    std::string why;
    EXPECT_FALSE(c.options.IsValid(&why));
    EXPECT_NE(why.find(c.name), std::string::npos) << why;
    EXPECT_EQ(KindOf(G, c.options, &what), ErrorKind::kUsage) << what;
    EXPECT_NE(what.find(c.name), std::string::npos) << what;
  }
  EXPECT_TRUE(LearningGainOptions{}.IsValid(nullptr));
}

TEST(AnalyseIteration, ShapeMismatchIsUsageError) {
  try {
    AnalyseIteration(Eigen::MatrixXcd::Identity(3, 2), Eigen::MatrixXcd::Identity(3, 2));
    FAIL() << "expected UsageError";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

}  // namespace
}  // namespace vibiso
