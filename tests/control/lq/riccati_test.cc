// SolveCare / SolveDare / SolveDareComplex on every case of data/riccati-benchmarks (published
// solutions, scipy's own test cases with scipy's pass criterion, the large CAREX cases) and on
// the structural properties: stability of the closed loop, symmetry, invariance under a state
// transformation, Newton refinement never raising the residual, balancing, and the errors.
#include "vibiso/control/lq/riccati.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using json = nlohmann::json;
using vibiso::testing::ExpectErrorNaming;
using vibiso::testing::MatrixNear;

// The published matrices are printed to 4 decimals: half a unit of the last printed digit, plus
// a hair for the binary representation of the printed decimal.
constexpr double kPrintedTol = 0.5e-4 + 1e-12;
// Closed forms on well-conditioned 2 x 2 / scalar problems: a backward-stable solver lands within
// a few hundred eps of them.
constexpr double kAnalyticTol = 1e-13;
// Invariance under a well-conditioned (cond ~ 10) state transformation: both solutions are
// accurate to ~1e-15 relative; the transformation amplifies by cond(T)^2.
constexpr double kInvarianceTol = 1e-11;
// scipy's known failures (CAREX 7, 12, 17, 19, 20): Newton refinement gets every one to a
// relative residual of 5e-10 or better (CAREX 12, X ~ 5e12, is the worst); 1e-8 leaves room for a
// different LAPACK and still fails the Schur solution alone (CAREX 12: 4e3 relative before
// refinement, CAREX 20: 3e-6). The test log prints the per-case figures.
constexpr double kKnownFailureRelTol = 1e-8;
// Balanced vs unbalanced solution on a well-scaled case: both at the rounding level.
constexpr double kBalanceTol = 1e-12;
// The complex DARE: the embedded solution has the [Re, -Im; Im, Re] structure to this relative
// level (both blocks come out of one QZ, so only rounding separates them).
constexpr double kEmbeddingTol = 1e-10;

// ---------------------------------------------------------------------------------------------
// Reading the benchmark files.

MatrixXd Dense(const json& j) {
  const Eigen::Index r = static_cast<Eigen::Index>(j.size());
  const Eigen::Index c = r > 0 ? static_cast<Eigen::Index>(j[0].size()) : 0;
  MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i) {
    for (Eigen::Index k = 0; k < c; ++k) m(i, k) = j[i][k].get<double>();
  }
  return m;
}

bool IsComplex(const json& j) { return j.is_object() && j.contains("re"); }

MatrixXcd DenseComplex(const json& j) {
  if (!IsComplex(j)) return Dense(j).cast<std::complex<double>>();
  MatrixXcd m(Dense(j["re"]).rows(), Dense(j["re"]).cols());
  m.real() = Dense(j["re"]);
  m.imag() = Dense(j["im"]);
  return m;
}

MatrixXd Coo(const json& j) {
  MatrixXd m = MatrixXd::Zero(j["shape"][0].get<Eigen::Index>(), j["shape"][1].get<Eigen::Index>());
  const auto& i = j["i"];
  const auto& k = j["j"];
  const auto& v = j["v"];
  for (std::size_t t = 0; t < v.size(); ++t) {
    m(i[t].get<Eigen::Index>(), k[t].get<Eigen::Index>()) += v[t].get<double>();
  }
  return m;
}

struct Case {
  std::string id;
  bool care = true;
  bool complex = false;
  MatrixXd A, B, Q, R;
  MatrixXcd Ac, Bc, Qc, Rc;  // complex cases only
  // published_reference_solutions
  std::optional<MatrixXd> X_published;
  std::optional<VectorXcd> eigs_published;
  std::optional<MatrixXd> gain_published;
  // scipy_cases: CARE max|res| < 1.5 10^-decimals, DARE max|res| <= atol
  std::optional<double> scipy_bound;
  std::string known_failure;                // non-empty: scipy marks the case xfail
  std::optional<double> scipy_max_abs_res;  // what scipy 1.10.1 reached here
};

std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.id; }

