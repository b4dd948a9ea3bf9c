// The identify stage end to end on simulated logs with known truth (issue 3, "What must be
// shown"), and the model file round trip.
#include "vibiso/ident/identify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/ident/canonical.h"
#include "vibiso/plant/frequency_response.h"
#include "vibiso/scenario/simulate_scenario.h"
#include "vibiso/stages/identify_stage.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// The requirement for the modal estimate of the uqp-120hz tone.
constexpr double kModalToneTolHz = 0.05;
// Ceres refinement on eta at this SNR (tone ~0.5 mV, noise 2 uV, 5-10 s): the reported standard
// errors are ~1e-5 Hz; 1e-3 Hz is the bar for refined tones.
constexpr double kRefinedToneTolHz = 1e-3;
// Disturbance-free ARX (p = 20, 5 s) vs the true plant, relative |G_id - G| / |G| (Frobenius),
// 20 Hz .. 1 kHz (from the first strut mode up): measured at most ~2 % near the 20-40 Hz strut
// modes, 0.1-0.7 % above 60 Hz. Below ~15 Hz (geophone corner at 4.5 Hz, bus rigid-body modes
// at 6-11 Hz with tiny residues and periods of 100-160 ms against the ARX's 10 ms memory) the
// fit is poor (7 % at 15 Hz, 60-98 % at 5-12 Hz): docs/algorithms.md says so.
constexpr double kFrfRelTol = 0.05;
// eta vs the truth's disturbance filtered by Abar(q) (eq. 15): the difference is the filtered
// sensor noise plus the plant-model error acting on u; measured ~2 % of eta's RMS.
constexpr double kEtaRelTol = 0.1;

Log Simulate(const std::string& name, double duration_s) {
  const Scenario s =
      ResolveBuiltinScenario(name, {{"duration_s=" + std::to_string(duration_s), "test duration"}});
  return SimulateScenario(s);
}

const Log& Uqp120() {
  static const Log log = Simulate("uqp-120hz", 5.0);
  return log;
}

IdentifyOptions ClearBox(int plant_order, int tones) {
  IdentifyOptions o;
  o.plant_order_bound = plant_order;
  o.tone_bound = tones;
  return o;
}

const IdentifyResult& Uqp120Result() {
  static const IdentifyResult r = Identify(Uqp120(), ClearBox(38, 1));
  return r;
}

std::vector<const Mode*> Disturbances(const ClearBoxResult& cb) {
  std::vector<const Mode*> out;
  for (const Mode& m : cb.modes.modes) {
    if (m.disturbance && m.pair >= 0 && m.z.imag() > 0) out.push_back(&m);
  }
  return out;
}

TEST(IdentifyClearBox, FindsThe120HzToneAndOnlyIt) {
  const IdentifyResult& r = Uqp120Result();
  ASSERT_TRUE(r.clearbox.has_value());
  EXPECT_EQ(r.clearbox->corrupted.model.order(), 7);  // eq. (10): ceil((38 + 2 + 1) / 6)
  const auto d = Disturbances(*r.clearbox);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0]->frequency_hz, 120.0, kModalToneTolHz);
  // Every mode flagged is the tone's pair: no plant mode is called a disturbance.
  int flagged = 0;
  for (const Mode& m : r.clearbox->modes.modes) flagged += m.disturbance ? 1 : 0;
  EXPECT_EQ(flagged, 2);
  EXPECT_EQ(r.clearbox->disturbance_free.removed_modes, 2);
}

TEST(IdentifyClearBox, RefinesThe120HzToneWithCeres) {
  const IdentifyResult& r = Uqp120Result();
  ASSERT_TRUE(r.clearbox->tones.has_value());
  ASSERT_EQ(r.clearbox->tones->tones.size(), 1u);
  const ToneEstimate& t = r.clearbox->tones->tones[0];
  EXPECT_TRUE(t.converged);
  EXPECT_NEAR(t.frequency_hz, 120.0, kRefinedToneTolHz);
  EXPECT_GT(t.frequency_se_hz, 0.0);
}

