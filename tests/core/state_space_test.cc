#include "vibiso/core/state_space.h"

#include <gtest/gtest.h>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

StateSpace Small() {
  StateSpace s;
  s.A = Eigen::MatrixXd::Identity(2, 2);
  s.B = Eigen::MatrixXd::Ones(2, 1);
  s.C = Eigen::MatrixXd::Ones(3, 2);
  s.D = Eigen::MatrixXd::Zero(3, 1);
  return s;
}

TEST(StateSpace, ConsistentModelIsValid) {
  std::string why;
  EXPECT_TRUE(Small().IsValid("m", &why)) << why;
  EXPECT_TRUE(Small().continuous());
}

TEST(StateSpace, RejectsMismatchedD) {
  StateSpace s = Small();
  s.D = Eigen::MatrixXd::Zero(2, 1);
  std::string why;
  EXPECT_FALSE(s.IsValid("plant", &why));
  EXPECT_NE(why.find("D must be 3x1"), std::string::npos) << why;
}

TEST(StateSpace, RejectsNegativeSampleTime) {
  StateSpace s = Small();
  s.dt = -1e-3;
  EXPECT_THROW(s.Validate("plant"), Error);
}

TEST(StateSpace, RejectsWrongNumberOfInputNames) {
  StateSpace s = Small();
  s.input_names = {"u1", "u2"};
  EXPECT_FALSE(s.IsValid("plant", nullptr));
}

}  // namespace
}  // namespace vibiso
