#include "vibiso/control/adaptive/disturbance_effect_filter.h"

#include <gtest/gtest.h>

#include <random>
#include <unsupported/Eigen/KroneckerProduct>

#include "clear_box_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/disturbance_free.h"

namespace vibiso {
namespace {

using testing::RandomNormal;

// Streaming and batch forms evaluate the same sums in a different order: rounding only.
constexpr double kStreamingBatchTol = 1e-12;
// eta of an exact model does not depend on u: only rounding of signals of size ~10.
constexpr double kExactModelTol = 1e-11;

ArxModel RandomArx(int p, Eigen::Index q, Eigen::Index m, std::mt19937_64* rng) {
  ArxModel model;
  for (int i = 0; i < p; ++i) {
    model.alpha.push_back(0.2 * RandomNormal(q, q, *rng));
    model.beta.push_back(RandomNormal(q, m, *rng));
  }
  model.dt = 1e-3;
  return model;
}

TEST(DisturbanceEffectFilter, EqualsTheBatchDisturbanceEffect) {
  std::mt19937_64 rng(21);
  const ArxModel model = RandomArx(4, 3, 2, &rng);
  const Eigen::MatrixXd y = RandomNormal(300, 3, rng), u = RandomNormal(300, 2, rng);
  const Eigen::MatrixXd batch = DisturbanceEffect(model, y, u);  // rows k = p .. N-1
  DisturbanceEffectFilter filter(model);
  Eigen::MatrixXd streamed(300, 3);
  Eigen::VectorXd eta(3);
  for (Eigen::Index k = 0; k < 300; ++k) {
    EXPECT_EQ(filter.valid(), k >= 4);
    filter.Step(y.row(k).transpose(), u.row(k).transpose(), eta);
    streamed.row(k) = eta.transpose();
  }
  EXPECT_TRUE(testing::MatrixNear(streamed.bottomRows(296), batch, kStreamingBatchTol));
}

TEST(DisturbanceEffectFilter, OfAnExactModelDoesNotDependOnTheControl) {
  // y = G u + d with G the model itself: eta = Abar d whatever u is.
  std::mt19937_64 rng(22);
  const ArxModel model = testing::TwoByTwoPlant(1000.0);
  const Eigen::MatrixXd d = RandomNormal(200, 2, rng), u = 10.0 * RandomNormal(200, 2, rng);
  const Eigen::MatrixXd y = SimulateArx(model, u) + d;
  DisturbanceEffectFilter with_u(model), without(model);
  Eigen::VectorXd a(2), b(2);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < 200; ++k) {
    with_u.Step(y.row(k).transpose(), u.row(k).transpose(), a);
    without.Step(d.row(k).transpose(), Eigen::VectorXd::Zero(2), b);
    worst = std::max(worst, (a - b).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, kExactModelTol);
}

TEST(ClearBoxRegression, RegressorIsTheKroneckerSumOfEq17) {
  // H(k) = sum_j b(k-j)^T (x) beta_j, checked against Eigen's Kronecker product.
  std::mt19937_64 rng(23);
  const ArxModel model = RandomArx(3, 2, 2, &rng);
  ClearBoxRegression regression(model, 3, RlsOptions{1.0, 1.0, 0.0}, "test.");
  const Eigen::MatrixXd b = RandomNormal(20, 3, rng), y = RandomNormal(20, 2, rng),
                        u = RandomNormal(20, 2, rng);
  for (Eigen::Index k = 0; k < 20; ++k) {
    regression.Observe(y.row(k).transpose(), u.row(k).transpose(), b.row(k).transpose(), true);
  }
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(2, 6);
  for (int j = 1; j <= 3; ++j) {
    expected += Eigen::kroneckerProduct(b.row(19 - j), model.beta[j - 1]).eval();
  }
  EXPECT_TRUE(testing::MatrixNear(regression.regressor(), expected, kStreamingBatchTol));
}

TEST(DisturbanceEffectFilter, RejectsAnEmptyModel) {
  EXPECT_THROW(DisturbanceEffectFilter(ArxModel{}), Error);
}

}  // namespace
}  // namespace vibiso
