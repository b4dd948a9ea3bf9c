#include "vibiso/scenario/simulate_scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <complex>
#include <filesystem>
#include <fstream>

#include "plant/plant_test_util.h"
#include "spectrum_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/plant/builtin.h"
#include "vibiso/plant/c2d.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/plant/simulate.h"
#include "vibiso/stages/simulate_stage.h"

namespace vibiso {
namespace {

using testing::DftBin;
using testing::ExpectErrorNaming;
using ::testing::HasSubstr;
using testing::ScratchDir;

// y is formed as (G u + disturbance) + noise in the same order the test re-adds them, and the
// simulation is blocked without changing any sum, so superposition holds bit for bit.
constexpr double kSuperpositionTol = 0.0;
// A steady-state tone response vs. |G_w(e^{j w dt})| A: rounding of a 40000-sample simulation of
// a lightly damped model, relative.
constexpr double kToneResponseRelTol = 1e-6;

Scenario Short(const std::string& name, double duration_s, std::vector<std::string> sets = {}) {
  std::vector<ScenarioOverride> o;
  for (auto& s : sets) o.push_back({s, "--set " + s});
  o.push_back({"duration_s=" + FormatNumber(duration_s), "--duration"});
  return ResolveBuiltinScenario(name, o);
}

TEST(SimulateScenario, OutputIsPlantOnUPlusDisturbancePlusNoiseExactly) {
  for (const std::string name : {"random-mimo-small", "uqp-120hz"}) {
    const Log log = SimulateScenario(Short(name, 0.5));
    ASSERT_TRUE(log.truth && log.truth->plant);
    // Re-simulate the recorded truth plant on the recorded u in one go, from rest.
    const Eigen::MatrixXd gu = SimulateDiscrete(*log.truth->plant, log.u.data);
    const Eigen::MatrixXd sum = (gu + log.truth->disturbance.data) + log.truth->sensor_noise.data;
    EXPECT_LE((log.y.data - sum).cwiseAbs().maxCoeff(), kSuperpositionTol) << name;
    EXPECT_GT(log.u.data.cwiseAbs().maxCoeff(), 0.0) << name;  // the excitation is really there
  }
}

TEST(SimulateScenario, TruthPlantIsTheZohDiscretisationOfThePlant) {
  const Scenario s = Short("uqp-120hz", 0.1);
  const Log log = SimulateScenario(s);
  const PlantModel model = MakeBuiltinPlant(s.plant.name, s.plant.parameters);
  const StateSpace expected = DiscretizeZoh(model.plant, 1.0 / s.plant.fs_hz);
  const StateSpace& got = *log.truth->plant;
  EXPECT_EQ(got.A, expected.A);
  EXPECT_EQ(got.B, expected.B);
  EXPECT_EQ(got.C, expected.C);
  EXPECT_EQ(got.D, expected.D);
  EXPECT_EQ(got.dt, 1.0 / s.plant.fs_hz);
  EXPECT_EQ(got.input_names, model.plant.input_names);
}

TEST(SimulateScenario, SameSeedIsBitIdenticalAndAnotherSeedChangesOnlyTheNoise) {
  const Scenario a = Short("random-mimo-small", 0.5);
  Scenario b = a;
  b.seed = 2;
  const Log la1 = SimulateScenario(a), la2 = SimulateScenario(a), lb = SimulateScenario(b);
  EXPECT_EQ(la1.y.data, la2.y.data);
  EXPECT_EQ(la1.u.data, la2.u.data);
  EXPECT_EQ(la1.x->data, la2.x->data);
  EXPECT_EQ(la1.truth->disturbance.data, la2.truth->disturbance.data);
  EXPECT_NE(la1.truth->sensor_noise.data, lb.truth->sensor_noise.data);
  EXPECT_NE(la1.u.data, lb.u.data);  // white excitation is random too
  EXPECT_NE(la1.y.data, lb.y.data);
}

TEST(SimulateScenario, DeterministicPartsDoNotDependOnTheSeed) {
  // uqp-120hz: a tone and a PRBS, no disturbance noise: only the sensor noise changes.
  const Scenario a = Short("uqp-120hz", 0.2);
  Scenario b = a;
  b.seed = 12345;
  const Log la = SimulateScenario(a), lb = SimulateScenario(b);
  EXPECT_EQ(la.u.data, lb.u.data);
  EXPECT_EQ(la.truth->disturbance.data, lb.truth->disturbance.data);
  EXPECT_NE(la.truth->sensor_noise.data, lb.truth->sensor_noise.data);
}

TEST(SimulateScenario, BlockSizeDoesNotChangeTheResult) {
  const Scenario s = Short("random-mimo-small", 0.7, {"settle_s=0.3"});
  SimulateScenarioOptions big, small;
  small.block_rows = 97;
  const Log a = SimulateScenario(s, big), b = SimulateScenario(s, small);
  EXPECT_EQ(a.y.data, b.y.data);
  EXPECT_EQ(a.truth->disturbance.data, b.truth->disturbance.data);
}

TEST(SimulateScenario, ResolvedScenarioTextReproducesTheLog) {
  const Scenario s = Short("uqp-varying", 0.3);
  const Log a = SimulateScenario(s);
  const Scenario again = ResolveScenario(a.truth->scenario, "truth/scenario");
  const Log b = SimulateScenario(again);
  EXPECT_EQ(a.y.data, b.y.data);
  EXPECT_EQ(a.x->data, b.x->data);
  EXPECT_EQ(a.provenance.options, a.truth->scenario);
}

TEST(SimulateScenario, SteadyToneResponseMatchesTheDisturbancePathFrequencyResponse) {
  // One 120 Hz shaker tone on the UQP, no noise or excitation; after settling, each sensor's
  // disturbance is |G_w(f)| A sin(...) with G_w the discrete w -> y response.
  const Scenario s =
      Short("uqp-120hz", 1.0, {"settle_s=20", "sensor_noise.rms=0", "excitation.type=none"});
  const Log log = SimulateScenario(s);
  const PlantModel model = MakeBuiltinPlant(s.plant.name, s.plant.parameters);
  const DiscretePlant dp = DiscretizePlantZoh(model, 1.0 / s.plant.fs_hz);
  const Eigen::MatrixXcd G = FrequencyResponse(testing::DisturbancePath(dp), 120.0);
  const double amplitude = s.disturbance.tones[0].amplitude;
  const Eigen::Index n = log.samples();  // 2000 samples = 120 whole periods
  for (Eigen::Index i = 0; i < log.y.channels(); ++i) {
    const std::complex<double> X = DftBin(log.truth->disturbance.data.col(i), 120.0 * n / 2000.0);
    const double measured = 2.0 * std::abs(X) / static_cast<double>(n);
    const double expected = std::abs(G(i, 0)) * amplitude;
    EXPECT_NEAR(measured, expected, kToneResponseRelTol * expected) << "sensor " << i;
  }
  EXPECT_EQ(log.y.data, log.truth->disturbance.data);  // nothing else is added
}

TEST(SimulateScenario, SensorTonesAndBiasAreAddedAtTheSensorsExactly) {
  const Scenario s =
      Short("random-mimo-small", 0.25,
            {"disturbance={}", "sensor_noise.rms=0", "excitation.type=none", "reference.type=none",
             "sensor_disturbance.bias=[0.5, -0.25]",
             "sensor_disturbance.tones.0={frequency_hz = 40.0, amplitude = [1.0, 0.0],"
             " phase_deg = [90.0, 0.0]}"});
  const Log log = SimulateScenario(s);
  EXPECT_FALSE(log.x.has_value());
  for (Eigen::Index k = 0; k < log.samples(); ++k) {
    const double t = static_cast<double>(k) / 1000.0;
    ASSERT_NEAR(log.y.data(k, 0), 0.5 + std::cos(2 * M_PI * 40.0 * t), 1e-12) << k;
    ASSERT_EQ(log.y.data(k, 1), -0.25) << k;
  }
}

TEST(SimulateScenario, DriveReferenceIsTheDisturbanceSourceSignal) {
  const Scenario s = Short("uqp-120hz", 0.1);
  const Log log = SimulateScenario(s);
  ASSERT_TRUE(log.x.has_value());
  ASSERT_EQ(log.x->channels(), 1);
  EXPECT_EQ(log.x->units[0], "N");
  for (Eigen::Index k = 0; k < log.samples(); ++k) {
    ASSERT_NEAR(log.x->data(k, 0), 20.0 * std::sin(2 * M_PI * 120.0 * k / 2000.0), 1e-12);
  }
}

TEST(SimulateScenario, EveryBuiltinSimulatesAShortRecordWithFiniteOutput) {
  for (const auto& name : BuiltinScenarioNames()) {
    const Scenario s = Short(name, 0.2, {"settle_s=0.1"});
    const Log log = SimulateScenario(s);
    EXPECT_NO_THROW(log.Validate(name)) << name;  // shapes, rates and finite values
    EXPECT_EQ(log.samples(), s.samples()) << name;
    EXPECT_GT(log.truth->disturbance.data.cwiseAbs().maxCoeff(), 0.0) << name;
    EXPECT_FALSE(log.truth->description.empty()) << name;
  }
}

TEST(RunSimulate, WritesALogThatReadsBack) {
  ScratchDir dir;
  SimulateRequest req;
  req.scenario = "random-mimo-small";
  req.duration = "0.25";
  req.seed = "3";
  req.output = dir.File("log.h5");
  req.command_line = "vibiso simulate --scenario random-mimo-small";
  req.progress = false;
  const SimulateSummary sum = RunSimulate(req);
  EXPECT_EQ(sum.samples, 250);
  const Log log = ReadLog(req.output);
  EXPECT_EQ(log.samples(), 250);
  ASSERT_TRUE(log.truth.has_value());
  EXPECT_THAT(log.truth->scenario, HasSubstr("seed = 3\n"));
  EXPECT_EQ(log.provenance.command_line, req.command_line);
  EXPECT_NEAR(sum.y_rms(0), log.y.Rms()(0), 0.0);
}

TEST(RunSimulate, MissingOutputDirectoryIsAnOutputErrorAndWritesNothing) {
  ScratchDir dir;
  SimulateRequest req;
  req.scenario = "random-mimo-small";
  req.output = dir.File("missing/log.h5");
  req.progress = false;
  ExpectErrorNaming([&] { RunSimulate(req); }, ErrorKind::kOutput, "does not exist");
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(RunSimulate, ReadsAScenarioFileAndRecordsItsChecksum) {
  ScratchDir dir;
  const std::string path = dir.File("mine.toml");
  std::ofstream(path) << "[plant]\nname = \"random-mimo\"\n[[disturbance.tones]]\n"
                         "frequency_hz = 10.0\namplitude = 1.0\n";
  SimulateRequest req;
  req.scenario = path;
  req.duration = "0.1";
  req.output = dir.File("log.h5");
  req.progress = false;
  const SimulateSummary sum = RunSimulate(req);
  EXPECT_EQ(sum.scenario, "mine");  // the file's stem when it has no name
  const Log log = ReadLog(req.output);
  ASSERT_EQ(log.provenance.inputs.size(), 1u);
  EXPECT_EQ(log.provenance.inputs[0].path, path);
  EXPECT_EQ(log.provenance.inputs[0].sha256.size(), 64u);
}

TEST(RunSimulate, RefusesToOverwriteTheScenarioFile) {
  ScratchDir dir;
  const std::string path = dir.File("mine.toml");
  std::ofstream(path) << "[plant]\nname = \"random-mimo\"\n";
  SimulateRequest req;
  req.scenario = path;
  req.duration = "0.1";
  req.output = path;
  req.progress = false;
  try {
    RunSimulate(req);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
  }
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "[plant]");
}

TEST(IsScenarioFile, TellsFilesFromBuiltinNames) {
  EXPECT_TRUE(IsScenarioFile("data/scenarios/x.toml"));
  EXPECT_TRUE(IsScenarioFile("x.toml"));
  EXPECT_TRUE(IsScenarioFile("./x"));
  EXPECT_FALSE(IsScenarioFile("uqp-120hz"));
}

}  // namespace
}  // namespace vibiso
