// LQR + optimal preview feedforward (Hampton et al. 1992, eqs. 16-52) and Table I.
#include "vibiso/control/lq/lq_preview.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "test_util.h"
#include "vibiso/control/lq/lq_table1.h"
#include "vibiso/core/error.h"
#include "vibiso/core/state_space.h"
#include "vibiso/plant/c2d.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
using ::vibiso::testing::ExpectErrorNaming;
using ::vibiso::testing::MatrixNear;

// Table I is printed to 7 significant digits: half a unit of the 7th digit of the mantissa.
constexpr double kTable1MantissaTol = 5e-7;
// Computed DC ratio vs the closed form: the CARE is exact to ~1e-15 relative, and I + B Kf_0
// cancels up to log10(1 / 6e-4) ~ 3.2 digits at the strongest weights.
constexpr double kClosedFormTol = 1e-10;
// Scalar problems with closed forms (eqs. 48-52): rounding in a 1 x 1 CARE.
constexpr double kFirstOrderTol = 1e-12;
// Eigenvector identities (eqs. 21-44) on a random 4-state system: eigenvectors of a 8 x 8
// non-symmetric matrix are exact to ~cond(X) eps, cond(X) ~ 1e2 for these draws.
constexpr double kEigenIdentityTol = 1e-9;
// Eigenvector P vs Schur P (eq. 32): same budget.
constexpr double kEigenvectorPTol = 1e-9;
// The preview series after 60 terms with |sigma| = 0.4 min |eig(Abar)|: 0.4^60 ~ 1e-24, so
// rounding in the M^r powers dominates.
constexpr double kSeriesTol = 1e-10;
// Cost by Simpson quadrature at h |lambda|_max = 0.01 vs the exact value: ~(2 h lambda)^4 / 180.
constexpr double kQuadratureTol = 1e-8;
// Steady state vs static optimum (KKT solve): rounding.
constexpr double kStaticOptimumTol = 1e-10;
// Transmissibility curve vs direct evaluation: rounding in a 2 x 2 complex solve.
constexpr double kTransferTol = 1e-12;

// ---------------------------------------------------------------------------------------------
// Helpers (independent of the library's model code).

// Model 1 of the paper (eq. 3): absolute states x1 = x, x2 = x', u = i,
// f = [0; (k d + c d') / m].
struct ModelOne {
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
};
ModelOne MakeModelOne(double m, double k, double c, double alpha) {
  ModelOne model;
  model.A << 0.0, 1.0, -k / m, -c / m;
  model.B << 0.0, -alpha / m;
  return model;
}

// The paper's units: slug, lbf/ft, lbf s/ft, lbf/A. 1 slug = g0 lbm, g0 = 9.80665 / 0.3048 ft/s^2.
constexpr double kPaperMass = 100.0 / (9.80665 / 0.3048);
constexpr double kPaperK = 0.3, kPaperC = 0.000622, kPaperAlpha = 5.0;

struct RandomLq {
  Eigen::MatrixXd A, B, W1, W3;
};
RandomLq MakeRandomLq(int n, int m, std::mt19937_64* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  auto random = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j) {
      for (int i = 0; i < r; ++i) M(i, j) = g(*rng);
    }
    return M;
  };
  RandomLq lq;
  lq.A = random(n, n);
  lq.B = random(n, m);
  const Eigen::MatrixXd C = random(n, n);
  lq.W1 = C.transpose() * C + 0.1 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd D = random(m, m);
  lq.W3 = D.transpose() * D + 0.5 * Eigen::MatrixXd::Identity(m, m);
  return lq;
}

double MinAbsEigenvalue(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M).eigenvalues().cwiseAbs().minCoeff();
}

// The exact preview gain for f = e^{sigma t} f0 (derived in the docs):
//   g(t) = int_t^inf e^{Abar'(tau - t)} P f0 e^{sigma tau} dtau = (-(Abar' + sigma I))^-1 P f(t),
//   u_ff = -W3^-1 B' g  =>  G(sigma) = -W3^-1 B' (-(Abar' + sigma I))^-1 P.
Eigen::MatrixXd ExactExponentialGain(const LqPreviewDesign& d, double sigma) {
  const Eigen::Index n = d.A.rows();
  const Eigen::MatrixXd shifted =
      -(d.closed_loop.transpose() + sigma * Eigen::MatrixXd::Identity(n, n));
  return -d.W3.llt().solve(d.B.transpose()) * shifted.partialPivLu().solve(d.lqr.X);
}

// Closed loop of x' = A x + B u + F xi, xi' = S xi (the disturbance generator), with
// u = -K x + G F xi: z = [x; xi], z' = M z; the running cost x' W1 x + u' W3 u = z' Qz z.
struct AugmentedLoop {
  Eigen::MatrixXd M, Qz;
};
AugmentedLoop MakeAugmentedLoop(const LqPreviewDesign& d, const Eigen::MatrixXd& G,
                                const Eigen::MatrixXd& F, const Eigen::MatrixXd& S) {
  const Eigen::Index n = d.A.rows(), q = S.rows();
  AugmentedLoop loop;
  loop.M = Eigen::MatrixXd::Zero(n + q, n + q);
  loop.M.topLeftCorner(n, n) = d.A - d.B * d.lqr.K;
  loop.M.topRightCorner(n, q) = (Eigen::MatrixXd::Identity(n, n) + d.B * G) * F;
  loop.M.bottomRightCorner(q, q) = S;
  Eigen::MatrixXd gain(d.B.cols(), n + q);
  gain << -d.lqr.K, G * F;
  loop.Qz = gain.transpose() * d.W3 * gain;
  loop.Qz.topLeftCorner(n, n) += d.W1;
  return loop;
}

