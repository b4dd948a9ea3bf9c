#include "vibiso/core/error.h"

#include <gtest/gtest.h>

namespace vibiso {
namespace {

TEST(Error, ExitCodesAreTheDocumentedOnes) {
  EXPECT_EQ(ExitCode(ErrorKind::kUsage), 2);
  EXPECT_EQ(ExitCode(ErrorKind::kInput), 3);
  EXPECT_EQ(ExitCode(ErrorKind::kNumerical), 4);
  EXPECT_EQ(ExitCode(ErrorKind::kOutput), 5);
}

TEST(Error, CarriesKindAndMessage) {
  Error e = InputError("data.csv: line 3, column 2: expected a number, got 'abc'");
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_STREQ(e.what(), "data.csv: line 3, column 2: expected a number, got 'abc'");
}

}  // namespace
}  // namespace vibiso
