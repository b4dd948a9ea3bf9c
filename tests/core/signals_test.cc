#include "vibiso/core/signals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

Signals TwoChannels() {
  Signals s;
  s.fs = 1000.0;
  s.data.resize(4, 2);
  s.data << 1, 0, -1, 0, 1, 3, -1, 4;
  s.names = {"a", "b"};
  s.units = {"V", "m/s"};
  return s;
}

TEST(Signals, ValidBlockPassesAndReportsDuration) {
  Signals s = TwoChannels();
  std::string why;
  EXPECT_TRUE(s.IsValid("f.h5:/y", &why)) << why;
  EXPECT_DOUBLE_EQ(s.duration(), 0.004);
}

TEST(Signals, RmsMatchesClosedForm) {
  Signals s = TwoChannels();
  Eigen::VectorXd rms = s.Rms();
  EXPECT_DOUBLE_EQ(rms(0), 1.0);
  EXPECT_DOUBLE_EQ(rms(1), std::sqrt(25.0 / 4.0));
}

TEST(Signals, RejectsNonPositiveSampleRate) {
  Signals s = TwoChannels();
  s.fs = 0.0;
  std::string why;
  EXPECT_FALSE(s.IsValid("f.h5:/y", &why));
  EXPECT_NE(why.find("f.h5:/y: sample rate"), std::string::npos) << why;
}

TEST(Signals, RejectsDuplicateChannelNames) {
  Signals s = TwoChannels();
  s.names = {"a", "a"};
  std::string why;
  EXPECT_FALSE(s.IsValid("x", &why));
  EXPECT_NE(why.find("duplicate channel name 'a'"), std::string::npos) << why;
}

TEST(Signals, RejectsNonFiniteAndNamesChannelAndSample) {
  Signals s = TwoChannels();
  s.data(2, 1) = std::numeric_limits<double>::quiet_NaN();
  ExpectErrorNaming([&] { s.Validate("log.h5:/y"); }, ErrorKind::kInput, "'b'", "sample 2");
}

TEST(Signals, RejectsMissingUnits) {
  Signals s = TwoChannels();
  s.units.pop_back();
  EXPECT_FALSE(s.IsValid("x", nullptr));
}

TEST(NumberedNames, CountsFromOne) {
  EXPECT_EQ(NumberedNames("y", 3), (std::vector<std::string>{"y1", "y2", "y3"}));
}

}  // namespace
}  // namespace vibiso
