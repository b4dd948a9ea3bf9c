#include "vibiso/core/enum_names.h"

#include <gtest/gtest.h>

#include <string>

namespace vibiso {
namespace {

enum class EnumNamesTestShade { kLight, kDark, kUnlisted };

constexpr const char* kEnumNamesTestShades[] = {"light", "dark"};

TEST(EnumNameArray, NameAtGivesTheValuesNameOrTheFallbackPastTheEnd) {
  EXPECT_STREQ(NameAt(kEnumNamesTestShades, EnumNamesTestShade::kLight, "?"), "light");
  EXPECT_STREQ(NameAt(kEnumNamesTestShades, EnumNamesTestShade::kDark, "?"), "dark");
  EXPECT_STREQ(NameAt(kEnumNamesTestShades, EnumNamesTestShade::kUnlisted, "?"), "?");
}

TEST(EnumNameArray, ValueNamedMatchesWholeNamesExactly) {
  EXPECT_EQ(ValueNamed<EnumNamesTestShade>(kEnumNamesTestShades, "dark"),
            EnumNamesTestShade::kDark);
  EXPECT_EQ(ValueNamed<EnumNamesTestShade>(kEnumNamesTestShades, std::string("light")),
            EnumNamesTestShade::kLight);
  EXPECT_FALSE(ValueNamed<EnumNamesTestShade>(kEnumNamesTestShades, "Dark").has_value());
  EXPECT_FALSE(ValueNamed<EnumNamesTestShade>(kEnumNamesTestShades, "dar").has_value());
  EXPECT_FALSE(ValueNamed<EnumNamesTestShade>(kEnumNamesTestShades, "").has_value());
}

TEST(EnumNameArray, AssignValueNamedLeavesTheTargetAloneForAnUnknownName) {
  EnumNamesTestShade shade = EnumNamesTestShade::kUnlisted;
  EXPECT_FALSE(AssignValueNamed(kEnumNamesTestShades, "grey", &shade));
  EXPECT_EQ(shade, EnumNamesTestShade::kUnlisted);
  EXPECT_TRUE(AssignValueNamed(kEnumNamesTestShades, "dark", &shade));
  EXPECT_EQ(shade, EnumNamesTestShade::kDark);
}

}  // namespace
}  // namespace vibiso