std::string TestName(const ::testing::TestParamInfo<Case>& info) {
  std::string s = info.param.id;
  for (char& ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return s;
}

json ReadJson(const char* path) {
  std::ifstream in(path);
  if (!in) {
    ADD_FAILURE() << "cannot open " << path;
    return json::object();
  }
  return json::parse(in);
}

void ReadScipyFields(const json& j, Case* c) {
  if (j.contains("scipy_expectation") && j["scipy_expectation"].is_object()) {
    const json& e = j["scipy_expectation"];
    if (!e["known_failure"].is_null()) c->known_failure = e["known_failure"].get<std::string>();
    if (e.contains("residual_decimals") && !e["residual_decimals"].is_null()) {
      c->scipy_bound = 1.5 * std::pow(10.0, -e["residual_decimals"].get<double>());
    }
    if (e.contains("residual_atol") && !e["residual_atol"].is_null()) {
      c->scipy_bound = e["residual_atol"].get<double>();
    }
  }
  if (j.contains("scipy_1_10_1_result") && j["scipy_1_10_1_result"].is_object()) {
    c->scipy_max_abs_res = j["scipy_1_10_1_result"]["max_abs_residual"].get<double>();
  }
}

Case CaseFromJson(const json& j, bool sparse) {
  Case c;
  c.id = j["id"].get<std::string>();
  c.care = j["equation"].get<std::string>() == "care";
  c.complex = IsComplex(j["A"]) || IsComplex(j["B"]) || IsComplex(j["Q"]) || IsComplex(j["R"]);
  if (c.complex) {
    c.Ac = DenseComplex(j["A"]);
    c.Bc = DenseComplex(j["B"]);
    c.Qc = DenseComplex(j["Q"]);
    c.Rc = DenseComplex(j["R"]);
  } else if (sparse) {
    c.A = Coo(j["A"]);
    c.B = Coo(j["B"]);
    c.Q = Coo(j["Q"]);
    c.R = Coo(j["R"]);
  } else {
    c.A = Dense(j["A"]);
    c.B = Dense(j["B"]);
    c.Q = Dense(j["Q"]);
    c.R = Dense(j["R"]);
  }
  if (j.contains("X_published")) c.X_published = Dense(j["X_published"]);
  if (j.contains("closed_loop_eigs_published")) {
    if (IsComplex(j["closed_loop_eigs_published"])) {
      const auto& e = j["closed_loop_eigs_published"];
      VectorXcd v(e["re"].size());
      for (std::size_t k = 0; k < e["re"].size(); ++k) {
        v(k) = {e["re"][k].get<double>(), e["im"][k].get<double>()};
      }
      c.eigs_published = v;
    } else {
      const auto& e = j["closed_loop_eigs_published"];
      VectorXcd v(e.size());
      for (std::size_t k = 0; k < e.size(); ++k) v(k) = e[k].get<double>();
      c.eigs_published = v;
    }
  }
  if (j.contains("gain_G_published")) c.gain_published = Dense(j["gain_G_published"]);
  ReadScipyFields(j, &c);
  return c;
}

std::vector<Case> LoadCases(const char* part) {
  std::vector<Case> cases;
  const json all = ReadJson(VIBISO_RICCATI_CASES);
  if (!all.contains(part)) return cases;
  for (const json& j : all[part]) cases.push_back(CaseFromJson(j, false));
  return cases;
}

std::vector<Case> LoadLargeCases() {
  std::vector<Case> cases;
  const json all = ReadJson(VIBISO_RICCATI_LARGE);
  if (!all.contains("scipy_cases_large_sparse")) return cases;
  for (const json& j : all["scipy_cases_large_sparse"]) cases.push_back(CaseFromJson(j, true));
  return cases;
}

// ---------------------------------------------------------------------------------------------
// Solving and checking one case.

struct Solved {
  RiccatiResult real;         // real cases
  ComplexRiccatiResult cplx;  // complex cases
  double max_abs_residual = 0.0;
  double relative_residual = 0.0;
};

Solved SolveCase(const Case& c) {
  Solved s;
  if (c.complex) {
    s.cplx = SolveDareComplex(c.Ac, c.Bc, c.Qc, c.Rc);
    s.max_abs_residual = s.cplx.max_abs_residual;
    s.relative_residual = s.cplx.relative_residual;
  } else {
    s.real = c.care ? SolveCare(c.A, c.B, c.Q, c.R) : SolveDare(c.A, c.B, c.Q, c.R);
    s.max_abs_residual = s.real.max_abs_residual;
    s.relative_residual = s.real.relative_residual;
  }
  return s;
}

double StabilityMargin(const Case& c, const RiccatiResult& r) {
  // CARE: -max Re(pole) > 0; DARE: 1 - spectral radius > 0.
  if (c.care) return -r.closed_loop_poles.real().maxCoeff();
  return 1.0 - r.closed_loop_poles.cwiseAbs().maxCoeff();
}

// Independent checks of a real result: the residual recomputed from the public function, the
// closed loop, symmetry, and that refinement did not make things worse.
void CheckRealResult(const Case& c, const RiccatiResult& r) {
  ASSERT_TRUE(r.X.allFinite());
  EXPECT_EQ(r.X, r.X.transpose()) << "X must be exactly symmetric";
  const MatrixXd none;
  const MatrixXd res = c.care ? CareResidual(c.A, c.B, c.Q, c.R, none, r.X)
                              : DareResidual(c.A, c.B, c.Q, c.R, none, r.X);
  EXPECT_EQ(res.cwiseAbs().maxCoeff(), r.max_abs_residual);
  EXPECT_LE(r.relative_residual, r.schur_relative_residual);
  EXPECT_GT(StabilityMargin(c, r), 0.0) << "closed loop not stable";
  EXPECT_EQ(r.closed_loop_poles.size(), c.A.rows());
}

void Report(const Case& c, const Solved& s) {
  std::cout << "[ riccati  ] " << c.id << ": max|res| " << s.max_abs_residual << ", relative "
            << s.relative_residual;
  if (!c.complex) {
    std::cout << " (Schur " << s.real.schur_relative_residual << ", " << s.real.newton_steps
              << " Newton steps, rcond U11 " << s.real.condition_u11 << ")";
  }
  if (c.scipy_max_abs_res) std::cout << "; scipy 1.10.1 max|res| " << *c.scipy_max_abs_res;
  if (!c.known_failure.empty()) std::cout << " [scipy xfail: " << c.known_failure << "]";
  std::cout << "\n";
  ::testing::Test::RecordProperty("max_abs_residual", std::to_string(s.max_abs_residual));
  ::testing::Test::RecordProperty("relative_residual", std::to_string(s.relative_residual));
}

void CheckScipyCriterion(const Case& c, const Solved& s) {
  if (c.known_failure.empty()) {
    ASSERT_TRUE(c.scipy_bound.has_value()) << "case without a criterion";
    if (c.care) {
      EXPECT_LT(s.max_abs_residual, *c.scipy_bound) << "scipy: max|res| < 1.5 10^-decimals";
    } else {
      EXPECT_LE(s.max_abs_residual, *c.scipy_bound) << "scipy: allclose(res, 0, atol)";
    }
  } else {
    // scipy itself fails these (ill-conditioned: X up to 5e12, so a backward-stable Schur
    // solution alone has a large absolute residual). Required: a finite stabilising answer (checked
    // above) whose residual is no worse than scipy's stored one (10 % margin for a different
    // rounding order), and a relative residual below kKnownFailureRelTol.
    EXPECT_TRUE(std::isfinite(s.max_abs_residual));
    if (c.scipy_max_abs_res) {
      EXPECT_LE(s.max_abs_residual, 1.1 * *c.scipy_max_abs_res);
    }
    EXPECT_LT(s.relative_residual, kKnownFailureRelTol);
  }
}

// ---------------------------------------------------------------------------------------------
// published_reference_solutions

class PublishedReference : public ::testing::TestWithParam<Case> {};

TEST_P(PublishedReference, MatchesPublishedSolutionToPrintedDigits) {
  const Case& c = GetParam();
  const Solved s = SolveCase(c);
  Report(c, s);
  CheckRealResult(c, s.real);
  ASSERT_TRUE(c.X_published.has_value());
  const MatrixXd diff = (s.real.X - *c.X_published).cwiseAbs();
  EXPECT_LE(diff.maxCoeff(), kPrintedTol) << "X =\n" << s.real.X;
  if (c.gain_published) {
    EXPECT_LE((s.real.K - *c.gain_published).cwiseAbs().maxCoeff(), kPrintedTol)
        << "K = " << s.real.K;
  }
  if (c.eigs_published) {
    auto order = [](std::complex<double> a, std::complex<double> b) {
      return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
    };
    std::vector<std::complex<double>> got(
        s.real.closed_loop_poles.data(),
        s.real.closed_loop_poles.data() + s.real.closed_loop_poles.size());
    std::vector<std::complex<double>> want(c.eigs_published->data(),
                                           c.eigs_published->data() + c.eigs_published->size());
    std::sort(got.begin(), got.end(), order);
    std::sort(want.begin(), want.end(), order);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_LE(std::abs(got[k].real() - want[k].real()), kPrintedTol) << got[k];
      EXPECT_LE(std::abs(got[k].imag() - want[k].imag()), kPrintedTol) << got[k];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(RiccatiCases, PublishedReference,
                         ::testing::ValuesIn(LoadCases("published_reference_solutions")), TestName);

// ---------------------------------------------------------------------------------------------
// scipy_cases and the large CAREX cases, each with scipy's own criterion

class ScipyCase : public ::testing::TestWithParam<Case> {};

TEST_P(ScipyCase, MeetsScipyResidualCriterionWithStableClosedLoop) {
  const Case& c = GetParam();
  const Solved s = SolveCase(c);
  Report(c, s);
  if (c.complex) {
    EXPECT_TRUE(MatrixNear(s.cplx.X, MatrixXcd(s.cplx.X.adjoint()), 0.0)) << "X not Hermitian";
    const MatrixXcd Acl = c.Ac - c.Bc * s.cplx.K;
    EXPECT_LT(Eigen::ComplexEigenSolver<MatrixXcd>(Acl, false).eigenvalues().cwiseAbs().maxCoeff(),
              1.0);
  } else {
    CheckRealResult(c, s.real);
  }
  CheckScipyCriterion(c, s);
}

INSTANTIATE_TEST_SUITE_P(RiccatiCases, ScipyCase, ::testing::ValuesIn(LoadCases("scipy_cases")),
                         TestName);
INSTANTIATE_TEST_SUITE_P(LargeCarex, ScipyCase, ::testing::ValuesIn(LoadLargeCases()), TestName);

// ---------------------------------------------------------------------------------------------
// Closed forms

TEST(SolveCare, DoubleIntegratorMatchesClosedForm) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const RiccatiResult r = SolveCare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  const double s3 = std::sqrt(3.0);
  MatrixXd X(2, 2), K(1, 2);
  X << s3, 1, 1, s3;
  K << 1, s3;
  EXPECT_TRUE(MatrixNear(r.X, X, kAnalyticTol));
  EXPECT_TRUE(MatrixNear(r.K, K, kAnalyticTol));
  ASSERT_EQ(r.closed_loop_poles.size(), 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(r.closed_loop_poles(k).real(), -s3 / 2, kAnalyticTol);
    EXPECT_NEAR(std::abs(r.closed_loop_poles(k).imag()), 0.5, kAnalyticTol);
  }
  EXPECT_NEAR(r.closed_loop_poles(0).imag(), -r.closed_loop_poles(1).imag(), kAnalyticTol);
}

TEST(SolveCare, Carex1MatchesClosedForm) {
  MatrixXd A(2, 2), B(2, 1), Q(2, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << 1, 0, 0, 2;
  const RiccatiResult r = SolveCare(A, B, Q, MatrixXd::Identity(1, 1));
  MatrixXd X(2, 2);
  X << 2, 1, 1, 2;
  EXPECT_TRUE(MatrixNear(r.X, X, kAnalyticTol));
}

TEST(SolveCare, ScalarIntegratorMatchesClosedForm) {
  // A = 0, B = 1, Q = 10, R = 2: X = sqrt(Q R) = sqrt(20), K = X / R = sqrt(5), pole -sqrt(5).
  const RiccatiResult r = SolveCare(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1),
                                    MatrixXd::Constant(1, 1, 10.0), MatrixXd::Constant(1, 1, 2.0));
  EXPECT_NEAR(r.X(0, 0), std::sqrt(20.0), kAnalyticTol * std::sqrt(20.0));
  EXPECT_NEAR(r.K(0, 0), std::sqrt(5.0), kAnalyticTol * std::sqrt(5.0));
  EXPECT_NEAR(r.closed_loop_poles(0).real(), -std::sqrt(5.0), kAnalyticTol * std::sqrt(5.0));
}

TEST(SolveDare, ZeroDynamicsGiveXEqualQAndZeroGain) {
  // A = 0: X = Q = 10, K = 0, pole 0.
  const RiccatiResult r = SolveDare(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1),
                                    MatrixXd::Constant(1, 1, 10.0), MatrixXd::Constant(1, 1, 2.0));
  EXPECT_NEAR(r.X(0, 0), 10.0, kAnalyticTol * 10.0);
  EXPECT_NEAR(r.K(0, 0), 0.0, kAnalyticTol);
  EXPECT_NEAR(std::abs(r.closed_loop_poles(0)), 0.0, kAnalyticTol);
}

TEST(SolveDare, ScalarMatchesQuadraticRoot) {
  // x = a^2 x - a^2 b^2 x^2 / (r + b^2 x) + q  <=>  b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0.
  const double a = 1.3, b = 0.7, q = 2.0, rr = 0.5;
  const double p = rr - a * a * rr - q * b * b;
  const double x = (-p + std::sqrt(p * p + 4 * b * b * q * rr)) / (2 * b * b);
  const RiccatiResult r = SolveDare(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b),
                                    MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, rr));
  EXPECT_NEAR(r.X(0, 0), x, kAnalyticTol * x);
  EXPECT_NEAR(r.K(0, 0), a * b * x / (rr + b * b * x), kAnalyticTol);
}

