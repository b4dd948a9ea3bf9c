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

TEST(EngineeringNumber, UsesSiPrefixesOutsideThePlainRange) {
  EXPECT_EQ(EngineeringNumber(0.0), "0");
  EXPECT_EQ(EngineeringNumber(0.05), "0.05");
  EXPECT_EQ(EngineeringNumber(120.0), "120");
  EXPECT_EQ(EngineeringNumber(-2500.0), "-2500");
  EXPECT_EQ(EngineeringNumber(1000.0), "1000");
  EXPECT_EQ(EngineeringNumber(1e-5), "10 \u00b5");
  EXPECT_EQ(EngineeringNumber(2.5e-3), "2.5 m");
  EXPECT_EQ(EngineeringNumber(-1.5e-9), "-1.5 n");
  EXPECT_EQ(EngineeringNumber(1.5e5), "150 k");
  EXPECT_EQ(EngineeringNumber(999.96e-6), "1 m");  // rounds up into the next prefix
}

TEST(AxisTicks, LinearTicksEndOnNiceStepsAroundTheData) {
  const AxisScale s = AxisTicks(0.13, 0.87, false);
  EXPECT_EQ(s.min, 0.0);
  EXPECT_DOUBLE_EQ(s.max, 1.0);
  ASSERT_GE(s.tics.size(), 3u);
  ASSERT_LE(s.tics.size(), 7u);
  EXPECT_EQ(s.tics.front().second, "0");
  EXPECT_EQ(s.tics.back().second, "1");
}

TEST(AxisTicks, SmallValuesGetPrefixedLabels) {
  const AxisScale s = AxisTicks(-3e-6, 4e-6, false);
  EXPECT_LE(s.min, -3e-6);
  EXPECT_GE(s.max, 4e-6);
  bool micro = false;
  for (const auto& [v, label] : s.tics) {
    EXPECT_EQ(label.find('e'), std::string::npos) << label;
    micro = micro || label.find("\u00b5") != std::string::npos;
  }
  EXPECT_TRUE(micro);
}

TEST(AxisTicks, LogTicksAreDecadesSpanningTheData) {
  const AxisScale s = AxisTicks(3e-9, 2e-3, true);
  EXPECT_LE(s.min, 3e-9);
  EXPECT_GE(s.max, 2e-3);
  EXPECT_GE(s.min, 1e-10);  // at most one decade of slack either side
  EXPECT_LE(s.max, 1e-2 * (1 + 1e-12));
  // 7 decades: every second one labelled, the ends on labelled decades.
  ASSERT_GE(s.tics.size(), 4u);
  EXPECT_DOUBLE_EQ(s.tics.front().first, s.min);
  EXPECT_DOUBLE_EQ(s.tics.back().first, s.max);
  for (std::size_t i = 1; i < s.tics.size(); ++i)
    EXPECT_NEAR(s.tics[i].first / s.tics[i - 1].first, 100.0, 1e-9);
  EXPECT_EQ(s.tics[1].second, "10 n");
}

TEST(AxisTicks, FewDecadesAreEachLabelled) {
  const AxisScale s = AxisTicks(1.0, 1000.0, true);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 1000.0);
  ASSERT_EQ(s.tics.size(), 4u);
  EXPECT_EQ(s.tics[3].second, "1000");
}

TEST(ThinLogX, KeepsPeaksAndNotchesOfEveryBucket) {
  // 1 Hz bins to 1000 Hz with a tone line at 120 Hz and a notch at 240 Hz.
  std::vector<double> f, p;
  for (int k = 0; k <= 1000; ++k) {
    f.push_back(k);
    p.push_back(k == 120 ? 1.0 : k == 240 ? 1e-9 : 1e-6);
  }
  const auto [x, y] = ThinLogX(f, p, 20);
  EXPECT_LT(x.size(), 120u);                          // 3 decades x 20 buckets x at most 2 points
  EXPECT_EQ(std::count(x.begin(), x.end(), 0.0), 0);  // 0 Hz cannot be drawn on a log axis
  const auto peak = std::find(x.begin(), x.end(), 120.0);
  ASSERT_NE(peak, x.end());
  EXPECT_EQ(y[static_cast<std::size_t>(peak - x.begin())], 1.0);
  EXPECT_NE(std::find(x.begin(), x.end(), 240.0), x.end());
  EXPECT_TRUE(std::is_sorted(x.begin(), x.end()));
}

TEST(FigureCheck, AcceptsAGridOfPanels) {
  Figure g;
  g.name = "grid";
  g.columns = 2;
  g.panels = {Simple(), Simple(), Simple()};
  EXPECT_NO_THROW(g.Check());
  EXPECT_EQ(g.Rows(), 2);
  EXPECT_EQ(g.Drawn().size(), 3u);
  EXPECT_EQ(Simple().Drawn().size(), 1u);
}

TEST(FigureCheck, RejectsAGridWithSeriesOfItsOwnOrABadPanel) {
  Figure g = Simple();
  g.panels = {Simple()};
  EXPECT_THROW(g.Check(), Error);
  g.series.clear();
  g.panels[0].series[0].y.pop_back();
  try {
    g.Check();
    FAIL() << "a ragged panel series passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("panel 1"), std::string::npos) << e.what();
  }
}

TEST(FigureAxis, LabelCarriesUnit) {
  const FigureAxis a = Ax("Damping ratio", "1");
  EXPECT_EQ(a.Label(), "Damping ratio [1]");
}

}  // namespace
}  // namespace vibiso