// J = 1/2 int_0^T z' Qz z dt by composite Simpson, z propagated exactly by the ZOH
// discretisation (plant/c2d.h: e^{M h}) of the autonomous loop.
double CostByQuadrature(const AugmentedLoop& loop, const Eigen::VectorXd& z0) {
  const Eigen::Index N = loop.M.rows();
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(loop.M).eigenvalues();
  const double slowest = -eig.real().maxCoeff();
  const double fastest = eig.cwiseAbs().maxCoeff();
  EXPECT_GT(slowest, 0.0) << "the augmented loop must be stable";
  const double T = 30.0 / slowest;
  int steps = static_cast<int>(std::ceil(T * fastest / 0.01));
  steps += steps % 2;
  const double h = T / steps;
  StateSpace ss;
  ss.A = loop.M;
  ss.B = Eigen::MatrixXd::Zero(N, 1);
  ss.C = Eigen::MatrixXd::Zero(1, N);
  ss.D = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::MatrixXd phi = DiscretizeZoh(ss, h).A;
  Eigen::VectorXd z = z0;
  double sum = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const double weight = (k == 0 || k == steps) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    sum += weight * z.dot(loop.Qz * z);
    z = phi * z;
  }
  return 0.5 * sum * h / 3.0;
}

// The same cost exactly: J = 1/2 z0' Y z0 with M' Y + Y M + Qz = 0 (Kronecker form; small N).
double CostByLyapunov(const AugmentedLoop& loop, const Eigen::VectorXd& z0) {
  const Eigen::Index N = loop.M.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(N, N);
  Eigen::MatrixXd kron(N * N, N * N);
  const Eigen::MatrixXd Mt = loop.M.transpose();
  for (Eigen::Index i = 0; i < N; ++i) {
    for (Eigen::Index j = 0; j < N; ++j) {
      // vec(M' Y + Y M) = (I (x) M' + M' (x) I) vec(Y)
      kron.block(i * N, j * N, N, N) = I(i, j) * Mt + Mt(i, j) * I;
    }
  }
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(loop.Qz.data(), N * N);
  const Eigen::VectorXd y = kron.partialPivLu().solve(-q);
  const Eigen::MatrixXd Y = Eigen::Map<const Eigen::MatrixXd>(y.data(), N, N);
  return 0.5 * z0.dot(Y * z0);
}

// ---------------------------------------------------------------------------------------------
// Table I.

// The printed values (paper, Table I) by j = log10(W11 / W3): each W3 block repeats the same
// sequence shifted by one row, and each row is constant across W22.
double PrintedByRatio(int j) {
  static const std::map<int, double> printed = {
      {-4, 9.863939e-1}, {-3, 8.846517e-1}, {-2, 5.144958e-1}, {-1, 1.864109e-1}, {0, 5.989229e-2},
      {1, 1.897025e-2},  {2, 5.999892e-3},  {3, 1.897363e-3},  {4, 5.999999e-4}};
  return printed.at(j);
}

constexpr double kWeights[] = {0.01, 0.1, 1.0, 10.0, 100.0};

double ComputeTableEntry(double w3, double w11, double w22) {
  const ModelOne model = MakeModelOne(kPaperMass, kPaperK, kPaperC, kPaperAlpha);
  const Eigen::Matrix2d W1 = Eigen::Vector2d(w11, w22).asDiagonal();
  const LqPreviewDesign d =
      DesignLqPreview(model.A, model.B, W1, Eigen::MatrixXd::Constant(1, 1, w3));
  return DcGainReduction(d, Eigen::Vector2d(0.0, 1.0), Eigen::RowVector2d(1.0, 0.0));
}

TEST(TableOne, EveryEntryMatchesThePrintedValueToSevenDigits) {
  int checked = 0;
  for (int i3 = 0; i3 < 5; ++i3) {
    for (int i11 = 0; i11 < 5; ++i11) {
      for (int i22 = 0; i22 < 5; ++i22) {
        const double factor = ComputeTableEntry(kWeights[i3], kWeights[i11], kWeights[i22]);
        const double printed = PrintedByRatio(i11 - i3);
        const double unit = std::pow(10.0, std::floor(std::log10(printed)));  // mantissa scale
        EXPECT_NEAR(factor / unit, printed / unit, kTable1MantissaTol)
            << "W3 = " << kWeights[i3] << " W11 = " << kWeights[i11] << " W22 = " << kWeights[i22];
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 125);
}

TEST(TableOne, LibraryReproductionAgreesWithTheComputationAndThePrintedData) {
  const std::vector<Table1Entry> table = ReproduceTable1();
  ASSERT_EQ(table.size(), 125u);
  for (std::size_t idx = 0; idx < table.size(); ++idx) {
    const Table1Entry& e = table[idx];
    EXPECT_EQ(e.w3, kWeights[idx / 25]);
    EXPECT_EQ(e.w11, kWeights[(idx / 5) % 5]);
    EXPECT_EQ(e.w22, kWeights[idx % 5]);
    const int j = static_cast<int>(std::lround(std::log10(e.w11 / e.w3)));
    EXPECT_EQ(e.paper, PrintedByRatio(j)) << "printed data for W3 = " << e.w3 << " W11 = " << e.w11;
    EXPECT_NEAR(e.factor, ComputeTableEntry(e.w3, e.w11, e.w22), kClosedFormTol * e.factor);
  }
}

TEST(TableOne, FollowsTheClosedFormIndependentOfW22) {
  for (double w3 : kWeights) {
    for (double w11 : kWeights) {
      const double closed = 1.0 / std::sqrt(1.0 + std::pow(kPaperAlpha / kPaperK, 2) * w11 / w3);
      EXPECT_NEAR(DcGainReductionClosedForm(kPaperK, kPaperAlpha, w11, w3), closed, 1e-15);
      for (double w22 : kWeights) {
        EXPECT_NEAR(ComputeTableEntry(w3, w11, w22), closed, kClosedFormTol * closed)
            << "W3 = " << w3 << " W11 = " << w11 << " W22 = " << w22;
      }
    }
  }
}

TEST(DcGainReduction, ModelOneMatchesClosedFormForAnyMassDampingAndW22) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> log_u(-2.0, 2.0);
  for (int trial = 0; trial < 40; ++trial) {
    const double m = std::pow(10.0, log_u(rng)), k = std::pow(10.0, log_u(rng));
    const double c = 0.1 * std::pow(10.0, log_u(rng)), alpha = std::pow(10.0, log_u(rng));
    const double w11 = std::pow(10.0, log_u(rng)), w22 = std::pow(10.0, log_u(rng));
    const double w3 = std::pow(10.0, log_u(rng));
    const ModelOne model = MakeModelOne(m, k, c, alpha);
    const LqPreviewDesign d =
        DesignLqPreview(model.A, model.B, Eigen::Vector2d(w11, w22).asDiagonal().toDenseMatrix(),
                        Eigen::MatrixXd::Constant(1, 1, w3));
    const double factor = DcGainReduction(d, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0));
    const double closed = std::pow(1.0 + (alpha / k) * (alpha / k) * w11 / w3, -0.5);
    EXPECT_NEAR(factor, closed, 1e-9 * closed) << "trial " << trial;
  }
}