// ---------------------------------------------------------------------------------------------
// Properties

struct RandomSystem {
  MatrixXd A, B, Q, R, S;
};

RandomSystem MakeSystem(int n, int m, unsigned seed, bool discrete) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  auto randn = [&](int r, int c) {
    MatrixXd M(r, c);
    for (int j = 0; j < c; ++j) {
      for (int i = 0; i < r; ++i) M(i, j) = normal(rng);
    }
    return M;
  };
  RandomSystem s;
  s.A = randn(n, n) / std::sqrt(static_cast<double>(n)) * (discrete ? 1.1 : 1.0);
  s.B = randn(n, m);
  const MatrixXd C = randn(n, n);
  s.Q = C.transpose() * C / n + MatrixXd::Identity(n, n);
  const MatrixXd D = randn(m, m);
  s.R = D.transpose() * D / m + MatrixXd::Identity(m, m);
  // A cross term small enough that [Q, S; S', R] stays positive definite.
  s.S = 0.1 * randn(n, m);
  return s;
}

// A well-conditioned transformation: identity plus a modest random part.
MatrixXd MakeTransform(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  MatrixXd T = MatrixXd::Identity(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) T(i, j) += u(rng);
  }
  return T;
}

// A random 6-state, 2-input system in the state x = T z: X becomes T' X T and K becomes K T.
void ExpectSolutionTransformsWithTheState(unsigned system_seed, unsigned transform_seed,
                                          bool discrete) {
  const RandomSystem s = MakeSystem(6, 2, system_seed, discrete);
  const MatrixXd T = MakeTransform(6, transform_seed);
  const MatrixXd Ti = T.inverse();
  const auto solve = discrete ? SolveDare : SolveCare;
  const RiccatiResult r = solve(s.A, s.B, s.Q, s.R, s.S, RiccatiOptions{});
  const RiccatiResult t = solve(Ti * s.A * T, Ti * s.B, T.transpose() * s.Q * T, s.R,
                                T.transpose() * s.S, RiccatiOptions{});
  EXPECT_TRUE(MatrixNear(t.X, MatrixXd(T.transpose() * r.X * T), kInvarianceTol));
  EXPECT_TRUE(MatrixNear(t.K, MatrixXd(r.K * T), kInvarianceTol));
}

