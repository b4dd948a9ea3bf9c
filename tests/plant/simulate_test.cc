#include "vibiso/plant/simulate.h"

#include <gtest/gtest.h>

#include <random>

#include "plant_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/random_mimo.h"

namespace vibiso {
namespace {

using testing::MatrixNear;

constexpr double kBlockTol = 0;  // same operations in the same order: bit-exact by design
// Markov parameters computed by a separate matrix-power product; differ only by rounding.
constexpr double kMarkovTol = 1e-12;

StateSpace TestSystem() { return DiscretizeZoh(testing::RandomMimoPlant(7, 3, 2, 1.0, 7), 1e-3); }

Eigen::MatrixXd RandomInput(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd u(rows, cols);
  for (Eigen::Index i = 0; i < u.size(); ++i) u.data()[i] = n01(rng);
  return u;
}

TEST(SimulateDiscrete, BlockWiseEqualsOneShot) {
  const StateSpace sys = TestSystem();
  const Eigen::MatrixXd u = RandomInput(1000, 3, 1);
  const Eigen::MatrixXd y = SimulateDiscrete(sys, u);
  Eigen::VectorXd state;
  Eigen::MatrixXd yb(1000, 2);
  const int cuts[] = {0, 1, 250, 251, 600, 1000};
  for (int i = 0; i + 1 < 6; ++i) {
    const int len = cuts[i + 1] - cuts[i];
    yb.middleRows(cuts[i], len) = SimulateDiscrete(sys, u.middleRows(cuts[i], len), &state);
  }
  EXPECT_TRUE(MatrixNear(yb, y, kBlockTol));
}

TEST(SimulateDiscrete, ImpulseResponseIsMarkovParameters) {
  const StateSpace sys = TestSystem();
  for (int j = 0; j < sys.inputs(); ++j) {
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(6, sys.inputs());
    u(0, j) = 1.0;
    const Eigen::MatrixXd y = SimulateDiscrete(sys, u);
    EXPECT_TRUE(MatrixNear(y.row(0).transpose(), sys.D.col(j), kMarkovTol));
    Eigen::MatrixXd power = Eigen::MatrixXd::Identity(sys.states(), sys.states());
    for (int k = 1; k < 6; ++k) {
      const Eigen::VectorXd markov = sys.C * power * sys.B.col(j);
      EXPECT_TRUE(MatrixNear(y.row(k).transpose(), markov, kMarkovTol)) << "k=" << k;
      power = sys.A * power;
    }
  }
}

TEST(SimulateDiscrete, FreeResponseFromInitialState) {
  const StateSpace sys = TestSystem();
  Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(sys.states(), -1, 1);
  Eigen::VectorXd state = x0;
  const Eigen::MatrixXd y = SimulateDiscrete(sys, Eigen::MatrixXd::Zero(4, sys.inputs()), &state);
  Eigen::VectorXd x = x0;
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(MatrixNear(y.row(k).transpose(), sys.C * x, kMarkovTol));
    x = sys.A * x;
  }
  EXPECT_TRUE(MatrixNear(state, x, kMarkovTol));
}

TEST(SimulateDiscrete, EmptyInputLeavesStateUnchanged) {
  const StateSpace sys = TestSystem();
  Eigen::VectorXd state = Eigen::VectorXd::Ones(sys.states());
  const Eigen::MatrixXd y = SimulateDiscrete(sys, Eigen::MatrixXd::Zero(0, sys.inputs()), &state);
  EXPECT_EQ(y.rows(), 0);
  EXPECT_EQ(y.cols(), sys.outputs());
  EXPECT_EQ(state, Eigen::VectorXd::Ones(sys.states()));
}

TEST(SimulateDiscrete, RejectsContinuousModel) {
  const StateSpace c = MakeRandomMimo().plant;
  EXPECT_THROW(SimulateDiscrete(c, Eigen::MatrixXd::Zero(3, c.inputs())), Error);
}

TEST(SimulateDiscrete, RejectsWrongInputWidth) {
  const StateSpace sys = TestSystem();
  EXPECT_THROW(SimulateDiscrete(sys, Eigen::MatrixXd::Zero(3, sys.inputs() + 1)), Error);
}

TEST(SimulateDiscrete, RejectsWrongStateLength) {
  const StateSpace sys = TestSystem();
  Eigen::VectorXd state = Eigen::VectorXd::Zero(sys.states() + 1);
  EXPECT_THROW(SimulateDiscrete(sys, Eigen::MatrixXd::Zero(3, sys.inputs()), &state), Error);
}

}  // namespace
}  // namespace vibiso