// The DC state of the preview loop is the static optimum min x'W1x + u'W3u s.t. A x + B u + f = 0
// (KKT of the steady costate equations): the property behind the closed form.
TEST(DcGainReduction, PreviewSteadyStateIsTheStaticOptimum) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const RandomLq lq = MakeRandomLq(4, 2, &rng);
    const LqPreviewDesign d = DesignLqPreview(lq.A, lq.B, lq.W1, lq.W3);
    const Eigen::Vector4d f = Eigen::Vector4d::Random();
    const Eigen::VectorXd x_ff = ClosedLoopTransfer(d, 0.0, true).real() * f;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(10, 10);
    kkt.block(0, 0, 4, 4) = lq.W1;
    kkt.block(4, 4, 2, 2) = lq.W3;
    kkt.block(0, 6, 4, 4) = lq.A.transpose();
    kkt.block(4, 6, 2, 4) = lq.B.transpose();
    kkt.block(6, 0, 4, 4) = lq.A;
    kkt.block(6, 4, 4, 2) = lq.B;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(10);
    rhs.tail(4) = -f;
    const Eigen::VectorXd sol = kkt.fullPivLu().solve(rhs);
    EXPECT_TRUE(MatrixNear(x_ff, sol.head(4), kStaticOptimumTol)) << "trial " << trial;
    // And LQR alone does not reach it (the test can fail).
    const Eigen::VectorXd x_lqr = ClosedLoopTransfer(d, 0.0, false).real() * f;
    EXPECT_GT((x_lqr - sol.head(4)).norm(), 1e-3 * sol.head(4).norm());
  }
}

TEST(DcGainReduction, DiscreteSteadyStateIsTheStaticOptimum) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 5; ++trial) {
    const RandomLq lq = MakeRandomLq(3, 1, &rng);
    const Eigen::MatrixXd Ad = 0.4 * lq.A;  // any Ad; the DARE stabilises it
    const LqPreviewDesign d = DesignDiscreteLqPreview(Ad, lq.B, lq.W1, lq.W3, 0.01);
    const Eigen::Vector3d f = Eigen::Vector3d::Random();
    const Eigen::VectorXd x_ff = ClosedLoopTransfer(d, 1.0, true).real() * f;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(7, 7);
    const Eigen::MatrixXd a_minus = Ad - Eigen::MatrixXd::Identity(3, 3);
    kkt.block(0, 0, 3, 3) = lq.W1;
    kkt.block(3, 3, 1, 1) = lq.W3;
    kkt.block(0, 4, 3, 3) = a_minus.transpose();
    kkt.block(3, 4, 1, 3) = lq.B.transpose();
    kkt.block(4, 0, 3, 3) = a_minus;
    kkt.block(4, 3, 3, 1) = lq.B;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(7);
    rhs.tail(3) = -f;
    const Eigen::VectorXd sol = kkt.fullPivLu().solve(rhs);
    EXPECT_TRUE(MatrixNear(x_ff, sol.head(3), kStaticOptimumTol)) << "trial " << trial;
  }
}

// ---------------------------------------------------------------------------------------------
// First-order problem, eqs. (47)-(52).

struct FirstOrder {
  double a, b, w1, w3;
};
const FirstOrder kFirstOrderCases[] = {
    {-0.7, 2.0, 3.0, 0.5}, {1.3, 2.0, 3.0, 0.5}, {-4.0, 0.3, 0.2, 2.0}, {0.2, -1.5, 1.0, 1.0}};

LqPreviewDesign DesignFirstOrder(const FirstOrder& p) {
  return DesignLqPreview(Eigen::MatrixXd::Constant(1, 1, p.a), Eigen::MatrixXd::Constant(1, 1, p.b),
                         Eigen::MatrixXd::Constant(1, 1, p.w1),
                         Eigen::MatrixXd::Constant(1, 1, p.w3));
}

TEST(FirstOrderProblem, GainsMatchEquation49) {
  for (const FirstOrder& p : kFirstOrderCases) {
    const LqPreviewDesign d = DesignFirstOrder(p);
    const double mu = -std::sqrt(p.a * p.a + p.b * p.b * p.w1 / p.w3);  // eq. 48b
    // eq. 49: u = ((mu - a) / b) x - ((mu - a) / (b mu)) f, and u = -K x + Kf_0 f.
    EXPECT_NEAR(d.lqr.K(0, 0), -(mu - p.a) / p.b, kFirstOrderTol * std::abs(mu));
    ASSERT_EQ(d.feedforward.size(), 1u);
    EXPECT_NEAR(d.feedforward[0](0, 0), -(mu - p.a) / (p.b * mu), kFirstOrderTol * std::abs(mu));
    EXPECT_NEAR(d.closed_loop(0, 0), mu, kFirstOrderTol * std::abs(mu));
  }
}

TEST(FirstOrderProblem, ClosedLoopTransfersMatchEquations50And52) {
  const cd points[] = {cd(0.0, 0.0), cd(0.0, 0.3), cd(0.0, 5.0), cd(-0.2, 1.0), cd(2.0, -1.0)};
  for (const FirstOrder& p : kFirstOrderCases) {
    const LqPreviewDesign d = DesignFirstOrder(p);
    const double mu = -std::sqrt(p.a * p.a + p.b * p.b * p.w1 / p.w3);
    for (const cd s : points) {
      // eq. 50 (the OCR prints alpha for a): X(s) = a / (mu (s - mu)) F(s).
      const cd with_ff = ClosedLoopTransfer(d, s, true)(0, 0);
      EXPECT_LT(std::abs(with_ff - p.a / (mu * (s - mu))), kFirstOrderTol) << "a = " << p.a;
      // eq. 52: LQR alone, X(s) = 1 / (s - mu) F(s).
      const cd lqr = ClosedLoopTransfer(d, s, false)(0, 0);
      EXPECT_LT(std::abs(lqr - 1.0 / (s - mu)), kFirstOrderTol) << "a = " << p.a;
    }
    // |a / mu| < 1: the feedforward always lowers the disturbance gain (text after eq. 52).
    EXPECT_LT(std::abs(ClosedLoopTransfer(d, 0.0, true)(0, 0)),
              std::abs(ClosedLoopTransfer(d, 0.0, false)(0, 0)));
  }
}