TEST(SolveCare, SolutionTransformsWithTheState) {
  ExpectSolutionTransformsWithTheState(11, 12, false);
}

TEST(SolveDare, SolutionTransformsWithTheState) {
  ExpectSolutionTransformsWithTheState(21, 22, true);
}

// The solution for the random 8-state, 3-input system `s` with its cross term: a residual below
// 1e-13 of X and a stable closed loop (poles in the left half plane or the unit disc).
RiccatiResult ExpectCrossTermSolution(const RandomSystem& s, bool discrete) {
  const auto solve = discrete ? SolveDare : SolveCare;
  const auto residual = discrete ? DareResidual : CareResidual;
  const RiccatiResult r = solve(s.A, s.B, s.Q, s.R, s.S, RiccatiOptions{});
  const MatrixXd res = residual(s.A, s.B, s.Q, s.R, s.S, r.X);
  EXPECT_LT(res.norm() / r.X.norm(), 1e-13);
  if (discrete) {
    EXPECT_LT(r.closed_loop_poles.cwiseAbs().maxCoeff(), 1.0);
  } else {
    EXPECT_LT(r.closed_loop_poles.real().maxCoeff(), 0.0);
  }
  return r;
}

TEST(SolveCare, CrossTermSolutionHasSmallResidualAndStableLoop) {
  const RandomSystem s = MakeSystem(8, 3, 31, false);
  const RiccatiResult r = ExpectCrossTermSolution(s, false);
  // K = R^-1 (B' X + S'), so u = -K x: the documented gain.
  EXPECT_TRUE(
      MatrixNear(r.K, MatrixXd(s.R.ldlt().solve(s.B.transpose() * r.X + s.S.transpose())), 1e-12));
}

