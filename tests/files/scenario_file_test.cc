#include "vibiso/files/scenario_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/scenario/scenario.h"

namespace vibiso {
namespace {

using ::testing::AllOf;
using testing::CaughtFrom;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// A small scenario on the random plant (2 inputs, 2 outputs, 1 disturbance source).
const char* kBase = R"(name = "t"
duration_s = 1.0
[plant]
name = "random-mimo"
fs_hz = 1000.0
[plant.parameters]
states = 4
[[disturbance.tones]]
frequency_hz = 50.0
amplitude = 1.0
)";

Scenario Resolve(const std::string& text, std::vector<std::string> sets = {}) {
  std::vector<ScenarioOverride> o;
  for (auto& s : sets) o.push_back({s, "--set " + s});
  return ResolveScenario(text, "study.toml", o);
}

// The message of the error Resolve(kBase, sets) throws, which must be a usage error: an --set
// assignment comes from the command line.
std::string OverrideUsageError(const std::vector<std::string>& sets) {
  const Error e = CaughtFrom([&] { Resolve(kBase, sets); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage) << e.what();
  return e.what();
}

TEST(ResolveScenario, FillsEveryDefault) {
  const Scenario s = Resolve(kBase);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.settle_s, 0.0);
  EXPECT_EQ(s.samples(), 1000);
  ASSERT_EQ(s.disturbance.tones.size(), 1u);
  EXPECT_EQ(s.disturbance.tones[0].phase_deg, 0.0);
  EXPECT_EQ(s.disturbance.tones[0].source, 1);
  EXPECT_EQ(s.disturbance.bias, std::vector<double>({0.0}));
  EXPECT_EQ(s.sensor_disturbance.bias, std::vector<double>(2, 0.0));
  EXPECT_EQ(s.sensor_noise.rms,
            DefaultSensorNoiseRms(MakeBuiltinPlant("random-mimo", s.plant.parameters)));
  EXPECT_GT(s.sensor_noise.rms[0], 0.0);
  EXPECT_EQ(s.excitation.type, ExcitationType::kNone);
  EXPECT_EQ(s.reference.type, ReferenceType::kNone);
  // Every plant parameter is explicit, the override applied.
  EXPECT_EQ(s.plant.parameters, MakeBuiltinPlant("random-mimo", {{"states", 4}}).parameters);
}

TEST(ResolveScenario, PlantSampleRateDefaultsToThePlants) {
  const Scenario s = Resolve(
      "name = \"x\"\n[plant]\nname = \"random-mimo\"\n"
      "[plant.parameters]\nfs = 640.0\n");
  EXPECT_EQ(s.plant.fs_hz, 640.0);
}

TEST(ScenarioToToml, ResolvesBackToTheSameScenarioForEveryBuiltin) {
  for (const auto& name : BuiltinScenarioNames()) {
    const Scenario s = ResolveBuiltinScenario(name);
    const std::string text = ScenarioToToml(s);
    const Scenario back = ResolveScenario(text, "resolved:" + name);
    EXPECT_EQ(ScenarioToToml(back), text) << name;
    EXPECT_EQ(back.plant.parameters, s.plant.parameters) << name;
  }
}

TEST(FormatNumber, ReadsBackAsTheSameDouble) {
  for (double v : {0.1, 1.0 / 3.0, 2e-4, 120.0, 1e300, -4.9e-300, 123456789.125}) {
    const std::string t = FormatNumber(v);
    EXPECT_EQ(std::stod(t), v) << t;
    EXPECT_NE(t.find_first_of(".e"), std::string::npos) << t;  // a TOML float, not an integer
  }
}

TEST(ScenarioOverride, ReplacesAValueInAnArrayOfTables) {
  const Scenario s = Resolve(kBase, {"disturbance.tones.0.frequency_hz=130"});
  EXPECT_EQ(s.disturbance.tones[0].frequency_hz, 130.0);
}

TEST(ScenarioOverride, IndexEqualToTheLengthAppends) {
  const Scenario s =
      Resolve(kBase, {"disturbance.tones.1.frequency_hz=75", "disturbance.tones.1.amplitude=0.5"});
  ASSERT_EQ(s.disturbance.tones.size(), 2u);
  EXPECT_EQ(s.disturbance.tones[1].frequency_hz, 75.0);
  EXPECT_EQ(s.disturbance.tones[1].amplitude, 0.5);
}

TEST(ScenarioOverride, CreatesTablesAndTakesTomlValues) {
  const Scenario s = Resolve(kBase, {"excitation.type=prbs", "excitation.amplitude=0.25",
                                     "sensor_noise.rms=[1e-3, 2e-3]", "reference.type=\"drive\""});
  EXPECT_EQ(s.excitation.type, ExcitationType::kPrbs);
  EXPECT_EQ(s.excitation.amplitude, 0.25);
  EXPECT_EQ(s.excitation.actuators, std::vector<int>({1, 2}));
  EXPECT_EQ(s.sensor_noise.rms, std::vector<double>({1e-3, 2e-3}));
  EXPECT_EQ(s.reference.type, ReferenceType::kDrive);
}

TEST(ScenarioOverride, AnyKeyAFileCanSetIncludingPlantParameters) {
  const Scenario s = Resolve(kBase, {"plant.parameters.inputs=3", "duration_s=0.5", "seed=99"});
  EXPECT_EQ(s.plant.parameters.at("inputs"), 3.0);
  EXPECT_EQ(s.samples(), 500);
  EXPECT_EQ(s.seed, 99u);
  EXPECT_EQ(s.excitation.actuators.size(), 0u);
}

TEST(ScenarioOverride, UnknownKeyIsAUsageErrorListingTheValidKeys) {
  const std::string e = OverrideUsageError({"disturbance.tones.0.frequncy_hz=130"});
  EXPECT_THAT(e, AllOf(StartsWith("--set disturbance.tones.0.frequncy_hz=130: "),
                       HasSubstr("unknown key 'disturbance.tones.0.frequncy_hz'"),
                       HasSubstr("frequency_hz, amplitude, phase_deg")));
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

// A value that is not even a TOML string (invalid UTF-8) is a usage error naming the override;
// toml++'s own exception escaped before (found by fuzz/set_fuzz.cc).
TEST(ScenarioOverride, InvalidUtf8ValueIsAUsageErrorNamingTheOverride) {
  const std::string e = OverrideUsageError({"duration_s=\xff\xfe"});
  EXPECT_THAT(e, AllOf(StartsWith("--set duration_s=\xff\xfe: "),
                       HasSubstr("neither a TOML value nor text")));
}

TEST(ScenarioOverride, UnknownTopLevelTableIsRejected) {
  const std::string e = OverrideUsageError({"disturbanse.tones.0.amplitude=1"});
  EXPECT_THAT(e, AllOf(HasSubstr("unknown key 'disturbanse'"),
                       HasSubstr("valid top-level keys: name, summary")));
}

TEST(ScenarioOverride, IndexPastTheEndIsAUsageError) {
  const std::string e = OverrideUsageError({"disturbance.tones.5.amplitude=1"});
  EXPECT_THAT(e, HasSubstr("index 5 is past the end of 'disturbance.tones' (1 elements"));
}

TEST(ScenarioOverride, MalformedAssignmentIsAUsageError) {
  EXPECT_EQ(CaughtFrom([] { Resolve(kBase, {"duration_s"}); }).kind(), ErrorKind::kUsage);
  EXPECT_EQ(CaughtFrom([] { Resolve(kBase, {"duration_s.x=1"}); }).kind(), ErrorKind::kUsage);
  EXPECT_EQ(CaughtFrom([] { Resolve(kBase, {"a..b=1"}); }).kind(), ErrorKind::kUsage);
}

TEST(ScenarioOverride, OutOfRangeValueIsAUsageErrorNamingTheKey) {
  const Error e = CaughtFrom([] {
    ResolveScenario(kBase, "study.toml", {{"duration_s=-1", "--duration -1"}});
  });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_THAT(e.what(), AllOf(StartsWith("--duration -1: duration_s: value -1.0 is out of range"),
                              HasSubstr("(0.0, 1e+07] s")));
}

TEST(ScenarioOverride, NonNumberWhereANumberIsExpectedIsRejected) {
  const std::string e = OverrideUsageError({"duration_s=ten"});
  EXPECT_THAT(e, HasSubstr("duration_s: expected a number (s), got a string"));
}

TEST(ResolveScenario, UnknownKeyInAFileIsAnInputErrorWithFileAndLine) {
  const std::string text = std::string(kBase) + "phase = 3.0\n";
  const Error e = CaughtFrom([&] { Resolve(text); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), AllOf(StartsWith("study.toml:11: "),
                              HasSubstr("unknown key 'disturbance.tones.0.phase'")));
}

TEST(ResolveScenario, MalformedTomlIsAnInputErrorWithFileAndLine) {
  const Error e = CaughtFrom([] { Resolve("name = \"x\"\n[plant\nname = 1\n"); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), AllOf(StartsWith("study.toml:2:"), HasSubstr("malformed TOML")));
}

TEST(ResolveScenario, MissingPlantIsReported) {
  const Error e = CaughtFrom([] { Resolve("name = \"x\"\n"); });
  EXPECT_THAT(e.what(), HasSubstr("missing required table [plant]"));
}

TEST(ResolveScenario, UnknownPlantNamesTheValidOnes) {
  const Error e = CaughtFrom([] { Resolve("name = \"x\"\n[plant]\nname = \"upq\"\n"); });
  EXPECT_EQ(e.kind(), ErrorKind::kInput);
  EXPECT_THAT(e.what(), AllOf(StartsWith("study.toml:3: plant.name: "), HasSubstr("uqp")));
  const Error o = CaughtFrom([] { Resolve(kBase, {"plant.name=upq"}); });
  EXPECT_EQ(o.kind(), ErrorKind::kUsage);
}

TEST(ResolveScenario, UnknownPlantParameterIsRejected) {
  const std::string e = OverrideUsageError({"plant.parameters.stats=3"});
  EXPECT_THAT(e, HasSubstr("plant.parameters.stats"));
}

TEST(ResolveScenario, RequiredKeyIsReported) {
  const std::string e = OverrideUsageError({"excitation.type=white"});
  EXPECT_THAT(e, HasSubstr("excitation: missing required key 'rms'"));
}

// A scenario Resolve rejects: kBase with `appended` text and `sets` overrides, and the message
// its error must contain.
struct ScenarioRejection {
  const char* behaviour;  // the test's name
  const char* appended;
  std::vector<std::string> sets;
  const char* message;
};

const ScenarioRejection kScenarioRejections[] = {
    {"ToneAtOrAboveNyquistIsRejected",
     "",
     {"disturbance.tones.0.frequency_hz=500"},
     "disturbance.tones.0.frequency_hz: value 500.0 is out of range; expected [0.0, 500.0) Hz"},
    {"HarmonicsAboveNyquistAreRejected",
     "[[disturbance.harmonics]]\nfundamental_hz = 200.0\namplitudes = [1.0, 0.5, 0.2]\n",
     {},
     "harmonic 3 reaches 600.0 Hz"},
    {"UnknownEnumValueListsTheValidOnes",
     "",
     {"excitation.type=pbrs"},
     "expected one of \"none\", \"white\", \"prbs\""},
    // order belongs to prbs; with white it would be silently ignored, so it is an error.
    {"KeysOfAnotherExcitationTypeAreRejected",
     "",
     {"excitation.type=white", "excitation.rms=0.1", "excitation.order=9"},
     "unknown key 'excitation.order'; valid keys in [excitation] for type = \"white\": type, "
     "actuators, rms"},
    {"SourceBeyondThePlantsDisturbanceInputsIsRejected",
     "",
     {"disturbance.tones.0.source=2"},
     "disturbance.tones.0.source: value 2 is out of range"},
    {"ProfileTimesMustNotDecrease",
     "[[disturbance.varying_tones]]\nprofile = [[0, 10], [2, 20], [1, 30]]\namplitude = 1.0\n",
     {},
     "element 2: time 1.0 s is before the previous breakpoint's 2.0 s"},
    {"TooLongARecordIsRefused", "", {"duration_s=1e6"}, "limit 2 GB"},
    {"TooLongASettleIsRefused",
     "",
     {"settle_s=2e5"},
     "settle_s: 2e+05 s at 1000.0 Hz is more than 1e8 samples"},
};

// Shown by gtest for GetParam(), in place of the struct's bytes.
void PrintTo(const ScenarioRejection& c, std::ostream* os) { *os << c.behaviour; }

class ResolveScenarioRejects : public ::testing::TestWithParam<ScenarioRejection> {};

TEST_P(ResolveScenarioRejects, WithAMessageNamingTheProblem) {
  const ScenarioRejection& c = GetParam();
  const Error e = CaughtFrom([&] { Resolve(std::string(kBase) + c.appended, c.sets); });
  EXPECT_THAT(e.what(), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(ResolveScenario, ResolveScenarioRejects,
                         ::testing::ValuesIn(kScenarioRejections),
                         [](const ::testing::TestParamInfo<ScenarioRejection>& info) {
                           return info.param.behaviour;
                         });

TEST(ResolveScenario, SwitchingTheExcitationOffKeepsTheOtherKeys) {
  const Scenario s = ResolveBuiltinScenario("uqp-120hz", {{"excitation.type=none", "--set"}});
  EXPECT_EQ(s.excitation.type, ExcitationType::kNone);
  EXPECT_THAT(ScenarioToToml(s), HasSubstr("[excitation]\ntype = \"none\"\n\n"));
  const Error e = CaughtFrom([] {
    ResolveBuiltinScenario("uqp-120hz",
                           {{"excitation.type=none", "--set"}, {"excitation.rsm=1", "--set"}});
  });
  EXPECT_THAT(e.what(), HasSubstr("unknown key 'excitation.rsm'"));
}

TEST(ResolveScenario, ExcitationBeyondTheActuatorLimitNamesTheKey) {
  // The UQP's piezo amplifiers take +/-10 V.
  const Error e = CaughtFrom([] {
    ResolveBuiltinScenario("uqp-120hz",
                           {{"excitation.amplitude=12", "--set excitation.amplitude=12"}});
  });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_THAT(e.what(), AllOf(HasSubstr("excitation.amplitude: peak 12.0 V exceeds the actuator "
                                        "limit 10.0 V"),
                              HasSubstr("uqp")));
  const Error w = CaughtFrom([] {
    ResolveBuiltinScenario("uqp-120hz", {{"excitation={type = \"white\", rms = 3.0}", "--set"}});
  });
  EXPECT_THAT(w.what(), HasSubstr("excitation.rms: peak 12.0 V (4 x rms) exceeds"));
}

TEST(ResolveScenario, SensorArraysBroadcastAScalarAndCheckTheirLength) {
  const Scenario s = Resolve(kBase, {"sensor_disturbance.tones.0.frequency_hz=30",
                                     "sensor_disturbance.tones.0.amplitude=0.5"});
  EXPECT_EQ(s.sensor_disturbance.tones[0].amplitude, std::vector<double>({0.5, 0.5}));
  EXPECT_EQ(s.sensor_disturbance.tones[0].phase_deg, std::vector<double>({0.0, 0.0}));
  const Error e = CaughtFrom([] { Resolve(kBase, {"sensor_noise.rms=[1, 2, 3]"}); });
  EXPECT_THAT(e.what(), HasSubstr("sensor_noise.rms: expected 2 numbers (or one for all), got 3"));
}

TEST(ResolveScenario, TachometerFollowsTheDisturbanceFundamentalByDefault) {
  const std::string text = std::string(kBase) +
                           "[[disturbance.harmonics]]\nfundamental_hz = 60.0\n"
                           "amplitudes = [1.0, 0.3]\n[reference]\ntype = \"tachometer\"\n";
  const Scenario s = Resolve(text);
  EXPECT_EQ(s.reference.frequency_hz, 60.0);
  EXPECT_EQ(s.reference.waveform, TachWaveform::kPulse);
  EXPECT_EQ(s.reference.duty, 0.1);
  const Scenario v = Resolve(kBase, {"reference.type=tachometer"});
  EXPECT_EQ(v.reference.frequency_hz, 50.0);  // the first tone
}

TEST(BuiltinScenarios, EveryOneResolves) {
  const auto names = BuiltinScenarioNames();
  EXPECT_GE(names.size(), 6u);
  for (const auto& name : names) {
    const Scenario s = ResolveBuiltinScenario(name);
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.summary.empty()) << name;
  }
}

TEST(BuiltinScenarios, UnknownNameListsTheBuiltins) {
  const Error e = CaughtFrom([] { BuiltinScenarioText("uqp-12Ohz"); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_THAT(e.what(), AllOf(HasSubstr("unknown scenario 'uqp-12Ohz'"), HasSubstr("uqp-120hz"),
                              HasSubstr("naval-mount-60hz")));
}

TEST(BuiltinScenarios, UqpAndNavalMountRecordAReference) {
  for (const auto& name : BuiltinScenarioNames()) {
    const Scenario s = ResolveBuiltinScenario(name);
    if (s.plant.name == "uqp" || s.plant.name == "naval-mount") {
      EXPECT_NE(s.reference.type, ReferenceType::kNone) << name;
    }
  }
}

TEST(BuiltinScenarios, NavalMountSampleRateHoldsWholeSamplesPer60HzPeriod) {
  const Scenario s = ResolveBuiltinScenario("naval-mount-60hz");
  const double per_period = s.plant.fs_hz / 60.0;
  EXPECT_EQ(per_period, std::round(per_period));
}

TEST(BuiltinScenarios, FiveTonesAreWholePeriodsInA400SampleBatch) {
  const Scenario s = ResolveBuiltinScenario("uqp-five-tones");
  ASSERT_EQ(s.disturbance.tones.size(), 5u);
  for (const auto& t : s.disturbance.tones) {
    const double periods = t.frequency_hz * 400.0 / s.plant.fs_hz;
    EXPECT_EQ(periods, std::round(periods)) << t.frequency_hz;
  }
}

}  // namespace
}  // namespace vibiso
