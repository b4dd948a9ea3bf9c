#include "vibiso/core/format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

namespace vibiso {
namespace {

std::string Printf(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// The contract is printf's %g at the given precision, so messages read the same as before the
// helpers were unified.
TEST(ShortNumber, MatchesPrintfG) {
  for (double v : {0.0, 1.0, -2.5, 0.01, 1.5e-7, 2324.4912, 1e21, 120.0103, 1.0 / 3.0}) {
    EXPECT_EQ(ShortNumber(v), Printf("%.6g", v)) << v;
    EXPECT_EQ(ShortNumber(v, 10), Printf("%.10g", v)) << v;
  }
}

// Round trip: the text reads back as the same double, and no shorter text would (the last
// significant digit cannot be dropped).
TEST(RoundTripNumber, ReadsBackAsTheSameDouble) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 2000; ++i) {
    const double v = mantissa(rng) * std::pow(10.0, exponent(rng));
    const std::string s = RoundTripNumber(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
  }
  EXPECT_EQ(RoundTripNumber(0.1), "0.1");
  EXPECT_EQ(RoundTripNumber(1e-7), "1e-07");
  EXPECT_EQ(RoundTripNumber(50.0), "50");
}

TEST(FormatNumber, WholeNumbersReadAsTomlFloats) {
  EXPECT_EQ(FormatNumber(50.0), "50.0");
  EXPECT_EQ(FormatNumber(-3.0), "-3.0");
  EXPECT_EQ(FormatNumber(0.25), "0.25");
  EXPECT_EQ(FormatNumber(1e-7), "1e-07");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
}

}  // namespace
}  // namespace vibiso
