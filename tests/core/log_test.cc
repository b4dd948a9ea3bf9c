#include "vibiso/core/log.h"

#include <gtest/gtest.h>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

Signals Block(int n, int c, const std::string& prefix) {
  Signals s;
  s.fs = 100.0;
  s.data = Eigen::MatrixXd::Ones(n, c);
  s.names = NumberedNames(prefix, c);
  s.units.assign(c, "V");
  return s;
}

Log Simple() {
  Log log;
  log.u = Block(10, 2, "u");
  log.y = Block(10, 3, "y");
  return log;
}

TEST(Log, AlignedBlocksValidate) { EXPECT_NO_THROW(Simple().Validate("log.h5")); }

TEST(Log, OutputOnlyRecordIsAllowed) {
  Log log = Simple();
  log.u = Block(10, 0, "u");
  EXPECT_NO_THROW(log.Validate("log.h5"));
}

TEST(Log, RejectsReferenceOfOtherLength) {
  Log log = Simple();
  log.x = Block(9, 1, "x");
  try {
    log.Validate("log.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("log.h5:/x"), std::string::npos) << e.what();
  }
}

TEST(Log, RejectsTruthWithWrongChannelCount) {
  Log log = Simple();
  log.truth = LogTruth{};
  log.truth->disturbance = Block(10, 2, "d");
  EXPECT_THROW(log.Validate("log.h5"), Error);
}

TEST(Log, RejectsEmptySensorSet) {
  Log log = Simple();
  log.y = Block(10, 0, "y");
  EXPECT_THROW(log.Validate("log.h5"), Error);
}

}  // namespace
}  // namespace vibiso