TEST(SolveDare, CrossTermSolutionHasSmallResidualAndStableLoop) {
  const RandomSystem s = MakeSystem(8, 3, 41, true);
  const RiccatiResult r = ExpectCrossTermSolution(s, true);
  const MatrixXd Rt = s.R + s.B.transpose() * r.X * s.B;
  EXPECT_TRUE(MatrixNear(
      r.K, MatrixXd(Rt.ldlt().solve(s.B.transpose() * r.X * s.A + s.S.transpose())), 1e-12));
}

TEST(SolveCare, NewtonRefinementNeverRaisesTheResidual) {
  // CAREX 2.3 with a small eps is badly scaled; refinement must never raise the residual.
  for (double eps : {1e-1, 1e-3, 1e-5}) {
    MatrixXd A(2, 2), B(2, 1);
    A << 0, eps, 0, 0;
    B << 0, 1;
    RiccatiOptions none;
    none.max_newton_steps = 0;
    const RiccatiResult r0 =
        SolveCare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), MatrixXd(), none);
    const RiccatiResult r4 = SolveCare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
    EXPECT_EQ(r0.newton_steps, 0);
    EXPECT_EQ(r0.relative_residual, r0.schur_relative_residual);
    EXPECT_EQ(r4.schur_relative_residual, r0.schur_relative_residual);
    EXPECT_LE(r4.relative_residual, r4.schur_relative_residual);
  }
}

