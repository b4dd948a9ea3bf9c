#include "vibiso/report/figure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "report_test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::Ax;

// Decimation picks samples, it never computes new values: comparisons are exact.
constexpr double kExact = 0.0;

Figure Simple() {
  Figure f;
  f.name = "psd-1";
  f.x = Ax("Frequency", "Hz");
  f.y = Ax("PSD", "V^2/Hz");
  f.series.push_back({{1, 2, 3}, {1, 4, 9}, "a", SeriesStyle::kLine, -1});
  return f;
}

TEST(DecimateMinMax, ReturnsShortSeriesUnchanged) {
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(10, 0, 9), y = x.array().square();
  auto [dx, dy] = DecimateMinMax(x, y, 16);
  ASSERT_EQ(dx.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(dx[i], x(i));
    EXPECT_EQ(dy[i], y(i));
  }
}

TEST(DecimateMinMax, KeepsEveryBucketExtremeAndTheEnds) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Index count = 100000;
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(count, 0.0, 1.0), y(count);
  for (Eigen::Index i = 0; i < count; ++i) y(i) = n(rng);
  y(12345) = 50.0;  // isolated spikes must survive
  y(77777) = -60.0;
  auto [dx, dy] = DecimateMinMax(x, y, 4000);
  EXPECT_LE(dx.size(), 4000u);
  EXPECT_EQ(dx.front(), x(0));
  EXPECT_EQ(dx.back(), x(count - 1));
  EXPECT_NEAR(*std::max_element(dy.begin(), dy.end()), 50.0, kExact);
  EXPECT_NEAR(*std::min_element(dy.begin(), dy.end()), -60.0, kExact);
  // x stays in order (a min/max pair is emitted in the order it occurs).
  EXPECT_TRUE(std::is_sorted(dx.begin(), dx.end()));
}

TEST(DecimateMinMax, EnvelopeMatchesBucketExtremes) {
  const Eigen::Index count = 1002;
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(count, 0, count - 1), y(count);
  for (Eigen::Index i = 0; i < count; ++i) y(i) = std::sin(0.37 * static_cast<double>(i)) * i;
  auto [dx, dy] = DecimateMinMax(x, y, 102);  // 50 buckets of 20 samples over 1 .. 1000
  for (int b = 0; b < 50; ++b) {
    const Eigen::Index lo = 1 + b * 20;
    const double mx = y.segment(lo, 20).maxCoeff(), mn = y.segment(lo, 20).minCoeff();
    EXPECT_NE(std::find(dy.begin(), dy.end(), mx), dy.end()) << "bucket " << b;
    EXPECT_NE(std::find(dy.begin(), dy.end(), mn), dy.end()) << "bucket " << b;
  }
}

TEST(DecimateMinMax, TurnsAllNonFiniteBucketIntoGap) {
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(102, 0, 101), y = Eigen::VectorXd::Ones(102);
  y.segment(1, 100).setConstant(std::nan(""));
  auto [dx, dy] = DecimateMinMax(x, y, 6);  // 2 buckets, both all NaN
  ASSERT_EQ(dy.size(), 4u);
  EXPECT_TRUE(std::isnan(dy[1]));
  EXPECT_TRUE(std::isnan(dy[2]));
}

TEST(Slug, MapsTextToFileStem) {
  EXPECT_EQ(Slug("Run 01 (sincos).h5"), "run_01_sincos_h5");
  EXPECT_EQ(Slug("__"), "run");
  EXPECT_EQ(Slug("uqp-120hz"), "uqp-120hz");
}

TEST(FigureCheck, AcceptsAValidFigure) { EXPECT_NO_THROW(Simple().Check()); }

TEST(FigureCheck, RejectsAxisWithoutUnit) {
  Figure f = Simple();
  f.y.unit = "";
  EXPECT_THROW(f.Check(), Error);
}

TEST(FigureCheck, RejectsMismatchedSeries) {
  Figure f = Simple();
  f.series[0].y.pop_back();
  EXPECT_THROW(f.Check(), Error);
}

TEST(FigureCheck, RejectsLogAxisWithNothingPositive) {
  Figure f = Simple();
  f.y.log = true;
  f.series[0].y = {0, -1, 0};
  EXPECT_THROW(f.Check(), Error);
}

TEST(FigureCheck, RejectsBadName) {
  Figure f = Simple();
  f.name = "PSD 1";
  EXPECT_THROW(f.Check(), Error);
}

TEST(FigureCheck, RejectsUnknownLegendPosition) {
  Figure f = Simple();
  f.legend_position = "middle";
  EXPECT_THROW(f.Check(), Error);
}

TEST(FigureAxis, LabelCarriesUnit) {
  const FigureAxis a = Ax("Damping ratio", "1");
  EXPECT_EQ(a.Label(), "Damping ratio [1]");
}

}  // namespace
}  // namespace vibiso
