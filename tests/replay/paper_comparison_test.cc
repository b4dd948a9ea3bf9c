// The comparison of Agrawal & Chen 2004, section 4, through the user's stages (identify,
// synthesize, replay) on the built-in studies:
//   - uqp-120hz: multiple-error LMS, clear-box sine/cosine and clear-box adaptive basis all
//     bring the 120 Hz line down to the sensor-noise floor (the paper's first result);
//   - uqp-varying (Figs. 7-9): LMS with a good reference tracks the ramp, sine/cosine with
//     once-per-second frequency updates degrades during it, adaptive basis stays near the floor.
// The assertions are orderings and margins, not the figures, which docs/algorithms.md reports.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

#include "test_util.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/scenario/simulate_scenario.h"
#include "vibiso/stages/identify_stage.h"
#include "vibiso/stages/replay_stage.h"
#include "vibiso/stages/synthesize_stage.h"

namespace vibiso {
namespace {

// "At the noise floor": the 120 Hz line's power in its PSD bins is within this many dB of the
// sensor noise's power in the same bins (the noise record is known for a simulated log). A
// line that is still there shows 15-50 dB above it.
constexpr double kAtFloorDb = 3.0;
// Over the ramp, the adaptive basis must beat sine/cosine by at least this much (the issue's
// margin), and LMS with its drive reference must beat it too.
constexpr double kRampMarginDb = 10.0;
// Adaptive basis "near the floor" over the ramp: the overall residual over the sensor noise.
// Measured 9 dB over 4-6 s (the residual is a tone lagging the 40 Hz/s sweep, gone within 1 s
// after it); the uncontrolled record is 55 dB above the floor there and sine/cosine 50 dB.
constexpr double kNearFloorDb = 12.0;

const char* const kMethods[] = {"melms", "sincos", "basis"};

class PaperComparison : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScratchDir;
    const std::string d = dir_->path().string();
    for (const char* name : {"uqp-120hz", "uqp-varying"}) {
      Log log = SimulateScenario(ResolveBuiltinScenario(name));
      WriteLog(log, d + "/" + name + ".h5");
    }
    IdentifyRequest id;
    id.log = d + "/uqp-120hz.h5";
    id.order = "20";
    id.output = d + "/model.h5";
    id.progress = false;
    RunIdentify(id);
    steady_ = new std::map<std::string, ReplaySummary>;
    varying_ = new std::map<std::string, ReplaySummary>;
    for (const char* m : kMethods) {
      for (const char* name : {"uqp-120hz", "uqp-varying"}) {
        const std::string tag = std::string(m) + "-" + name;
        SynthesizeRequest s;
        s.model = d + "/model.h5";
        s.method = FeedforwardMethodFromString(m, "method");
        if (std::string(m) == "melms") {
          // The drive reference of each log sets the step; the error is weighted to the band of
          // the disturbance so the plant's suspension modes stay out of the adaptation loop
          // (docs/algorithms.md, "Multiple-error LMS").
          s.log = d + "/" + name + ".h5";
          s.error_band = std::make_pair(80.0, 180.0);
          s.mu_fraction = 0.01;
        }
        s.output = d + "/ff-" + tag + ".h5";
        s.progress = false;
        RunSynthesize(s);
        ReplayRequest r;
        r.model = s.model;
        r.ff = s.output;
        r.log = d + "/" + name + ".h5";
        r.output = d + "/replay-" + tag + ".h5";
        r.progress = false;
        if (std::string(name) == "uqp-varying") {
          r.eval_windows = {"before=2:4", "ramp=4:6"};
          r.tones_hz = {100.0};
          (*varying_)[m] = RunReplay(r);
        } else {
          (*steady_)[m] = RunReplay(r);
        }
      }
    }
  }
  static void TearDownTestSuite() {
    delete steady_;
    delete varying_;
    delete dir_;
  }

  static const WindowMetrics& Window(const ReplaySummary& s, const std::string& name) {
    for (const auto& w : s.metrics.windows) {
      if (w.name == name) return w;
    }
    ADD_FAILURE() << "no window " << name;
    return s.metrics.steady;
  }

  static testing::ScratchDir* dir_;
  static std::map<std::string, ReplaySummary>* steady_;
  static std::map<std::string, ReplaySummary>* varying_;
};

testing::ScratchDir* PaperComparison::dir_ = nullptr;
std::map<std::string, ReplaySummary>* PaperComparison::steady_ = nullptr;
std::map<std::string, ReplaySummary>* PaperComparison::varying_ = nullptr;

TEST_F(PaperComparison, AllThreeBringThe120HzLineToTheNoiseFloor) {
  for (const char* m : kMethods) {
    const ReplaySummary& s = steady_->at(m);
    ASSERT_EQ(s.status, "ok") << m;
    ASSERT_EQ(s.metrics.steady.tones.size(), 1u) << m;
    const ToneMetrics& t = s.metrics.steady.tones[0];
    EXPECT_NEAR(t.frequency_hz, 120.0, 0.05) << m;
    EXPECT_LT(t.overall.after_over_floor_db, kAtFloorDb)
        << m << ": the 120 Hz line is " << t.overall.after_over_floor_db
        << " dB above the noise floor after a " << t.overall.tone_reduction_db << " dB reduction";
    EXPECT_GT(t.overall.tone_reduction_db, 40.0) << m;
  }
}

TEST_F(PaperComparison, AdaptiveBasisBeatsSineCosineOverTheRamp) {
  const double basis = Window(varying_->at("basis"), "ramp").overall.attenuation_db;
  const double sincos = Window(varying_->at("sincos"), "ramp").overall.attenuation_db;
  EXPECT_GT(basis, sincos + kRampMarginDb)
      << "basis " << basis << " dB, sincos " << sincos << " dB";
}

TEST_F(PaperComparison, AdaptiveBasisStaysNearTheFloorOverTheRamp) {
  const SensorLevels& o = Window(varying_->at("basis"), "ramp").overall;
  EXPECT_LT(o.residual_over_noise_db, kNearFloorDb)
      << "attenuation " << o.attenuation_db << " dB, " << o.residual_over_noise_db
      << " dB over the noise";
}

TEST_F(PaperComparison, LmsWithItsDriveReferenceTracksTheRamp) {
  const double lms = Window(varying_->at("melms"), "ramp").overall.attenuation_db;
  const double sincos = Window(varying_->at("sincos"), "ramp").overall.attenuation_db;
  EXPECT_GT(lms, sincos + kRampMarginDb) << "melms " << lms << " dB, sincos " << sincos << " dB";
}

TEST_F(PaperComparison, SineCosineDegradesDuringTheRampAfterCancellingTheHold) {
  const ReplaySummary& s = varying_->at("sincos");
  const double hold = Window(s, "before").overall.attenuation_db;
  const double ramp = Window(s, "ramp").overall.attenuation_db;
  EXPECT_GT(hold, 30.0) << "sincos cancels the 100 Hz hold once its estimate has caught up";
  EXPECT_GT(hold - ramp, kRampMarginDb) << "hold " << hold << " dB, ramp " << ramp << " dB";
}

}  // namespace
}  // namespace vibiso
