#include "vibiso/core/checks.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <complex>
#include <limits>

namespace vibiso {
namespace {

TEST(ShapeText, NamesRowsThenColumns) {
  EXPECT_EQ(ShapeText(3, 4), "3 x 4");
  EXPECT_EQ(CompactShapeText(3, 4), "3x4");
  EXPECT_EQ(ShapeText(Eigen::MatrixXd(2, 5)), "2 x 5");
  EXPECT_EQ(CompactShapeText(Eigen::VectorXd(7)), "7x1");
}

TEST(FirstNonFinite, FindsTheFirstEntryColumnByColumn) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(3, 3);
  EXPECT_FALSE(FirstNonFinite(x).has_value());
  x(0, 2) = std::numeric_limits<double>::infinity();
  x(2, 1) = std::numeric_limits<double>::quiet_NaN();
  const auto at = FirstNonFinite(x);
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->row, 2);  // column 1 comes before column 2
  EXPECT_EQ(at->col, 1);
}

TEST(FirstNonFinite, ChecksBothPartsOfComplexEntries) {
  Eigen::MatrixXcd x = Eigen::MatrixXcd::Ones(2, 2);
  EXPECT_FALSE(FirstNonFinite(x).has_value());
  x(1, 0) = {0.0, std::numeric_limits<double>::quiet_NaN()};
  const auto at = FirstNonFinite(x);
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->row, 1);
  EXPECT_EQ(at->col, 0);
}

}  // namespace
}  // namespace vibiso
