#include "vibiso/core/fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace vibiso {

enum class Shade { kLight, kDark };
std::string ToString(Shade s) { return s == Shade::kLight ? "light" : "dark"; }
template <>
struct EnumCount<Shade> : std::integral_constant<int, 2> {};

namespace {

struct Inner {
  double gain = 0.5;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("gain", &gain, {"", "a gain in (0, 1)", Fraction()});
  }
};

struct Sample {
  int taps = 64;
  double rate = 1e-3;
  bool normalized = false;
  std::string label = "x";
  std::vector<double> frequencies = {60.0, 120.0};
  Shade shade = Shade::kDark;
  double threshold = 0.01;
  bool automatic = false;
  Inner inner;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("taps", &taps, {"samples", "FIR taps", AtLeast(1)});
    a->Visit("rate", &rate, {"1/V^2", "a rate", AtLeast(0)});
    a->Visit("normalized", &normalized, {"", "a switch"});
    a->Visit("label", &label, {"", "a name"});
    a->Visit("frequencies_hz", &frequencies, {"Hz", "tones", Above(0)});
    a->Visit("shade", &shade, {"", "light or dark"});
    a->Visit("threshold", NumberOrAuto{&threshold, &automatic}, {"", "a ratio", Between(0, 1)});
    inner.Serialize(a);
  }
};

TEST(FieldsToJson, WritesEveryFieldByItsNameWithEnumsByName) {
  Sample s;
  const nlohmann::json j = FieldsToJson(s);
  EXPECT_EQ(j["taps"], 64);
  EXPECT_EQ(j["rate"], 1e-3);
  EXPECT_EQ(j["normalized"], false);
  EXPECT_EQ(j["label"], "x");
  EXPECT_EQ(j["frequencies_hz"], nlohmann::json({60.0, 120.0}));
  EXPECT_EQ(j["shade"], "dark");
  EXPECT_EQ(j["threshold"], 0.01);
  EXPECT_EQ(j["gain"], 0.5);  // a nested struct's fields join the same level
  EXPECT_EQ(j.size(), 8u);
}

TEST(FieldsToJson, WritesAutoAndNonFiniteNumbersAsTheyAre) {
  Sample s;
  s.automatic = true;
  s.rate = std::numeric_limits<double>::quiet_NaN();
  const nlohmann::json j = FieldsToJson(s);
  EXPECT_EQ(j["threshold"], "auto");
  EXPECT_TRUE(j["rate"].is_null());
}

TEST(FieldNames, ListsTheFieldsInDeclarationOrder) {
  EXPECT_EQ(FieldNames(Sample{}),
            (std::vector<std::string>{"taps", "rate", "normalized", "label", "frequencies_hz",
                                      "shade", "threshold", "gain"}));
}

TEST(FieldsInRange, AcceptsTheDefaults) {
  std::string why;
  EXPECT_TRUE(FieldsInRange(Sample{}, "", &why)) << why;
}

TEST(FieldsInRange, NamesTheFirstFieldOutOfRangeWithItsRangeAndUnit) {
  Sample s;
  s.taps = 0;
  s.inner.gain = 2.0;
  std::string why;
  EXPECT_FALSE(FieldsInRange(s, "melms.", &why));
  EXPECT_EQ(why, "melms.taps: expected [1, inf) samples, got 0");
}

TEST(FieldsInRange, ChecksEveryElementOfAList) {
  Sample s;
  s.frequencies = {60.0, -1.0};
  std::string why;
  EXPECT_FALSE(FieldsInRange(s, "", &why));
  EXPECT_EQ(why, "frequencies_hz: expected (0, inf) Hz, got -1");
}

TEST(FieldsInRange, ChecksANumberOrAutoOnlyWhenItIsANumber) {
  Sample s;
  s.threshold = 5.0;
  std::string why;
  EXPECT_FALSE(FieldsInRange(s, "", &why));
  s.automatic = true;
  EXPECT_TRUE(FieldsInRange(s, "", &why)) << why;
}

TEST(FieldRange, RejectsNonFiniteValuesEvenWhenUnbounded) {
  EXPECT_FALSE(AnyValue().Contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(AnyValue().Contains(std::nan("")));
  EXPECT_TRUE(AnyValue().Contains(-1e300));
  EXPECT_FALSE(Fraction().Contains(0.0));
  EXPECT_FALSE(Fraction().Contains(1.0));
  EXPECT_TRUE(Between(0, 1).Contains(1.0));
}

// Results such as a step bound 1 / 0 may be +inf; options never are.
TEST(FieldRange, AtLeastOrInfiniteAdmitsPlusInfinityOnly) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(AtLeastOrInfinite(0).Contains(inf));
  EXPECT_TRUE(AtLeastOrInfinite(0).Contains(2.5));
  EXPECT_FALSE(AtLeastOrInfinite(0).Contains(-1.0));
  EXPECT_FALSE(AtLeastOrInfinite(0).Contains(std::nan("")));
  EXPECT_FALSE(AtLeast(0).Contains(inf));
  EXPECT_EQ(AtLeastOrInfinite(0).Text(), "[0, inf]");
  EXPECT_EQ(AtLeast(0).Text(), "[0, inf)");
}

TEST(EnumNames, FollowTheEnumsValuesInOrder) {
  EXPECT_EQ(EnumNames<Shade>(), (std::vector<std::string>{"light", "dark"}));
  Shade s = Shade::kLight;
  EXPECT_TRUE(EnumFromName("dark", &s));
  EXPECT_EQ(s, Shade::kDark);
  EXPECT_FALSE(EnumFromName("grey", &s));
  EXPECT_EQ(JoinChoices({"a", "b", "c"}), "a, b or c");
}

}  // namespace
}  // namespace vibiso
