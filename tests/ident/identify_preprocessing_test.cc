// Identify on records as DAQs deliver them: offsets and drift removed by --detrend, estimation
// and validation parts, unstable models refused or noted, and the model file's record of the
// trend.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "arx_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/ident/identify.h"
#include "vibiso/ident/validation.h"
#include "vibiso/plant/simulate.h"
#include "vibiso/scenario/simulate_scenario.h"

namespace vibiso {
namespace {

using testing::ExpectErrorNaming;

// Linear detrending is invariant to adding a line to the data: what is left differs only by
// rounding in the trend fit (offsets of 0.5..2 against 1e-4 V signals, N = 6000), which the
// least squares then amplifies by its condition (~1e4): 1e-6 relative in the ARX coefficients.
constexpr double kInvarianceRelTol = 1e-6;
// The 120 Hz tone estimate of two fits differing only by that rounding.
constexpr double kToneInvarianceHz = 1e-6;

const Log& Uqp120Short() {
  static const Log log =
      SimulateScenario(ResolveBuiltinScenario("uqp-120hz", {{"duration_s=3", "test duration"}}));
  return log;
}

IdentifyOptions Order(int p) {
  IdentifyOptions o;
  o.order = p;
  return o;
}

// The log as a DAQ would write it: every channel on an offset and drifting.
Log OnOffsetAndDrift(const Log& log) {
  Log raw;
  raw.u = log.u;
  raw.y = log.y;
  for (Eigen::Index k = 0; k < log.samples(); ++k) {
    const double t = static_cast<double>(k) / log.fs();
    raw.u.data.row(k).array() += 2.0 - 0.3 * t;
    raw.y.data.row(k).array() += 0.5 + 0.05 * t;
  }
  return raw;
}

double RelDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

TEST(IdentifyDetrend, LinearDetrendMakesOffsetAndDriftInvisible) {
  IdentifyOptions o = Order(8);
  o.detrend = DetrendKind::kLinear;
  const IdentifyResult clean = Identify(Uqp120Short(), o);
  const IdentifyResult raw = Identify(OnOffsetAndDrift(Uqp120Short()), o);
  const ArxModel& a = raw.clearbox->corrupted.model;
  const ArxModel& b = clean.clearbox->corrupted.model;
  for (int i = 0; i < a.order(); ++i) {
    EXPECT_LT(RelDiff(a.alpha[i], b.alpha[i]), kInvarianceRelTol) << i;
    EXPECT_LT(RelDiff(a.beta[i], b.beta[i]), kInvarianceRelTol) << i;
  }
  ASSERT_TRUE(raw.clearbox->tones && clean.clearbox->tones);
  EXPECT_NEAR(raw.clearbox->tones->tones[0].frequency_hz,
              clean.clearbox->tones->tones[0].frequency_hz, kToneInvarianceHz);
  // The trend removed is the one added (plus the clean log's own, tiny, trend).
  EXPECT_NEAR(raw.preprocessing.y_trend.offset(0) - clean.preprocessing.y_trend.offset(0), 0.5,
              1e-9);
  EXPECT_NEAR(raw.preprocessing.u_trend.slope_per_s(0) - clean.preprocessing.u_trend.slope_per_s(0),
              -0.3, 1e-9);
}

TEST(IdentifyDetrend, NotesTheOffsetAndDriftOfTheRawRecord) {
  IdentifyOptions o = Order(8);
  const IdentifyResult r = Identify(OnOffsetAndDrift(Uqp120Short()), o);
  const std::string y1 = r.output_names[0];
  bool offset = false, drift = false;
  for (const std::string& n : r.notes) {
    offset = offset || (n.rfind(y1 + ": offset", 0) == 0 &&
                        n.find("removed (--detrend mean)") != std::string::npos);
    drift = drift || (n.rfind(y1 + ": drifts", 0) == 0 &&
                      n.find("--detrend linear removes it") != std::string::npos);
  }
  EXPECT_TRUE(offset) << ::testing::PrintToString(r.notes);
  EXPECT_TRUE(drift) << ::testing::PrintToString(r.notes);
  // The simulated log itself sits on no offset: no such notes.
  for (const std::string& n : Identify(Uqp120Short(), o).notes) {
    EXPECT_EQ(n.find("offset"), std::string::npos) << n;
  }
}

// The DaISy dryer as users have it (data/daisy_dryer.dat: input on a 5 V offset, output on
// 4.9): OKID at --plant-order 6. The ARX-like regression has no constant term, so the offset
// it cannot explain spoils the model: measured -108 % free run without detrending, 46 % with the
// default mean removal (docs/cli.md, "Measured records").
Log RawDryer() {
  const Eigen::MatrixXd d = testing::ReadDatColumns("daisy_dryer.dat", 2, /*centred=*/false);
  EXPECT_EQ(d.rows(), 1000);
  Log log;
  log.u.data = d.leftCols(1);
  log.y.data = d.rightCols(1);
  log.u.fs = log.y.fs = 1.0;
  log.u.names = {"u1"};
  log.y.names = {"y1"};
  log.u.units = log.y.units = {""};
  return log;
}

TEST(IdentifyDetrend, MeanRemovalIsWhatMakesTheRawDryerIdentifiable) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kOkid;
  o.plant_order_bound = 6;
  const IdentifyResult mean = Identify(RawDryer(), o);
  o.detrend = DetrendKind::kNone;
  o.allow_unstable = true;
  const IdentifyResult none = Identify(RawDryer(), o);
  EXPECT_GT(mean.okid->validation.free_run_fit_pct(0), 40.0);
  EXPECT_LT(none.okid->validation.free_run_fit_pct(0), 0.0);
  bool hinted = false;
  for (const auto& n : none.notes)
    hinted = hinted || n.find("--detrend mean removes it") != std::string::npos;
  EXPECT_TRUE(hinted) << ::testing::PrintToString(none.notes);
}

// SLICOT's published IB01 result on the raw dryer (reference/slicot_ib01cd_dryer.txt), and its
// free-run fit % over samples [first, N) from its own initial state.
double SlicotDryerFit(const Log& raw, Eigen::Index first) {
  Eigen::VectorXd x0;
  const StateSpace sys = testing::ReadStateSpaceText(
      std::string(VIBISO_DATA_DIR) + "/../tests/ident/reference/slicot_ib01cd_dryer.txt", &x0);
  const Eigen::MatrixXd yhat = SimulateDiscrete(sys, raw.u.data, &x0);
  const Eigen::Index k = raw.samples() - first;
  return FitPercent(raw.y.data.bottomRows(k), yhat.bottomRows(k))(0);
}

TEST(IdentifyDryer, MatchesSlicotsPublishedModel) {
  const Log raw = RawDryer();
  const double slicot = SlicotDryerFit(raw, 0);
  EXPECT_NEAR(slicot, 89.13, 0.01);  // the figure the reference file states
  // n4sid at SLICOT's order on the whole raw record: the same free run within half a point
  // (SLICOT removes no mean, vibiso does and fits x(0) by least squares; the published
  // matrices carry 4 decimals).
  IdentifyOptions o;
  o.method = IdentifyMethod::kN4sid;
  o.model_order = 4;
  const IdentifyResult n4 = Identify(raw, o);
  EXPECT_NEAR(n4.subspace->validation.free_run_fit_pct(0), slicot, 0.5);
  // --order auto with the defaults (estimate on the first 2/3, validate on the rest): an ARX of
  // order 3 to 5, whose out-of-sample free run is within 6 points of what the published model,
  // fitted on the whole record, achieves on the same last third.
  IdentifyOptions a;
  a.automatic_order = true;
  const IdentifyResult cb = Identify(raw, a);
  EXPECT_GE(cb.order_selection->chosen, 3);
  EXPECT_LE(cb.order_selection->chosen, 5);
  const double slicot_last = SlicotDryerFit(raw, cb.preprocessing.validate_first);
  EXPECT_GT(cb.clearbox->validation.free_run_fit_pct(0), slicot_last - 6.0);
}

TEST(IdentifyDetrend, HighPassKeepsTheToneAndIsRecorded) {
  // A 5 Hz zero-phase high-pass on u and y leaves the 120 Hz tone (gain 1 - 3e-7 there) and the
  // plant relation above it; the model file records the cut-off for replay.
  IdentifyOptions o = Order(8);
  o.highpass_hz = 5.0;
  const IdentifyResult r = Identify(OnOffsetAndDrift(Uqp120Short()), o);
  ASSERT_TRUE(r.clearbox->tones);
  EXPECT_NEAR(r.clearbox->tones->tones[0].frequency_hz, 120.0, 0.05);
  EXPECT_EQ(r.preprocessing.highpass_hz, 5.0);
  EXPECT_EQ(r.ToJson()["preprocessing"]["highpass_hz"], 5.0);
  testing::ScratchDir dir;
  WriteModelFile(r, dir.File("m.h5"), Provenance{});
  EXPECT_EQ(ReadModelFile(dir.File("m.h5")).highpass_hz, 5.0);
  o.highpass_hz = 5000.0;  // above fs / 2
  ExpectErrorNaming([&] { Identify(Uqp120Short(), o); }, ErrorKind::kUsage, "--highpass");
}

TEST(IdentifyParts, EstimatesOnOnePartAndValidatesOnTheOther) {
  IdentifyOptions o = Order(8);
  o.estimate = "0:2";
  o.validate_on = "2:";
  const IdentifyResult r = Identify(Uqp120Short(), o);
  const double fs = Uqp120Short().fs();
  EXPECT_EQ(r.preprocessing.estimate_first, 0);
  EXPECT_EQ(r.preprocessing.estimate_count, static_cast<Eigen::Index>(2 * fs));
  EXPECT_EQ(r.preprocessing.validate_first, static_cast<Eigen::Index>(2 * fs));
  EXPECT_EQ(r.preprocessing.validate_count, static_cast<Eigen::Index>(fs));
  // The fit covers the validation part from its p-th sample, in record samples.
  EXPECT_EQ(r.clearbox->validation.first_sample, static_cast<Eigen::Index>(2 * fs) + 8);
  EXPECT_NE(r.clearbox->validation.free_run_note.find("validation part"), std::string::npos);
  EXPECT_EQ(r.clearbox->eta.data.rows(), static_cast<Eigen::Index>(2 * fs) - 8);
  EXPECT_EQ(r.clearbox->eta_first_sample, 8);
  // Out-of-sample fits of a good model are still high.
  EXPECT_GT(r.clearbox->validation.one_step_fit_pct.minCoeff(), 90.0);
}

TEST(IdentifyParts, PartsOutsideTheRecordAreUsageErrorsNamingTheOption) {
  IdentifyOptions o = Order(8);
  o.estimate = "1:9";
  ExpectErrorNaming([&] { Identify(Uqp120Short(), o); }, ErrorKind::kUsage, "--estimate",
                    "duration");
  o.estimate = "";
  o.validate_on = "2:1";
  ExpectErrorNaming([&] { Identify(Uqp120Short(), o); }, ErrorKind::kUsage, "--validate-on");
  o.validate_on = "abc";
  ExpectErrorNaming([&] { Identify(Uqp120Short(), o); }, ErrorKind::kUsage, "--validate-on");
  o.validate_on = "0:0.0001";  // less than one sample
  ExpectErrorNaming([&] { Identify(Uqp120Short(), o); }, ErrorKind::kUsage, "--validate-on",
                    "samples");
}

TEST(IdentifyParts, AConstantOutputIsAnInputErrorNamingIt) {
  Log log;
  log.u = Uqp120Short().u;
  log.y = Uqp120Short().y;
  log.y.data.col(1).setConstant(0.25);
  ExpectErrorNaming([&] { Identify(log, Order(8)); }, ErrorKind::kInput, log.y.names[1],
                    "constant");
}

// An output-only record of one growing oscillation: the AR fit is exact and its poles sit at
// |z| = 1.01 (damping -0.0064 at fs / 4: below every threshold, but growing, not a tone).
Log Growing() {
  Log log;
  const Eigen::Index n = 400;
  log.y.fs = log.u.fs = 100.0;
  log.y.data.resize(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) {
    log.y.data(k, 0) = std::pow(1.01, static_cast<double>(k)) * std::sin(M_PI / 2 * k + 0.3);
  }
  log.y.names = {"y1"};
  log.y.units = {"m"};
  log.u.data.resize(n, 0);
  return log;
}

TEST(IdentifyStability, AnUnstablePlantModelFailsNamingTheWayOut) {
  IdentifyOptions o = Order(2);
  o.detrend = DetrendKind::kNone;
  ExpectErrorNaming([&] { Identify(Growing(), o); }, ErrorKind::kNumerical, "unstable",
                    "spectral radius 1.01", "--allow-unstable");
}

TEST(IdentifyStability, AllowedUnstableModelIsNotedAndNotATone) {
  IdentifyOptions o = Order(2);
  o.detrend = DetrendKind::kNone;
  o.allow_unstable = true;
  const IdentifyResult r = Identify(Growing(), o);
  EXPECT_TRUE(r.unstable);
  EXPECT_NEAR(r.plant_spectral_radius, 1.01, 1e-9);
  for (const Mode& m : r.clearbox->modes.modes) EXPECT_FALSE(m.disturbance);
  bool noted = false;
  for (const auto& n : r.notes) noted = noted || n.find("unstable") != std::string::npos;
  EXPECT_TRUE(noted) << ::testing::PrintToString(r.notes);
  EXPECT_EQ(r.ToJson()["unstable"], true);
}

TEST(Validation, FreeRunOfAnUnstableModelReportsWhereItDiverged) {
  // An ARX with a pole at 1.5 run on bounded data: its free run leaves the data's scale (1e6 x
  // max |y|) after about log(1e6) / log(1.5) = 34 samples; the fit is NaN, not a huge number.
  ArxModel model;
  model.dt = 0.01;
  model.alpha = {Eigen::MatrixXd::Constant(1, 1, 1.5)};
  model.beta = {Eigen::MatrixXd::Constant(1, 1, 1.0)};
  Eigen::MatrixXd y(200, 1), u(200, 1);
  for (int k = 0; k < 200; ++k) {
    y(k, 0) = std::sin(0.1 * k);
    u(k, 0) = std::cos(0.3 * k);
  }
  const Validation v = ValidateArx(model, y, u, 5);
  EXPECT_GT(v.free_run_diverged_at, 20);
  EXPECT_LT(v.free_run_diverged_at, 60);
  EXPECT_TRUE(std::isnan(v.free_run_fit_pct(0)));
  EXPECT_TRUE(std::isfinite(v.one_step_fit_pct(0)));
  // A stable model's free run does not diverge.
  model.alpha[0](0, 0) = 0.5;
  EXPECT_EQ(ValidateArx(model, y, u, 5).free_run_diverged_at, -1);
}

TEST(ModelFile, RecordsTheTrendIdentifyRemoved) {
  IdentifyOptions o = Order(8);
  o.detrend = DetrendKind::kLinear;
  const IdentifyResult r = Identify(OnOffsetAndDrift(Uqp120Short()), o);
  testing::ScratchDir dir;
  const std::string path = dir.File("model.h5");
  WriteModelFile(r, path, Provenance{});
  const ModelFile mf = ReadModelFile(path);
  EXPECT_EQ(mf.y_trend.kind, DetrendKind::kLinear);
  EXPECT_EQ(mf.y_trend.offset, r.preprocessing.y_trend.offset);
  EXPECT_EQ(mf.y_trend.slope_per_s, r.preprocessing.y_trend.slope_per_s);
  EXPECT_EQ(mf.u_trend.offset, r.preprocessing.u_trend.offset);
  EXPECT_EQ(mf.eta_first_sample, r.clearbox->eta_first_sample);
}

}  // namespace
}  // namespace vibiso
