#include "vibiso/control/adaptive/rls.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;
using testing::RandomNormal;

// The recursion and the normal equations are two exact routes to one minimiser; they differ by
// rounding of a well-conditioned 6-parameter problem over 60 updates.
constexpr double kRlsBatchTol = 1e-9;
// Symmetrisation copies the average into both triangles: equal to the last bit.
constexpr double kSymmetryTol = 0.0;

// Minimiser of sum lambda^(K-1-i) |z_i - H_i theta|^2 + lambda^K theta^T theta / delta (the
// cost of rls.h after K updates; lambda and delta from `options`), by the normal equations.
Eigen::VectorXd BatchWeighted(const std::vector<Eigen::MatrixXd>& hs,
                              const std::vector<Eigen::VectorXd>& zs, const RlsOptions& options) {
  const double lambda = options.forgetting, delta = options.initial_covariance;
  const Eigen::Index n = hs[0].cols();
  const int count = static_cast<int>(hs.size());
  Eigen::MatrixXd info = Eigen::MatrixXd::Identity(n, n) * (std::pow(lambda, count) / delta);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < count; ++i) {
    const double w = std::pow(lambda, count - 1 - i);
    info += w * hs[i].transpose() * hs[i];
    rhs += w * hs[i].transpose() * zs[i];
  }
  return info.ldlt().solve(rhs);
}

TEST(Rls, MatchesBatchWeightedLeastSquares) {
  std::mt19937_64 rng(7);
  const Eigen::Index n = 6, q = 3;
  const RlsOptions options{0.93, 10.0, 0.0};  // forgetting, initial covariance, regularization
  Rls rls(n, q, options);
  const Eigen::VectorXd truth = RandomNormal(n, 1, rng);
  std::vector<Eigen::MatrixXd> hs;
  std::vector<Eigen::VectorXd> zs;
  for (int k = 0; k < 60; ++k) {
    hs.push_back(RandomNormal(q, n, rng));
    zs.push_back(hs.back() * truth + 0.1 * RandomNormal(q, 1, rng));
    rls.Update(hs.back(), zs.back());
  }
  EXPECT_TRUE(testing::MatrixNear(rls.theta(), BatchWeighted(hs, zs, options), kRlsBatchTol));
}

TEST(Rls, MatchesBatchAfterFewerRowsThanParameters) {
  // Underdetermined (2 updates x 2 rows < 6 parameters): the prior decides the rest.
  std::mt19937_64 rng(8);
  const RlsOptions options{0.9, 0.5, 0.0};
  Rls rls(6, 2, options);
  std::vector<Eigen::MatrixXd> hs;
  std::vector<Eigen::VectorXd> zs;
  for (int k = 0; k < 2; ++k) {
    hs.push_back(RandomNormal(2, 6, rng));
    zs.push_back(RandomNormal(2, 1, rng));
    rls.Update(hs.back(), zs.back());
  }
  EXPECT_TRUE(testing::MatrixNear(rls.theta(), BatchWeighted(hs, zs, options), kRlsBatchTol));
}

TEST(Rls, RidgeMatchesBatchWithItsPseudoMeasurements) {
  std::mt19937_64 rng(9);
  const Eigen::Index n = 4, q = 2;
  const RlsOptions options{0.95, 2.0, 3.0};
  Rls rls(n, q, options);
  const double w = 3.0 * n * (1.0 - 0.95) / 2.0;
  // The batch form of one sample: its rows, then the ridge row sqrt(w) e_j^T theta = 0, both
  // forgotten by later samples (the ridge row after the sample's own forgetting).
  Eigen::MatrixXd info = Eigen::MatrixXd::Identity(n, n) / 2.0;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < 30; ++k) {
    const Eigen::MatrixXd h = RandomNormal(q, n, rng);
    const Eigen::VectorXd z = RandomNormal(q, 1, rng);
    rls.Update(h, z);
    info = 0.95 * info + h.transpose() * h;
    rhs = 0.95 * rhs + h.transpose() * z;
    info(k % n, k % n) += w;
  }
  EXPECT_TRUE(testing::MatrixNear(rls.theta(), info.ldlt().solve(rhs), kRlsBatchTol));
}

TEST(Rls, AutomaticInitialCovarianceFollowsTheFirstRegressorsPower) {
  std::mt19937_64 rng(10);
  RlsOptions options{0.99, 0.0, 0.0};
  options.automatic_gain = 30.0;
  Rls rls(5, 3, options);
  EXPECT_FALSE(rls.initialized());
  rls.Update(Eigen::MatrixXd::Zero(3, 5),
             Eigen::VectorXd::Ones(3));  // skipped: nothing to scale by
  EXPECT_FALSE(rls.initialized());
  EXPECT_EQ(rls.updates(), 0);
  const Eigen::MatrixXd h = 1e-3 * RandomNormal(3, 5, rng);
  rls.Update(h, Eigen::VectorXd::Ones(3));
  ASSERT_TRUE(rls.initialized());
  EXPECT_DOUBLE_EQ(rls.initial_covariance(), 30.0 * 3.0 / h.squaredNorm());
}

TEST(Rls, CovarianceStaysExactlySymmetric) {
  std::mt19937_64 rng(11);
  Rls rls(8, 3, RlsOptions{0.97, 1.0, 0.1});
  for (int k = 0; k < 200; ++k) rls.Update(RandomNormal(3, 8, rng), RandomNormal(3, 1, rng));
  const Eigen::MatrixXd& p = rls.covariance();
  EXPECT_LE((p - p.transpose()).cwiseAbs().maxCoeff(), kSymmetryTol);
}

TEST(Rls, RidgeBoundsTheCovarianceOfAnUnexcitedDirection) {
  // Only theta_0 is ever measured: without a ridge P_11 grows as lambda^-k (here 0.95^-400 ~
  // 8e8); with ridge r it stays below delta / r (rls.h).
  RlsOptions plain{0.95, 1.0, 0.0};
  RlsOptions ridge{0.95, 1.0, 0.5};
  Rls a(2, 1, plain), b(2, 1, ridge);
  Eigen::MatrixXd h(1, 2);
  h << 1.0, 0.0;
  for (int k = 0; k < 400; ++k) {
    a.Update(h, Eigen::VectorXd::Ones(1));
    b.Update(h, Eigen::VectorXd::Ones(1));
  }
  EXPECT_GT(a.covariance()(1, 1), 1e8);
  // delta / r, allowing for the decay between two ridge rows of that coordinate (n = 2 samples).
  EXPECT_LE(b.covariance()(1, 1), 1.0 / (0.5 * 0.95 * 0.95));
  // The excited coordinate's bias is about r / (delta x its information 1 / (1 - lambda)) =
  // 0.5 / 20 = 2.5 %.
  EXPECT_NEAR(b.theta()(0), 1.0, 0.03);
}

TEST(Rls, RejectsForgettingOutsideTheUnitInterval) {
  ExpectErrorNaming(
      [&] {
        Rls rls(2, 1, RlsOptions{1.5, 0.0, 0.0}, "sincos.rls.");
      },
      ErrorKind::kUsage, "sincos.rls.forgetting");
}

}  // namespace
}  // namespace vibiso