TEST(SolveCare, NewtonRefinementRepairsAPoorSchurSolution) {
  // This random n = 40 system is nearly uncontrollable (||X||_F ~ 2.6e6, rcond U11 ~ 4e-8): the
  // Schur solution has relative residual ~ 1.6e-9 and refinement brings it to ~ 5e-13, the
  // rounding level of the residual itself (eps ||A|| ||X|| sqrt(n) / ||X||).
  const RandomSystem s = MakeSystem(40, 3, 51, false);
  const RiccatiResult r = SolveCare(s.A, s.B, s.Q, s.R);
  EXPECT_GT(r.newton_steps, 0);
  EXPECT_LT(r.relative_residual, 1e-3 * r.schur_relative_residual);
  EXPECT_LT(r.relative_residual, 1e-11);
  EXPECT_LE(r.newton_steps, RiccatiOptions{}.max_newton_steps);
}

TEST(SolveDare, NewtonRefinementNeverRaisesTheResidual) {
  const RandomSystem s = MakeSystem(30, 2, 61, true);
  const RiccatiResult r = SolveDare(s.A, s.B, s.Q, s.R);
  EXPECT_LE(r.relative_residual, r.schur_relative_residual);
  EXPECT_LT(r.relative_residual, 1e-13);
}

// A well-scaled 6-state, 2-input system: the Schur solution (no Newton steps) is the same with
// balancing and without.
void ExpectBalancingChangesNothing(unsigned seed, bool discrete) {
  const RandomSystem s = MakeSystem(6, 2, seed, discrete);
  RiccatiOptions off;
  off.balance = false;
  off.max_newton_steps = 0;
  RiccatiOptions on = off;
  on.balance = true;
  const auto solve = discrete ? SolveDare : SolveCare;
  const RiccatiResult a = solve(s.A, s.B, s.Q, s.R, s.S, on);
  const RiccatiResult b = solve(s.A, s.B, s.Q, s.R, s.S, off);
  EXPECT_TRUE(MatrixNear(a.X, b.X, kBalanceTol));
}

TEST(SolveCare, BalancingGivesTheSameSolutionOnAWellScaledCase) {
  ExpectBalancingChangesNothing(71, false);
}

TEST(SolveDare, BalancingGivesTheSameSolutionOnAWellScaledCase) {
  ExpectBalancingChangesNothing(81, true);
}

TEST(SolveCare, BalancingHelpsABadlyScaledState) {
  // The state of a well-scaled system re-expressed in units 1e6 apart: balancing (a diagonal
  // similarity by powers of two) undoes most of it. Measured Schur relative residuals: 5.6e-15
  // balanced, 2.5e-5 unbalanced (rcond U11 1.1e-2 vs 1.3e-13).
  const RandomSystem s = MakeSystem(6, 2, 91, false);
  Eigen::VectorXd t(6);
  t << 1e-6, 1e-3, 1, 1, 1e3, 1e6;
  const MatrixXd T = t.asDiagonal();
  const MatrixXd Ti = t.cwiseInverse().asDiagonal();
  const MatrixXd A = Ti * s.A * T, B = Ti * s.B, Q = T * s.Q * T;
  RiccatiOptions on;
  on.max_newton_steps = 0;
  RiccatiOptions off = on;
  off.balance = false;
  const RiccatiResult r = SolveCare(A, B, Q, s.R, MatrixXd(), on);
  const RiccatiResult u = SolveCare(A, B, Q, s.R, MatrixXd(), off);
  EXPECT_LT(r.schur_relative_residual, 1e-12);
  EXPECT_LT(r.schur_relative_residual, 1e-3 * u.schur_relative_residual);
}