// The tone referred to the sensors (Abar(e^iw)^-1 applied to eta's tone) matches the truth's
// disturbance at 120 Hz, which a DFT over whole periods measures exactly.
TEST(IdentifyClearBox, SensorToneAmplitudesMatchTheTruth) {
  const IdentifyResult& r = Uqp120Result();
  const Log& log = Uqp120();
  ASSERT_EQ(r.clearbox->sensor_tones.size(), 1u);
  const SensorTone& st = r.clearbox->sensor_tones[0];
  const Eigen::MatrixXd& d = log.truth->disturbance.data;
  const Eigen::Index n = d.rows() - d.rows() % 50;  // whole 120 Hz periods at 2 kHz (50 / 3)
  for (Eigen::Index c = 0; c < d.cols(); ++c) {
    std::complex<double> acc = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      acc += d(k, c) * std::polar(1.0, -2.0 * M_PI * 120.0 * static_cast<double>(k) / log.fs());
    }
    const double amplitude = 2.0 * std::abs(acc) / static_cast<double>(n);
    EXPECT_NEAR(st.amplitude(c), amplitude, 0.02 * amplitude) << "output " << c;
  }
}

TEST(IdentifyClearBox, DisturbanceFreeModelMatchesTheTruePlantAcrossTheBand) {
  IdentifyOptions o;
  o.order = 20;
  o.refine_tones = false;
  const IdentifyResult r = Identify(Uqp120(), o);
  const StateSpace model = ArxCanonical(r.clearbox->disturbance_free.model);
  const StateSpace corrupted = ArxCanonical(r.clearbox->corrupted.model);
  const StateSpace& truth = *Uqp120().truth->plant;
  double worst = 0.0;
  for (double f = 20.0; f <= 1000.0; f += 5.0) {
    const Eigen::MatrixXcd g = FrequencyResponse(truth, f);
    const Eigen::MatrixXcd h = FrequencyResponse(model, f);
    worst = std::max(worst, (h - g).norm() / g.norm());
  }
  EXPECT_LT(worst, kFrfRelTol);
  RecordProperty("worst_relative_error_20_1000_hz", std::to_string(worst));
  // Near the tone the corrupted model carries the disturbance pole; the disturbance-free one
  // does not, so it is the closer of the two there.
  const double f = 121.0;
  const Eigen::MatrixXcd g = FrequencyResponse(truth, f);
  EXPECT_LT((FrequencyResponse(model, f) - g).norm(), (FrequencyResponse(corrupted, f) - g).norm());
}

TEST(IdentifyClearBox, EtaIsTheTruthDisturbanceFilteredByEq15) {
  const IdentifyResult& r = Uqp120Result();
  const Log& log = Uqp120();
  const ArxModel& free = r.clearbox->disturbance_free.model;
  const int p = free.order();
  // eta_truth(k) = d(k) - sum alpha_bar_i d(k - i): eq. (16) applied to the disturbance alone.
  ArxModel no_input = free;
  for (auto& b : no_input.beta) b.setZero();
  const Eigen::MatrixXd zeros = Eigen::MatrixXd::Zero(log.samples(), log.u.channels());
  const Eigen::MatrixXd eta_truth = DisturbanceEffect(no_input, log.truth->disturbance.data, zeros);
  const Eigen::MatrixXd& eta = r.clearbox->eta.data;
  ASSERT_EQ(eta.rows(), log.samples() - p);
  EXPECT_LT((eta - eta_truth).norm() / eta_truth.norm(), kEtaRelTol);
}

TEST(IdentifyClearBox, ValidationFitsAreHighOnTheIdentificationLog) {
  const IdentifyResult& r = Uqp120Result();
  const Validation& v = r.clearbox->validation;
  ASSERT_EQ(v.one_step_fit_pct.size(), 6);
  for (Eigen::Index c = 0; c < 6; ++c) EXPECT_GT(v.one_step_fit_pct(c), 90.0) << c;
  EXPECT_NE(v.free_run_note.find("first"), std::string::npos) << v.free_run_note;
}

TEST(IdentifyClearBox, FindsAllFiveTonesAtAHighOrderWithTheGapRule) {
  const Log log = Simulate("uqp-five-tones", 10.0);
  IdentifyOptions o;
  o.order = 80;  // eq. (10) gives 9, far too low for five close tones at 2 kHz
  o.automatic_threshold = true;
  o.refine_tones = true;
  const IdentifyResult r = Identify(log, o);
  const auto d = Disturbances(*r.clearbox);
  ASSERT_EQ(d.size(), 5u);
  const double truth[] = {60.0, 75.0, 95.0, 120.0, 150.0};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(d[i]->frequency_hz, truth[i], kModalToneTolHz) << i;
  ASSERT_TRUE(r.clearbox->tones.has_value());
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.clearbox->tones->tones[i].frequency_hz, truth[i], kRefinedToneTolHz) << i;
  }
}

