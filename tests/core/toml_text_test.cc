#include "vibiso/core/toml_text.h"

#include <gtest/gtest.h>

#include <string>
#include <toml++/toml.h>

namespace vibiso {
namespace {

// The property TomlQuote exists for: an independent TOML parser reads back the exact string.
std::string RoundTrip(const std::string& s) {
  toml::table t = toml::parse("v = " + TomlQuote(s));
  return std::string(*t["v"].value<std::string>());
}

TEST(TomlQuote, PlainTextIsQuotedUnchanged) { EXPECT_EQ(TomlQuote("uqp-120hz"), "\"uqp-120hz\""); }

TEST(TomlQuote, QuotesBackslashesAndNewlinesRoundTrip) {
  const std::string s = "path \"C:\\logs\\run 1.csv\"\nline two\ttab\rcr";
  EXPECT_EQ(RoundTrip(s), s);
}

TEST(TomlQuote, ControlCharactersAndUtf8RoundTrip) {
  const std::string s = std::string("bell\x07 del\x7f esc\x1b ") + "\xc2\xb5m/s";  // "µm/s"
  EXPECT_EQ(RoundTrip(s), s);
}

}  // namespace
}  // namespace vibiso