TEST(FirstOrderProblem, EigenvectorsMatchEquation48c) {
  for (const FirstOrder& p : kFirstOrderCases) {
    const Eigen::MatrixXd a1 = Eigen::MatrixXd::Constant(1, 1, p.a);
    const HamiltonianEigenbasis basis = ComputeHamiltonianEigenbasis(
        a1, Eigen::MatrixXd::Constant(1, 1, p.b), Eigen::MatrixXd::Constant(1, 1, p.w1),
        Eigen::MatrixXd::Constant(1, 1, p.w3));
    const double mu = -std::sqrt(p.a * p.a + p.b * p.b * p.w1 / p.w3);
    EXPECT_NEAR(basis.eigenvalues(0).real(), mu, kFirstOrderTol * std::abs(mu));
    EXPECT_NEAR(basis.eigenvalues(1).real(), -mu, kFirstOrderTol * std::abs(mu));
    // eq. 48c: columns [b^2; w3 (mu - a)] and [-b^2; w3 (mu + a)], up to scale: the 2 x 2
    // determinant of each column against the computed one vanishes.
    const Eigen::Vector2d c0(p.b * p.b, p.w3 * (mu - p.a)), c1(-p.b * p.b, p.w3 * (mu + p.a));
    const Eigen::MatrixXd X = basis.X.real();
    EXPECT_NEAR(X(0, 0) * c0(1) - X(1, 0) * c0(0), 0.0, kFirstOrderTol * c0.norm());
    EXPECT_NEAR(X(0, 1) * c1(1) - X(1, 1) * c1(0), 0.0, kFirstOrderTol * c1.norm());
    // eq. 48d (corrected: X21^(-1) = -(mu - a) / (2 b^2 mu)) for the unscaled eq. 48c matrix.
    Eigen::Matrix2d X48;
    X48 << c0, c1;
    Eigen::Matrix2d inv48;
    inv48 << (mu + p.a) / (2 * p.b * p.b * mu), 1.0 / (2 * p.w3 * mu),
        -(mu - p.a) / (2 * p.b * p.b * mu), 1.0 / (2 * p.w3 * mu);
    EXPECT_TRUE(MatrixNear(X48.inverse(), inv48, kFirstOrderTol));
  }
}

// ---------------------------------------------------------------------------------------------
// Eigenvector method and the identities of eqs. (21)-(44).

TEST(EigenvectorMethod, IdentitiesOfEquations21To44HoldOnARandomSystem) {
  std::mt19937_64 rng(3);
  const RandomLq lq = MakeRandomLq(4, 2, &rng);
  const Eigen::Index n = 4;
  const LqPreviewDesign d = DesignLqPreview(lq.A, lq.B, lq.W1, lq.W3);
  const HamiltonianEigenbasis basis = ComputeHamiltonianEigenbasis(lq.A, lq.B, lq.W1, lq.W3);
  const Eigen::MatrixXcd& X = basis.X;
  const Eigen::MatrixXcd Xi = X.inverse();
  const Eigen::MatrixXcd X11 = X.topLeftCorner(n, n), X12 = X.topRightCorner(n, n);
  const Eigen::MatrixXcd X21 = X.bottomLeftCorner(n, n), X22 = X.bottomRightCorner(n, n);
  const Eigen::MatrixXcd Xi21 = Xi.bottomLeftCorner(n, n), Xi22 = Xi.bottomRightCorner(n, n);
  const Eigen::VectorXcd lambda = basis.eigenvalues.head(n);
  const Eigen::MatrixXcd L = lambda.asDiagonal(), Linv = lambda.cwiseInverse().asDiagonal();
  const Eigen::MatrixXcd P = d.lqr.X.cast<cd>();
  const Eigen::MatrixXcd Abar = d.closed_loop.cast<cd>();
  const Eigen::MatrixXcd W3invBt = lq.W3.llt().solve(lq.B.transpose()).cast<cd>();

  // eq. 21: X^-1 Ahat X = diag(Lambda, -Lambda), Ahat = [A, B W3^-1 B'; W1, -A'] (eq. 17b).
  Eigen::MatrixXd Ahat(2 * n, 2 * n);
  Ahat << lq.A, lq.B * lq.W3.llt().solve(lq.B.transpose()), lq.W1, -lq.A.transpose();
  Eigen::VectorXcd pm(2 * n);
  pm << lambda, -lambda;
  const double scale = Ahat.norm();
  EXPECT_TRUE(MatrixNear(Xi * Ahat.cast<cd>() * X / scale,
                         Eigen::MatrixXcd(pm.asDiagonal()) / scale, kEigenIdentityTol));
  EXPECT_TRUE((lambda.real().array() < 0).all());
  // eq. 32: P = -X21 X11^-1.
  EXPECT_TRUE(MatrixNear(-X21 * X11.inverse(), P, kEigenIdentityTol * P.norm()));
  // eq. 29b's partition inverse (corrected): X22^(-1)^-1 = X22 - X21 X11^-1 X12.
  EXPECT_TRUE(MatrixNear(Xi22.inverse(), X22 - X21 * X11.inverse() * X12, kEigenIdentityTol));
  // eq. 37: X21^(-1) = X22^(-1) P.
  EXPECT_TRUE(MatrixNear(Xi21, Xi22 * P, kEigenIdentityTol * P.norm()));
  // eq. 39: X22^(-1)^-1 Lambda^-1 X22^(-1) = Abar^-T.
  const Eigen::MatrixXcd abar_inv_t = Abar.inverse().transpose();
  EXPECT_TRUE(MatrixNear(Xi22.inverse() * Linv * Xi22, abar_inv_t, kEigenIdentityTol));
  // eq. 42: Abar = X11 Lambda X11^-1.
  EXPECT_TRUE(MatrixNear(X11 * L * X11.inverse(), Abar, kEigenIdentityTol * Abar.norm()));
  // eqs. 36 / 41 / 43 / 44 give the same proportional gain; eq. 44 with the sign corrected:
  // Kf_0 = -W3^-1 B' (X21 Lambda^-1 X11^-1)'.
  const Eigen::MatrixXcd kf0 = d.feedforward[0].cast<cd>();
  const double kscale = d.feedforward[0].norm();
  EXPECT_TRUE(MatrixNear(W3invBt * Xi22.inverse() * Linv * Xi21, kf0, kEigenIdentityTol * kscale));
  EXPECT_TRUE(MatrixNear(W3invBt * abar_inv_t * P, kf0, kEigenIdentityTol * kscale));
  EXPECT_TRUE(MatrixNear(W3invBt * (X11 * Linv * X11.inverse()).transpose() * P, kf0,
                         kEigenIdentityTol * kscale));
  EXPECT_TRUE(MatrixNear(-W3invBt * (X21 * Linv * X11.inverse()).transpose(), kf0,
                         kEigenIdentityTol * kscale));
  // eq. 46c: H = -B W3^-1 (Abar^-1 B)' P = -B Kf_0.
  const Eigen::MatrixXcd H = -lq.B.cast<cd>() * lq.W3.inverse().cast<cd>() *
                             (Abar.inverse() * lq.B.cast<cd>()).transpose() * P;
  EXPECT_TRUE(MatrixNear(H, -lq.B.cast<cd>() * kf0, kEigenIdentityTol * kscale));
}