TEST(IdentifyClearBox, WorksOutputOnly) {
  Log log = Uqp120();
  log.u.data.resize(log.samples(), 0);
  log.u.names.clear();
  log.u.units.clear();
  IdentifyOptions o;
  o.order = 20;
  const IdentifyResult r = Identify(log, o);
  const auto d = Disturbances(*r.clearbox);
  ASSERT_GE(d.size(), 1u);
  bool found = false;
  for (const Mode* m : d) found = found || std::abs(m->frequency_hz - 120.0) < kModalToneTolHz;
  EXPECT_TRUE(found);
}

TEST(IdentifyStage, RejectsMethodsThatNeedInputsOnAnOutputOnlyLog) {
  Log log = Uqp120();
  log.u.data.resize(log.samples(), 0);
  log.u.names.clear();
  log.u.units.clear();
  for (IdentifyMethod m : {IdentifyMethod::kOkid, IdentifyMethod::kFrf}) {
    IdentifyOptions o = ClearBox(38, 1);
    o.method = m;
    ExpectErrorNaming([&] { Identify(log, o); }, ErrorKind::kInput, "no input channels");
  }
}

TEST(IdentifyStage, RejectsAnOrderTooLargeForTheRecord) {
  Log log = Uqp120();
  log.u.data.conservativeResize(200, Eigen::NoChange);
  log.y.data.conservativeResize(200, Eigen::NoChange);
  IdentifyOptions o;
  o.order = 30;  // 360 regressors from 170 equations
  ExpectErrorNaming([&] { Identify(log, o); }, ErrorKind::kInput, "too few samples");
}

TEST(IdentifyStage, RejectsAnUnexcitedInput) {
  // A constant input carries nothing to identify through: refused before any fit, naming it.
  Log log = Uqp120();
  log.u.data.col(2).setZero();
  IdentifyOptions o = ClearBox(38, 1);
  ExpectErrorNaming([&] { Identify(log, o); }, ErrorKind::kInput, log.u.names[2], "constant");
}

TEST(IdentifyOptions, NeedAnOrderOrAPlantOrderBound) {
  IdentifyOptions o;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("--plant-order"), std::string::npos) << why;
  o.plant_order_bound = 4;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.damping_threshold = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("--damping-threshold"), std::string::npos) << why;
}

TEST(IdentifyOptions, StudyTableSetsOptionsAndRejectsUnknownKeys) {
  IdentifyOptions o;
  ApplyIdentifyToml(
      "name = \"s\"\n[identify]\nmethod = \"okid\"\norder = 12\ndamping_threshold = \"auto\"\n"
      "fir_taps = 64\n",
      "study.toml", &o);
  EXPECT_EQ(o.method, IdentifyMethod::kOkid);
  EXPECT_EQ(o.order, 12);
  EXPECT_TRUE(o.automatic_threshold);
  EXPECT_EQ(o.fir_taps, 64);
  ExpectErrorNaming([&] { ApplyIdentifyToml("[identify]\nordr = 3\n", "study.toml", &o); },
                    ErrorKind::kInput, "ordr");
}

TEST(ModelFile, RoundTripsTheClearBoxModel) {
  const IdentifyResult& r = Uqp120Result();
  testing::ScratchDir dir;
  const std::string path = dir.File("model.h5");
  Provenance p;
  p.command_line = "test";
  WriteModelFile(r, path, p);
  const ModelFile mf = ReadModelFile(path);
  EXPECT_EQ(mf.method, "clearbox");
  EXPECT_EQ(mf.fs, r.fs);
  EXPECT_EQ(mf.output_names, r.output_names);
  ASSERT_TRUE(mf.disturbance_free.has_value());
  const ArxModel& a = *mf.disturbance_free;
  const ArxModel& b = r.clearbox->disturbance_free.model;
  ASSERT_EQ(a.order(), b.order());
  for (int i = 0; i < a.order(); ++i) {
    EXPECT_EQ(a.alpha[i], b.alpha[i]);  // bit-exact: float64 on disk
    EXPECT_EQ(a.beta[i], b.beta[i]);
  }
  ASSERT_TRUE(mf.eta.has_value());
  EXPECT_EQ(mf.eta->data, r.clearbox->eta.data);
  EXPECT_EQ(mf.eta_first_sample, b.order());
  ASSERT_EQ(mf.tones.size(), 1u);
  EXPECT_EQ(mf.tones[0].amplitude, r.clearbox->sensor_tones[0].amplitude);
  EXPECT_EQ(mf.provenance.command_line, "test");
}

TEST(ModelFile, ReadingALogAsAModelNamesTheSchema) {
  testing::ScratchDir dir;
  const std::string path = dir.File("log.h5");
  WriteLog(Uqp120(), path);
  ExpectErrorNaming([&] { ReadModelFile(path); }, ErrorKind::kInput, "vibiso.log");
}

}  // namespace
}  // namespace vibiso
