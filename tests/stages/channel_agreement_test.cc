#include "vibiso/stages/channel_agreement.h"

#include <gtest/gtest.h>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

TEST(PrefixFactor, IsTheFactorBetweenUnitsThatDifferByAnSiPrefix) {
  EXPECT_DOUBLE_EQ(PrefixFactor("mV", "V"), 1e-3);
  EXPECT_DOUBLE_EQ(PrefixFactor("V", "mV"), 1e3);
  EXPECT_DOUBLE_EQ(PrefixFactor("um", "mm"), 1e-3);
  EXPECT_DOUBLE_EQ(PrefixFactor("kN", "N"), 1e3);
  EXPECT_EQ(PrefixFactor("m/s", "V"), 0.0);
  EXPECT_EQ(PrefixFactor("", "V"), 0.0);
  EXPECT_EQ(PrefixFactor("V", "V"), 0.0);
}

TEST(CheckChannelsAgree, NamesMustMatchAndTheErrorNamesBothFiles) {
  const std::vector<std::string> a = {"geo1", "geo2"}, b = {"geo1", "strut2"}, u = {"V", "V"};
  ExpectErrorNaming(
      [&] {
        CheckChannelsAgree({"log.h5", "y (sensors)", &a, &u}, {"ff.h5", "y (sensors)", &b, &u},
                           true, "--allow-unit-mismatch");
      },
      ErrorKind::kInput, "log.h5 and ff.h5", "channel 2", "geo2", "strut2");
}

TEST(CheckChannelsAgree, UnitsMustMatchUnlessAllowedAndAnUnknownUnitMatchesAny) {
  const std::vector<std::string> n = {"geo1", "geo2"};
  const std::vector<std::string> mv = {"mV", ""}, v = {"V", "V"};
  ExpectErrorNaming(
      [&] {
        CheckChannelsAgree({"log.h5", "y (sensors)", &n, &mv}, {"ff.h5", "y (sensors)", &n, &v},
                           false, "--allow-unit-mismatch");
      },
      ErrorKind::kInput, "log.h5 and ff.h5", "'geo1' is in mV in one and V in the other",
      "--unit-scale y=0.001");
  const std::string note = CheckChannelsAgree({"log.h5", "y (sensors)", &n, &mv},
                                              {"ff.h5", "y (sensors)", &n, &v}, true, "--allow");
  EXPECT_NE(note.find("geo1 mV vs V"), std::string::npos) << note;
  EXPECT_EQ(note.find("geo2"), std::string::npos) << note;  // "" matches anything
  EXPECT_EQ(CheckChannelsAgree({"a", "y", &n, &v}, {"b", "y", &n, &v}, false, "--allow"), "");
}

TEST(ParseUnitScales, ReadsGroupFactorPairsAndNamesTheOptionOnErrors) {
  const auto s = ParseUnitScales("y=1e-3,u=2", "--unit-scale");
  EXPECT_DOUBLE_EQ(s.at("y"), 1e-3);
  EXPECT_DOUBLE_EQ(s.at("u"), 2.0);
  EXPECT_TRUE(ParseUnitScales("", "--unit-scale").empty());
  for (const char* bad : {"z=2", "y=0", "y=abc", "y=1,y=2", "y"}) {
    ExpectErrorNaming([&] { ParseUnitScales(bad, "--unit-scale"); }, ErrorKind::kUsage,
                      "--unit-scale");
  }
}

}  // namespace
}  // namespace vibiso