TEST(EigenvectorMethod, MatchesTheSchurSolution) {
  std::mt19937_64 rng(5);
  for (int n : {1, 2, 3, 5, 6}) {
    for (int m : {1, 2}) {
      const RandomLq lq = MakeRandomLq(n, m, &rng);
      const LqPreviewDesign d = DesignLqPreview(lq.A, lq.B, lq.W1, lq.W3);
      ASSERT_EQ(d.eigenvector_P.rows(), n) << "n = " << n;
      EXPECT_LT(d.eigenvector_relative_difference, kEigenvectorPTol) << "n = " << n << " m = " << m;
      EXPECT_TRUE(MatrixNear(RiccatiByEigenvectors(lq.A, lq.B, lq.W1, lq.W3), d.lqr.X,
                             kEigenvectorPTol * d.lqr.X.norm()));
    }
  }
  // The paper's model 1 at a Table I weight.
  const ModelOne model = MakeModelOne(kPaperMass, kPaperK, kPaperC, kPaperAlpha);
  const LqPreviewDesign d = DesignLqPreview(model.A, model.B, Eigen::Matrix2d::Identity(),
                                            Eigen::MatrixXd::Constant(1, 1, 0.1));
  EXPECT_LT(d.eigenvector_relative_difference, kEigenvectorPTol);
}

TEST(EigenvectorMethod, DefectiveHamiltonianGivesNaNWhileTheDesignStillHolds) {
  // Double integrator with W1 = diag(1, 2), W3 = 1: the closed loop s^2 + 2 s + 1 is critically
  // damped, a Jordan block at -1, so the eigenvectors of eq. 21 do not span the stable subspace.
  Eigen::Matrix2d A;
  A << 0.0, 1.0, 0.0, 0.0;
  const Eigen::Vector2d B(0.0, 1.0);
  const Eigen::Matrix2d W1 = Eigen::Vector2d(1.0, 2.0).asDiagonal();
  const LqPreviewDesign d = DesignLqPreview(A, B, W1, Eigen::MatrixXd::Ones(1, 1));
  EXPECT_TRUE(
      MatrixNear(d.lqr.K, Eigen::RowVector2d(1.0, 2.0), 1e-10));  // [sqrt q1, sqrt(q2 + 2 sqrt q1)]
  EXPECT_EQ(d.eigenvector_P.size(), 0);
  EXPECT_TRUE(std::isnan(d.eigenvector_relative_difference));
  ExpectErrorNaming([&] { RiccatiByEigenvectors(A, B, W1, Eigen::MatrixXd::Ones(1, 1)); },
                    ErrorKind::kNumerical, "repeated eigenvalues");
  // Slightly off critical damping the method works again.
  const Eigen::Matrix2d W1b = Eigen::Vector2d(1.0, 2.1).asDiagonal();
  const LqPreviewDesign e = DesignLqPreview(A, B, W1b, Eigen::MatrixXd::Ones(1, 1));
  EXPECT_LT(e.eigenvector_relative_difference, kEigenvectorPTol);
}

// ---------------------------------------------------------------------------------------------
// The preview series (eq. 35).

// The random 4-state, 2-input problem both series tests use, designed with 60 preview terms.
struct SeriesCase {
  RandomLq lq;
  LqPreviewDesign d;
};

SeriesCase SixtyTermSeries() {
  std::mt19937_64 rng(9);
  SeriesCase c{MakeRandomLq(4, 2, &rng), {}};
  LqPreviewOptions options;
  options.derivatives = 60;
  c.d = DesignLqPreview(c.lq.A, c.lq.B, c.lq.W1, c.lq.W3, options);
  return c;
}

TEST(PreviewSeries, ConvergesToTheExactGainForADwindlingExponential) {
  const SeriesCase c = SixtyTermSeries();
  const RandomLq& lq = c.lq;
  const LqPreviewDesign& d = c.d;
  ASSERT_EQ(d.feedforward.size(), 61u);
  const double slowest = MinAbsEigenvalue(d.closed_loop);
  const double sigma = -0.4 * slowest;
  const Eigen::MatrixXd exact = ExactExponentialGain(d, sigma);
  Eigen::MatrixXd partial = Eigen::MatrixXd::Zero(2, 4);
  std::vector<double> error;
  for (int r = 0; r <= 60; ++r) {
    partial += std::pow(sigma, r) * d.feedforward[r];
    error.push_back((partial - exact).norm() / exact.norm());
  }
  EXPECT_GT(error[0], 1e-3);  // the proportional term alone is not exact
  EXPECT_LT(error[10], 1e-2 * error[0]);
  EXPECT_LT(error[60], kSeriesTol);
  // Kf_0 is eq. 41.
  const Eigen::MatrixXd kf0 =
      lq.W3.llt().solve(lq.B.transpose()) * d.closed_loop.transpose().inverse() * d.lqr.X;
  EXPECT_TRUE(MatrixNear(d.feedforward[0], kf0, 1e-12 * kf0.norm()));
}

