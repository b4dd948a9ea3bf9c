#include "vibiso/files/field_toml.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/ident/identify.h"

namespace vibiso {
namespace {

using scenario_internal::ParseToml;
using scenario_internal::TomlTableReader;
using ::testing::HasSubstr;

IdentifyOptions Read(const std::string& text, IdentifyOptions o = {}) {
  const toml::table root = ParseToml(text, "study.toml");
  TomlTableReader r(root.get("identify")->as_table(), "identify", "study.toml");
  ReadFields(&r, &o);
  return o;
}

std::string ErrorOf(const std::string& text) {
  return testing::ErrorOf([&] { Read(text); });
}

// Provenance is lossless: every double reads back to the same bits (the options were written
// with six significant digits before the field list).
TEST(FieldsToToml, RoundTripsIdentifyOptionsExactly) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kFrf;
  o.order = 9;
  o.damping_threshold = 0.012345678901234567;
  o.welch.segment_length = 256;
  o.welch.overlap = 0.1 + 0.2;  // 0.30000000000000004
  o.welch.window = WindowKind::kBlackmanHarris;
  o.welch.remove_mean = false;
  o.solver = ArxSolver::kQr;
  o.fir_taps = 100;
  o.tone_fit.max_iterations = 7;
  const std::string text = FieldsToToml(o, "identify");
  const IdentifyOptions back = Read(text);
  EXPECT_EQ(back.method, o.method);
  EXPECT_EQ(back.order, o.order);
  EXPECT_EQ(back.damping_threshold, o.damping_threshold) << text;
  EXPECT_EQ(back.welch.overlap, o.welch.overlap) << text;
  EXPECT_EQ(back.welch.segment_length, o.welch.segment_length);
  EXPECT_EQ(back.welch.window, o.welch.window);
  EXPECT_EQ(back.welch.remove_mean, o.welch.remove_mean);
  EXPECT_EQ(back.solver, o.solver);
  EXPECT_EQ(back.fir_taps, o.fir_taps);
  EXPECT_EQ(back.tone_fit.max_iterations, o.tone_fit.max_iterations);
  EXPECT_EQ(FieldsToToml(back, "identify"), text);
}

TEST(FieldsToToml, WritesAutoForAnAutomaticThreshold) {
  IdentifyOptions o;
  o.automatic_threshold = true;
  const std::string text = FieldsToToml(o, "identify");
  EXPECT_THAT(text, HasSubstr("damping_threshold = 'auto'"));
  EXPECT_TRUE(Read(text).automatic_threshold);
}

TEST(ReadFields, KeepsAbsentFieldsAndSetsPresentOnes) {
  IdentifyOptions start;
  start.fir_taps = 33;
  const IdentifyOptions o = Read("[identify]\norder = 12\nmethod = 'okid'\n", start);
  EXPECT_EQ(o.order, 12);
  EXPECT_EQ(o.method, IdentifyMethod::kOkid);
  EXPECT_EQ(o.fir_taps, 33);
}

TEST(ReadFields, RejectsAnUnknownKeyListingTheValidOnes) {
  const std::string e = ErrorOf("[identify]\nordr = 3\n");
  EXPECT_THAT(e, HasSubstr("ordr"));
  EXPECT_THAT(e, HasSubstr("whiteness_lags"));
}

TEST(ReadFields, RejectsAValueOutOfTheFieldsRangeNamingFileLineAndKey) {
  EXPECT_THAT(ErrorOf("[identify]\n\nwhiteness_lags = 0\n"), HasSubstr("study.toml:3"));
  EXPECT_THAT(ErrorOf("[identify]\noverlap = 1.0\n"), HasSubstr("identify.overlap"));
  EXPECT_THAT(ErrorOf("[identify]\ndamping_threshold = 0\n"), HasSubstr("damping_threshold"));
}

TEST(ReadFields, RejectsTheWrongTypeAndAnUnknownEnumName) {
  EXPECT_THAT(ErrorOf("[identify]\nrefine_tones = 1\n"), HasSubstr("expected true or false"));
  EXPECT_THAT(ErrorOf("[identify]\nwindow = 'kaiser'\n"), HasSubstr("\"hann\""));
  EXPECT_THAT(ErrorOf("[identify]\ndamping_threshold = 'never'\n"), HasSubstr("or \"auto\""));
  EXPECT_THAT(ErrorOf("[identify]\norder = 2.5\n"), HasSubstr("expected an integer"));
}

}  // namespace
}  // namespace vibiso
