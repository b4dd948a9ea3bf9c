#include "vibiso/ident/canonical.h"

#include <gtest/gtest.h>

#include <random>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::MatrixNear;
using testing::RandomNormal;
using testing::RandomStableArx;

// Both recursions add the same products in a different order: differences are rounding only,
// growing mildly over the run (observed ~1e-14 relative).
constexpr double kRecursionTol = 1e-11;

// State-space simulation written here, independent of vibiso::plant.
Eigen::MatrixXd SimulateStateSpace(const StateSpace& ss, const Eigen::MatrixXd& u) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(ss.states());
  Eigen::MatrixXd y(u.rows(), ss.outputs());
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    y.row(k) = (ss.C * x + ss.D * u.row(k).transpose()).transpose();
    x = ss.A * x + ss.B * u.row(k).transpose();
  }
  return y;
}

TEST(ArxCanonical, HasBlockCompanionStructure) {
  std::mt19937_64 rng(21);
  const ArxModel model = RandomStableArx(3, 2, 4, 0.9, rng);
  const StateSpace ss = ArxCanonical(model);
  ASSERT_EQ(ss.states(), 6);
  ASSERT_EQ(ss.inputs(), 4);
  ASSERT_EQ(ss.outputs(), 2);
  EXPECT_TRUE(MatrixNear(ss.A.block(2, 0, 2, 2), model.alpha[1], 0.0));
  EXPECT_TRUE(MatrixNear(ss.A.block(0, 2, 2, 2), Eigen::MatrixXd::Identity(2, 2), 0.0));
  EXPECT_TRUE(MatrixNear(ss.A.block(4, 2, 2, 4), Eigen::MatrixXd::Zero(2, 4), 0.0));
  EXPECT_TRUE(MatrixNear(ss.B.middleRows(4, 2), model.beta[2], 0.0));
  EXPECT_TRUE(MatrixNear(ss.C.leftCols(2), Eigen::MatrixXd::Identity(2, 2), 0.0));
  EXPECT_EQ(ss.dt, model.dt);
  std::string why;
  EXPECT_TRUE(ss.IsValid("canonical", &why)) << why;
}

TEST(ArxCanonical, ImpulseResponseEqualsArxRecursion) {
  std::mt19937_64 rng(22);
  const ArxModel model = RandomStableArx(4, 3, 2, 0.95, rng);
  const StateSpace ss = ArxCanonical(model);
  for (Eigen::Index j = 0; j < 2; ++j) {
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(200, 2);
    u(0, j) = 1.0;
    const Eigen::MatrixXd arx = SimulateArx(model, u);
    EXPECT_TRUE(MatrixNear(SimulateStateSpace(ss, u), arx, kRecursionTol));
    EXPECT_GT(arx.norm(), 0.1);
  }
}

TEST(ArxCanonical, ForcedResponseEqualsArxRecursion) {
  std::mt19937_64 rng(23);
  const ArxModel model = RandomStableArx(5, 2, 3, 0.9, rng);
  const Eigen::MatrixXd u = RandomNormal(1000, 3, rng);
  EXPECT_TRUE(
      MatrixNear(SimulateStateSpace(ArxCanonical(model), u), SimulateArx(model, u), kRecursionTol));
}

TEST(ArxCanonical, InconsistentBlocksAreAnInputError) {
  ArxModel model;
  model.alpha = {Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 3)};
  model.beta = {Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(2, 1)};
  EXPECT_THROW(ArxCanonical(model), Error);
  EXPECT_THROW(ArxCanonical(ArxModel{}), Error);
}

}  // namespace
}  // namespace vibiso