TEST(PreviewSeries, DivergesWhenTheDisturbanceIsFasterThanTheSlowestPole) {
  const LqPreviewDesign d = SixtyTermSeries().d;
  const double sigma = -1.5 * MinAbsEigenvalue(d.closed_loop);
  const Eigen::MatrixXd exact = ExactExponentialGain(d, sigma);
  Eigen::MatrixXd partial = Eigen::MatrixXd::Zero(2, 4);
  for (int r = 0; r <= 60; ++r) partial += std::pow(sigma, r) * d.feedforward[r];
  EXPECT_GT((partial - exact).norm(), exact.norm());
}

// ---------------------------------------------------------------------------------------------
// Time domain: the cost J of preview + LQR vs LQR alone (x0 = 0, dwindling f).

TEST(PreviewCost, QuadratureMatchesTheLyapunovCost) {
  const LqPreviewDesign d = DesignFirstOrder({-1.0, 1.0, 1.0, 1.0});
  const AugmentedLoop loop = MakeAugmentedLoop(d, d.feedforward[0], Eigen::MatrixXd::Ones(1, 1),
                                               Eigen::MatrixXd::Constant(1, 1, -0.3));
  const Eigen::Vector2d z0(0.0, 1.0);
  const double exact = CostByLyapunov(loop, z0);
  EXPECT_NEAR(CostByQuadrature(loop, z0), exact, kQuadratureTol * exact);
}

// First-order problem, x0 = 0, f = e^{sigma t} (lambda = -sigma > 0, m = -mu > |a|). With
// x = c (e^{sigma t} - e^{mu t}) / (sigma - mu) (c = 1 for LQR, a / mu with preview):
//   J_L  = (w3/b^2) (a + m) / (2 lambda (lambda + m))
//   J_ff = (w3/b^2) (a + m) / (2 lambda m^2) ((a + m)/2 - a m / (lambda + m))
//   J_L - J_ff = (w3/b^2) (a + m)^2 (m - lambda) / (4 lambda m^2 (lambda + m)),
// so preview beats LQR exactly when the disturbance decays slower than the closed loop,
// lambda < |mu|, whatever the sign of a. (The paper's claim after eq. 52, "for arbitrary
// dwindling f if a < 0", does not hold for lambda > |mu|.)
TEST(PreviewCost, FirstOrderPreviewBeatsLqrExactlyWhenTheDisturbanceIsSlowerThanTheLoop) {
  for (const FirstOrder& p : kFirstOrderCases) {
    const LqPreviewDesign d = DesignFirstOrder(p);
    const double m = std::sqrt(p.a * p.a + p.b * p.b * p.w1 / p.w3);
    const double scale = p.w3 / (p.b * p.b);
    const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(1, 1), F = Eigen::MatrixXd::Ones(1, 1);
    for (double ratio : {0.02, 0.3, 0.9, 1.1, 2.0, 6.0}) {
      const double lambda = ratio * m;
      const Eigen::MatrixXd S = Eigen::MatrixXd::Constant(1, 1, -lambda);
      const Eigen::Vector2d z0(0.0, 1.0);
      const double j_lqr = CostByQuadrature(MakeAugmentedLoop(d, zero, F, S), z0);
      const double j_ff = CostByQuadrature(MakeAugmentedLoop(d, d.feedforward[0], F, S), z0);
      const double j_opt =
          CostByQuadrature(MakeAugmentedLoop(d, ExactExponentialGain(d, -lambda), F, S), z0);
      const double j_lqr_closed = scale * (p.a + m) / (2 * lambda * (lambda + m));
      const double j_ff_closed =
          scale * (p.a + m) / (2 * lambda * m * m) * ((p.a + m) / 2 - p.a * m / (lambda + m));
      EXPECT_NEAR(j_lqr, j_lqr_closed, kQuadratureTol * j_lqr_closed);
      EXPECT_NEAR(j_ff, j_ff_closed, kQuadratureTol * j_ff_closed);
      EXPECT_EQ(j_ff < j_lqr, ratio < 1.0) << "a = " << p.a << " lambda / |mu| = " << ratio;
      EXPECT_LE(j_opt, std::min(j_ff, j_lqr) * (1 + kQuadratureTol)) << "a = " << p.a;
    }
    // A slow damped oscillation, f = e^{-0.05 m t} cos(0.2 m t): xi' = S xi, f = xi_1.
    Eigen::Matrix2d S;
    S << -0.05 * m, -0.2 * m, 0.2 * m, -0.05 * m;
    const Eigen::MatrixXd F2 = Eigen::RowVector2d(1.0, 0.0);
    const Eigen::Vector3d z0(0.0, 1.0, 0.0);
    const double j_lqr = CostByQuadrature(MakeAugmentedLoop(d, zero, F2, S), z0);
    const double j_ff = CostByQuadrature(MakeAugmentedLoop(d, d.feedforward[0], F2, S), z0);
    EXPECT_LT(j_ff, j_lqr) << "a = " << p.a << " damped cosine";
  }
}

TEST(PreviewCost, ExactExponentialGainIsStationaryAndPreviewBeatsLqrOnASlowDisturbance) {
  std::mt19937_64 rng(21);
  const RandomLq lq = MakeRandomLq(3, 2, &rng);
  const LqPreviewDesign d = DesignLqPreview(lq.A, lq.B, lq.W1, lq.W3);
  const double sigma = -0.2 * MinAbsEigenvalue(d.closed_loop);
  const Eigen::MatrixXd F = Eigen::Vector3d(1.0, -0.5, 0.25);
  const Eigen::MatrixXd S = Eigen::MatrixXd::Constant(1, 1, sigma);
  Eigen::Vector4d z0(0, 0, 0, 1);
  const Eigen::MatrixXd opt = ExactExponentialGain(d, sigma);
  const double j_opt = CostByQuadrature(MakeAugmentedLoop(d, opt, F, S), z0);
  const double j_ff = CostByQuadrature(MakeAugmentedLoop(d, d.feedforward[0], F, S), z0);
  const double j_lqr =
      CostByQuadrature(MakeAugmentedLoop(d, Eigen::MatrixXd::Zero(2, 3), F, S), z0);
  EXPECT_LT(j_ff, j_lqr);
  EXPECT_LT(j_opt, j_ff);
  // Stationarity of J in the feedforward gain at the exact gain: J(G* + e) ~ J(G* - e).
  const Eigen::MatrixXd delta = 0.05 * opt.norm() * Eigen::MatrixXd::Random(2, 3);
  const double j_plus = CostByQuadrature(MakeAugmentedLoop(d, opt + delta, F, S), z0);
  const double j_minus = CostByQuadrature(MakeAugmentedLoop(d, opt - delta, F, S), z0);
  EXPECT_GT(j_plus, j_opt);
  EXPECT_GT(j_minus, j_opt);
  EXPECT_LT(std::abs(j_plus - j_minus), 1e-5 * (j_plus - j_opt));
}

