#include <gtest/gtest.h>

#include <string>

#include "vibiso/core/enum_names.h"

namespace vibiso {
namespace {

enum class CheckedNameAtTestLaw { kPhase, kSvd, kReginv };

constexpr const char* kCheckedNameAtTestLaws[] = {"phase", "svd", "reginv"};

TEST(CheckedNameAt, GivesEveryListedValuesName) {
  EXPECT_STREQ(CheckedNameAt(kCheckedNameAtTestLaws, CheckedNameAtTestLaw::kPhase), "phase");
  EXPECT_STREQ(CheckedNameAt(kCheckedNameAtTestLaws, CheckedNameAtTestLaw::kSvd), "svd");
  EXPECT_STREQ(CheckedNameAt(kCheckedNameAtTestLaws, CheckedNameAtTestLaw::kReginv), "reginv");
}

TEST(CheckedNameAt, AgreesWithNameAtForEveryListedValue) {
  for (int i = 0; i < 3; ++i) {
    const auto law = static_cast<CheckedNameAtTestLaw>(i);
    EXPECT_EQ(std::string(CheckedNameAt(kCheckedNameAtTestLaws, law)),
              std::string(NameAt(kCheckedNameAtTestLaws, law, "?")));
  }
}

}  // namespace
}  // namespace vibiso
