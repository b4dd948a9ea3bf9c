#include "vibiso/core/format.h"

#include <gtest/gtest.h>

#include <cstdio>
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

}  // namespace
}  // namespace vibiso