// ---------------------------------------------------------------------------------------------
// Discrete design.

TEST(DiscretePreview, GainsTendToTheContinuousOnesAsDtShrinks) {
  std::mt19937_64 rng(17);
  const RandomLq lq = MakeRandomLq(3, 1, &rng);
  const LqPreviewDesign c = DesignLqPreview(lq.A, lq.B, lq.W1, lq.W3);
  std::vector<double> k_error, kf_error;
  for (double dt : {1e-2, 1e-3, 1e-4}) {
    // ZOH of [B, I]: Bd and Gamma = int_0^dt e^{A s} ds, the per-sample forcing f_k = Gamma f.
    StateSpace ss;
    ss.A = lq.A;
    ss.B.resize(3, 4);
    ss.B << lq.B, Eigen::Matrix3d::Identity();
    ss.C = Eigen::MatrixXd::Zero(1, 3);
    ss.D = Eigen::MatrixXd::Zero(1, 4);
    const StateSpace sd = DiscretizeZoh(ss, dt);
    const Eigen::MatrixXd Bd = sd.B.leftCols(1), gamma = sd.B.rightCols(3);
    const LqPreviewDesign d = DesignDiscreteLqPreview(sd.A, Bd, lq.W1 * dt, lq.W3 * dt, dt);
    EXPECT_TRUE(d.discrete);
    EXPECT_EQ(d.dt, dt);
    k_error.push_back((d.lqr.K - c.lqr.K).norm() / c.lqr.K.norm());
    kf_error.push_back((d.feedforward[0] * gamma - c.feedforward[0]).norm() /
                       c.feedforward[0].norm());
  }
  for (std::size_t i = 1; i < kf_error.size(); ++i) {
    EXPECT_LT(kf_error[i], 0.2 * kf_error[i - 1]) << "first order in dt";
    EXPECT_LT(k_error[i], 0.2 * k_error[i - 1]);
  }
  EXPECT_LT(kf_error.back(), 1e-3);
  EXPECT_LT(k_error.back(), 1e-3);
}

TEST(DiscretePreview, ProportionalGainIsTheFixedPointOfTheCostateRecursion) {
  // g_k = Abar' (P f + g_{k+1}) for constant f, iterated backwards from g = 0, and
  // u_ff = -(R + B'PB)^-1 B' (P f + g).
  std::mt19937_64 rng(19);
  const RandomLq lq = MakeRandomLq(3, 2, &rng);
  const LqPreviewDesign d = DesignDiscreteLqPreview(0.5 * lq.A, lq.B, lq.W1, lq.W3, 0.1);
  const Eigen::Vector3d f(0.3, -1.0, 2.0);
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2000; ++k) g = d.closed_loop.transpose() * (d.lqr.X * f + g);
  const Eigen::MatrixXd gram = lq.W3 + lq.B.transpose() * d.lqr.X * lq.B;
  const Eigen::VectorXd u_ff = -gram.llt().solve(lq.B.transpose() * (d.lqr.X * f + g));
  EXPECT_TRUE(MatrixNear(d.feedforward[0] * f, u_ff, 1e-10 * u_ff.norm()));
}

// ---------------------------------------------------------------------------------------------
// Transmissibility.

TEST(Transmissibility, CurvesMatchDirectEvaluationOnModelOne) {
  const double m = 45.36, k = 4.378, c = 0.0091, alpha = 22.24;
  const ModelOne model = MakeModelOne(m, k, c, alpha);
  const LqPreviewDesign d =
      DesignLqPreview(model.A, model.B, Eigen::Vector2d(10.0, 1.0).asDiagonal().toDenseMatrix(),
                      Eigen::MatrixXd::Constant(1, 1, 0.1));
  const Eigen::Vector2d E(0.0, 1.0);
  const Eigen::Vector3d poly(k / m, c / m, 0.0);  // w = (k D + c s D) / m
  const Eigen::RowVector2d row(1.0, 0.0);
  const TransmissibilityCurve curve = ComputeTransmissibility(d, E, poly, row, 0.0, 1e-4, 10.0, 50);
  ASSERT_EQ(curve.frequency_hz.size(), 50);
  EXPECT_NEAR(curve.frequency_hz(0), 1e-4, 1e-18);
  EXPECT_NEAR(curve.frequency_hz(49), 10.0, 1e-12);
  for (int i = 0; i < 50; ++i) {
    const cd s(0.0, 2 * testing::kPi * curve.frequency_hz(i));
    // Open loop: the classic transmissibility (k + c s) / (m s^2 + c s + k).
    EXPECT_NEAR(curve.open_loop(i), std::abs((k + c * s) / (m * s * s + c * s + k)),
                kTransferTol * curve.open_loop(i));
    const Eigen::Matrix2cd resolvent =
        (s * Eigen::Matrix2cd::Identity() - d.closed_loop.cast<cd>()).inverse();
    const cd w = (k + c * s) / m;
    const cd lqr = (row.cast<cd>() * resolvent * E.cast<cd>())(0, 0) * w;
    const Eigen::Vector2cd ff_input =
        E.cast<cd>() + model.B.cast<cd>() * (d.feedforward[0] * E)(0, 0);
    const cd lqr_ff = (row.cast<cd>() * resolvent * ff_input)(0, 0) * w;
    EXPECT_NEAR(curve.lqr(i), std::abs(lqr), kTransferTol * std::abs(lqr));
    EXPECT_NEAR(curve.lqr_ff(i), std::abs(lqr_ff), kTransferTol * std::abs(lqr_ff));
  }
  // At the lowest frequency the ratio is the DC gain reduction.
  EXPECT_NEAR(curve.lqr_ff(0) / curve.lqr(0), DcGainReduction(d, E, row), 1e-6);
}