TEST(SolveDareComplex, EmbeddingSolutionIsHermitianAndSolvesTheComplexEquation) {
  MatrixXcd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << std::complex<double>(0.5, 0.2), 1.0, 0.0, std::complex<double>(-0.3, 1.1);
  B << std::complex<double>(0.0, 1.0), 1.0;
  Q << 2.0, std::complex<double>(0.0, 0.5), std::complex<double>(0.0, -0.5), 1.0;
  R << 1.0;
  const ComplexRiccatiResult r = SolveDareComplex(A, B, Q, R);
  EXPECT_TRUE(MatrixNear(r.X, MatrixXcd(r.X.adjoint()), 0.0));
  EXPECT_LT(r.relative_residual, 1e-14);
  // The real solver on the embedding gives the embedded X.
  MatrixXd E(4, 4), Eb(4, 2), Eq(4, 4), Er(2, 2);
  E << A.real(), -A.imag(), A.imag(), A.real();
  Eb << B.real(), -B.imag(), B.imag(), B.real();
  Eq << Q.real(), -Q.imag(), Q.imag(), Q.real();
  Er << R.real(), -R.imag(), R.imag(), R.real();
  const RiccatiResult e = SolveDare(E, Eb, Eq, Er);
  MatrixXd Ex(4, 4);
  Ex << r.X.real(), -r.X.imag(), r.X.imag(), r.X.real();
  EXPECT_TRUE(MatrixNear(e.X, Ex, kEmbeddingTol));
}

TEST(SolveCare, FallsBackToTheUnbalancedProblemWhenBalancingTipsTheSubspace) {
  // The peers' random CARE at n = 200, m = 6 (bench/riccati_bench.cc's own draw): ||X|| ~ 1e15
  // and U11's reciprocal condition ~ 1e-17. The balanced subspace gives a non-stabilising X here;
  // the unbalanced one stabilises, and Newton takes it to a relative residual ~ 2e-4.
  constexpr int n = 200, m = 6;
  auto randn = [](int r, int c, unsigned seed) {
    std::mt19937_64 rng(seed);
    return ::vibiso::testing::RandomNormal(r, c, rng);
  };
  const MatrixXd A = randn(n, n, 1) / std::sqrt(static_cast<double>(n)), B = randn(n, m, 2);
  const MatrixXd Q = MatrixXd::Identity(n, n), R = MatrixXd::Identity(m, m);
  const vibiso::RiccatiResult r = vibiso::SolveCare(A, B, Q, R);
  EXPECT_FALSE(r.balanced);
  EXPECT_LT(r.closed_loop_poles.real().maxCoeff(), 0.0);
  // Far from 1e-10, but two to three orders below what scipy and Octave leave on such a case
  // (docs/performance.md); the limit is double precision's, not the method's.
  EXPECT_LT(r.relative_residual, 1e-2);
  EXPECT_LT(r.relative_residual, r.schur_relative_residual);
}

// The scalar problem A = a, B = 0, Q = R = 1 has no stabilising solution: a numerical error
// naming `naming`.
void ExpectScalarProblemWithoutInputRejected(bool discrete, double a, const std::string& naming) {
  const auto solve = discrete ? SolveDare : SolveCare;
  ExpectErrorNaming(
      [&] {
        solve(MatrixXd::Constant(1, 1, a), MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1),
              MatrixXd::Ones(1, 1), MatrixXd(), RiccatiOptions{});
      },
      ErrorKind::kNumerical, naming);
}

TEST(SolveCare, RejectsUnstabilisableSystemNamingU11) {
  // A = 1 unstable and B = 0: the stable subspace of H is [0; 1], U11 = 0.
  ExpectScalarProblemWithoutInputRejected(false, 1.0, "U11");
}

TEST(SolveCare, RejectsAnUncontrollableUnstableModeInsteadOfReturningNaN) {
  // A = diag(1, -1), B = [0; 1]: the unstable mode is out of B's reach, so there is no
  // stabilising X; the answer must be an error, never a non-finite X.
  MatrixXd A = MatrixXd::Zero(2, 2);
  A(0, 0) = 1.0;
  A(1, 1) = -1.0;
  MatrixXd B = MatrixXd::Zero(2, 1);
  B(1, 0) = 1.0;
  ExpectErrorNaming([&] { SolveCare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Ones(1, 1)); },
                    ErrorKind::kNumerical, "stabilising");
}

TEST(SolveCare, RejectsImaginaryAxisEigenvalues) {
  // A = 0, B = 0: H = [0, 0; -1, 0] has a double eigenvalue 0.
  ExpectScalarProblemWithoutInputRejected(false, 0.0, "imaginary axis");
}

TEST(SolveDare, RejectsUnitCircleEigenvalues) {
  // A = 1, B = 0: the pencil has a double eigenvalue 1.
  ExpectScalarProblemWithoutInputRejected(true, 1.0, "unit circle");
}