TEST(Transmissibility, DiscreteCurveApproachesTheContinuousOneWellBelowNyquist) {
  const ModelOne model = MakeModelOne(1.0, 1.0, 0.01, 1.0);
  const Eigen::Matrix2d W1 = Eigen::Vector2d(10.0, 1.0).asDiagonal();
  const Eigen::MatrixXd W3 = Eigen::MatrixXd::Constant(1, 1, 0.1);
  const LqPreviewDesign c = DesignLqPreview(model.A, model.B, W1, W3);
  const double dt = 1e-3;
  StateSpace ss;
  ss.A = model.A;
  ss.B.resize(2, 2);
  ss.B << model.B, Eigen::Vector2d(0.0, 1.0);
  ss.C = Eigen::MatrixXd::Zero(1, 2);
  ss.D = Eigen::MatrixXd::Zero(1, 2);
  const StateSpace sd = DiscretizeZoh(ss, dt);
  const LqPreviewDesign d = DesignDiscreteLqPreview(sd.A, sd.B.leftCols(1), W1 * dt, W3 * dt, dt);
  const Eigen::Vector3d poly(1.0, 0.01, 0.0);
  const Eigen::RowVector2d row(1.0, 0.0);
  const TransmissibilityCurve tc =
      ComputeTransmissibility(c, Eigen::Vector2d(0.0, 1.0), poly, row, 0.0, 1e-3, 1.0, 20);
  const TransmissibilityCurve td =
      ComputeTransmissibility(d, sd.B.col(1), poly, row, 0.0, 1e-3, 1.0, 20);
  for (int i = 0; i < 20; ++i) {
    EXPECT_NEAR(td.open_loop(i), tc.open_loop(i), 1e-2 * tc.open_loop(i));
    EXPECT_NEAR(td.lqr(i), tc.lqr(i), 1e-2 * tc.lqr(i));
    EXPECT_NEAR(td.lqr_ff(i), tc.lqr_ff(i), 1e-2 * tc.lqr_ff(i));
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input.

TEST(LqPreviewInput, BadShapesAndOptionsAreUsageErrorsNamingTheCulprit) {
  const Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  const Eigen::Vector2d B(0.0, 1.0);
  const Eigen::Matrix2d W1 = Eigen::Matrix2d::Identity();
  const Eigen::MatrixXd W3 = Eigen::MatrixXd::Ones(1, 1);
  ExpectErrorNaming([&] { DesignLqPreview(A, B, Eigen::Matrix3d::Identity(), W3); },
                    ErrorKind::kUsage, "W1");
  ExpectErrorNaming([&] { DesignLqPreview(A, Eigen::Vector3d::Ones(), W1, W3); }, ErrorKind::kUsage,
                    "B");
  ExpectErrorNaming([&] { DesignLqPreview(A, B, W1, Eigen::Matrix2d::Identity()); },
                    ErrorKind::kUsage, "W3");
  ExpectErrorNaming([&] { DesignLqPreview(A, B, W1, -W3); }, ErrorKind::kUsage, "W3");
  ExpectErrorNaming([&] { DesignLqPreview(Eigen::MatrixXd::Ones(2, 3), B, W1, W3); },
                    ErrorKind::kUsage, "A");
  LqPreviewOptions negative;
  negative.derivatives = -1;
  ExpectErrorNaming([&] { DesignLqPreview(A, B, W1, W3, negative); }, ErrorKind::kUsage,
                    "derivatives");
  LqPreviewOptions one;
  one.derivatives = 1;
  ExpectErrorNaming([&] { DesignDiscreteLqPreview(0.5 * A, B, W1, W3, 0.01, one); },
                    ErrorKind::kUsage, "derivatives");
  ExpectErrorNaming([&] { DesignDiscreteLqPreview(0.5 * A, B, W1, W3, 0.0); }, ErrorKind::kUsage,
                    "dt");
  ExpectErrorNaming(
      [&] { DesignDiscreteLqPreview(0.5 * A, B, W1, Eigen::Matrix2d::Identity(), 0.01); },
      ErrorKind::kUsage, "R");
  std::string why;
  EXPECT_FALSE(negative.IsValid(&why));
  EXPECT_NE(why.find("derivatives"), std::string::npos);
  EXPECT_TRUE(LqPreviewOptions{}.IsValid(&why));
}

TEST(LqPreviewInput, BadTransmissibilityArgumentsAreUsageErrors) {
  const ModelOne model = MakeModelOne(1.0, 1.0, 0.01, 1.0);
  const LqPreviewDesign d =
      DesignLqPreview(model.A, model.B, Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Ones(1, 1));
  const Eigen::Vector2d E(0.0, 1.0);
  const Eigen::Vector3d poly(1.0, 0.0, 0.0);
  const Eigen::RowVector2d row(1.0, 0.0);
  ExpectErrorNaming(
      [&] { ComputeTransmissibility(d, Eigen::Vector3d::Ones(), poly, row, 0, 1, 2, 5); },
      ErrorKind::kUsage, "E");
  ExpectErrorNaming(
      [&] { ComputeTransmissibility(d, E, poly, Eigen::RowVector3d::Ones(), 0, 1, 2, 5); },
      ErrorKind::kUsage, "row");
  ExpectErrorNaming([&] { ComputeTransmissibility(d, E, poly, row, 0, 0.0, 2, 5); },
                    ErrorKind::kUsage, "f_lo");
  ExpectErrorNaming([&] { ComputeTransmissibility(d, E, poly, row, 0, 1, 2, 1); },
                    ErrorKind::kUsage, "points");
  ExpectErrorNaming([&] { DcGainReduction(d, Eigen::Vector3d::Ones(), row); }, ErrorKind::kUsage,
                    "e and row");
}

TEST(LqPreviewInput, NotStabilisableIsANumericalError) {
  // The unstable second state is not reachable from u.
  Eigen::Matrix2d A;
  A << -1.0, 0.0, 0.0, 1.0;
  const Eigen::Vector2d B(1.0, 0.0);
  EXPECT_THROW(
      {
        try {
          DesignLqPreview(A, B, Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Ones(1, 1));
        } catch (const Error& e) {
          EXPECT_EQ(e.kind(), ErrorKind::kNumerical) << e.what();
          throw;
        }
      },
      Error);
}

}  // namespace
}  // namespace vibiso