TEST(SolveCare, RejectsWrongShapesNamingTheMatrix) {
  const MatrixXd I2 = MatrixXd::Identity(2, 2), I1 = MatrixXd::Identity(1, 1);
  const MatrixXd B = MatrixXd::Ones(2, 1);
  ExpectErrorNaming([&] { SolveCare(MatrixXd::Ones(2, 3), B, I2, I1); }, ErrorKind::kUsage, "A:");
  ExpectErrorNaming([&] { SolveCare(I2, MatrixXd::Ones(3, 1), I2, I1); }, ErrorKind::kUsage, "B:");
  ExpectErrorNaming([&] { SolveCare(I2, B, MatrixXd::Identity(3, 3), I1); }, ErrorKind::kUsage,
                    "Q:");
  ExpectErrorNaming([&] { SolveCare(I2, B, I2, I2); }, ErrorKind::kUsage, "R:");
  ExpectErrorNaming([&] { SolveCare(I2, B, I2, I1, MatrixXd::Ones(1, 2)); }, ErrorKind::kUsage,
                    "S:");
  ExpectErrorNaming([&] { SolveDare(I2, MatrixXd::Ones(3, 1), I2, I1); }, ErrorKind::kUsage, "B:");
}

TEST(SolveCare, RejectsNonSymmetricWeightsNamingTheMatrix) {
  MatrixXd Q(2, 2);
  Q << 1, 0.5, 0, 1;
  const MatrixXd B = MatrixXd::Ones(2, 1);
  ExpectErrorNaming([&] { SolveCare(MatrixXd::Identity(2, 2), B, Q, MatrixXd::Ones(1, 1)); },
                    ErrorKind::kUsage, "Q:");
  MatrixXd R(2, 2);
  R << 2, 1, 0, 2;
  ExpectErrorNaming(
      [&] {
        SolveDare(MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 2), MatrixXd::Identity(2, 2), R);
      },
      ErrorKind::kUsage, "R:");
}

// R = [1, 2; 2, 1] (eigenvalues 3 and -1) with A = Q = I, B = ones: a usage error naming R.
void ExpectIndefiniteRRejected(bool discrete, const std::string& naming) {
  MatrixXd R(2, 2);
  R << 1, 2, 2, 1;
  const auto solve = discrete ? SolveDare : SolveCare;
  ExpectErrorNaming(
      [&] {
        solve(MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 2), MatrixXd::Identity(2, 2), R,
              MatrixXd(), RiccatiOptions{});
      },
      ErrorKind::kUsage, naming);
}

TEST(SolveCare, RejectsIndefiniteR) {
  ExpectIndefiniteRRejected(false, "R: expected a symmetric positive definite");
}

TEST(SolveDare, RejectsIndefiniteR) {
  ExpectIndefiniteRRejected(true, "R: expected a symmetric positive semidefinite");
}

TEST(SolveDare, AcceptsZeroRWhenBPrimeXBIsDefinite) {
  // R = 0, A = 0.5, B = 1, Q = 1: K = (B'XB)^-1 B'XA = A / B = 0.5 makes the closed loop
  // deadbeat, so X = Q = 1.
  const RiccatiResult r = SolveDare(MatrixXd::Constant(1, 1, 0.5), MatrixXd::Ones(1, 1),
                                    MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  EXPECT_NEAR(r.X(0, 0), 1.0, kAnalyticTol);
  EXPECT_NEAR(r.K(0, 0), 0.5, kAnalyticTol);
}

TEST(SolveCare, RejectsInvalidOptions) {
  RiccatiOptions o;
  o.max_newton_steps = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  ExpectErrorNaming(
      [&] {
        SolveCare(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                  MatrixXd::Ones(1, 1), MatrixXd(), o);
      },
      ErrorKind::kUsage, "max_newton_steps");
}

TEST(SolveCare, RejectsNonFiniteInput) {
  MatrixXd A = MatrixXd::Zero(1, 1);
  A(0, 0) = std::nan("");
  ExpectErrorNaming(
      [&] { SolveCare(A, MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1)); },
      ErrorKind::kUsage, "A:");
}

TEST(SolveDareComplex, RejectsNonHermitianQ) {
  MatrixXcd Q(1, 1);
  Q << std::complex<double>(1.0, 1.0);
  const MatrixXcd one = MatrixXcd::Ones(1, 1);
  ExpectErrorNaming([&] { SolveDareComplex(one, one, Q, one); }, ErrorKind::kUsage, "Q:");
}

}  // namespace
}  // namespace vibiso
