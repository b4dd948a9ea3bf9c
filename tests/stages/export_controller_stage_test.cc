// `vibiso export controller` on a real study: uqp-120hz simulated, identified, each supported
// method synthesised and replayed by the stages (sincos without tracking, basis, melms with and
// without --error-band, fdcb, causal adjoint); the C the export stage writes, fed the replay's
// record (x(k), y(k), u_applied(k)), reproduces the replay's commands u_command(k).
#include "vibiso/stages/export_controller_stage.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "files/export/generated_c_runner.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/stages/identify_stage.h"
#include "vibiso/stages/lqff_stage.h"
#include "vibiso/stages/replay_stage.h"
#include "vibiso/stages/simulate_stage.h"
#include "vibiso/stages/synthesize_stage.h"

namespace vibiso {
namespace {

using testing::ScratchDir;

// As tests/files/export: the library's arithmetic in the library's order up to the summation
// order inside matrix products, here at the UQP's sizes (6 x 6, ARX order 20, 64-tap LMS).
constexpr double kReplayExportAgreement = 1e-9;

std::string ReadText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class ExportControllerStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    SimulateRequest sim;
    sim.scenario = "uqp-120hz";
    sim.duration = "2";
    sim.output = dir_->File("log.h5");
    sim.progress = false;
    RunSimulate(sim);
    IdentifyRequest id;
    id.log = sim.output;
    id.order = "20";
    id.output = dir_->File("model.h5");
    id.progress = false;
    RunIdentify(id);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  // Synthesises `method`, replays it, exports it as C and runs the C on the replay's record.
  void ExpectCReproducesReplay(SynthesizeRequest syn, const std::string& tag) {
    syn.model = dir_->File("model.h5");
    syn.output = dir_->File(tag + ".h5");
    syn.progress = false;
    RunSynthesize(syn);
    ReplayRequest rep;
    rep.model = syn.model;
    rep.ff = syn.output;
    rep.log = dir_->File("log.h5");
    rep.output = dir_->File(tag + "_replay.h5");
    rep.progress = false;
    RunReplay(rep);
    ExpectCReproduces(rep.ff, rep.output,
                      syn.method == FeedforwardMethod::kMeLms ? rep.output : std::string(), tag);
  }

  // Exports the design `ff` as C and runs the C on the record of the replay file `replay`.
  // x_file: the file whose /x is the reference ("" = none).
  void ExpectCReproduces(const std::string& ff, const std::string& replay,
                         const std::string& x_file, const std::string& tag) {
    testing::ControllerRecord r;
    {
      h5::File f(replay, h5::File::Mode::kRead);
      r.y = f.ReadMatrix("y");
      r.u_applied = f.ReadMatrix("u");
      r.u = f.ReadMatrix("u_command");
    }
    r.x = Eigen::MatrixXd(r.y.rows(), 0);
    if (!x_file.empty()) r.x = h5::File(x_file, h5::File::Mode::kRead).ReadMatrix("x");
    ExportControllerRequest ex;
    ex.design = ff;
    ex.format = "c";
    ex.output = dir_->File(tag);
    ex.progress = false;
    const ExportControllerSummary s = RunExportController(ex);
    ASSERT_EQ(s.files.size(), 2u);
    GeneratedC g;
    g.header = ReadText(s.files[0]);
    g.source = ReadText(s.files[1]);
    ASSERT_GT(r.u.cwiseAbs().maxCoeff(), 0.0) << "the replay's commands are all zero";
    const Eigen::MatrixXd u = testing::RunGenerated(g, tag, r);
    const double agreement = testing::Disagreement(u, r.u);
    EXPECT_LT(agreement, kReplayExportAgreement) << tag;
    std::printf(
        "[ %s ] replay %lld samples, %lld x %lld: max |u_c - u_replay| / max |u| "
        "= %.3g; %lld multiply-adds per sample\n",
        tag.c_str(), static_cast<long long>(r.y.rows()), static_cast<long long>(r.u.cols()),
        static_cast<long long>(r.y.cols()), agreement,
        s.cost["per_sample"]["multiply_adds"].get<long long>());
  }

  static ScratchDir* dir_;
};

ScratchDir* ExportControllerStageTest::dir_ = nullptr;

TEST_F(ExportControllerStageTest, SineCosineCReproducesTheReplay) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kSineCosine;
  s.no_tracking = true;
  ExpectCReproducesReplay(s, "sincos");
}

TEST_F(ExportControllerStageTest, AdaptiveBasisCReproducesTheReplay) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kAdaptiveBasis;
  ExpectCReproducesReplay(s, "basis");
}

TEST_F(ExportControllerStageTest, MeLmsCReproducesTheReplay) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kMeLms;
  s.log = dir_->File("log.h5");
  ExpectCReproducesReplay(s, "melms");
}

// The UQP's usual melms design: the error weighting's band-pass around the 120 Hz tone
// (`vibiso synthesize --method melms --error-band 80:180`, as the project's pipelines use).
TEST_F(ExportControllerStageTest, MeLmsWithErrorBandCReproducesTheReplay) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kMeLms;
  s.log = dir_->File("log.h5");
  s.error_band = std::make_pair(80.0, 180.0);
  ExpectCReproducesReplay(s, "melms_band");
}

TEST_F(ExportControllerStageTest, FdcbCReproducesTheReplay) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kFrequencyDomainClearBox;
  ExpectCReproducesReplay(s, "fdcb");
}

TEST_F(ExportControllerStageTest, AdjointCReproducesTheReplay) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kAdjoint;
  s.period = 50;  // three periods of 120 Hz at 2 kHz
  ExpectCReproducesReplay(s, "adjoint");
}

// lqff on sdof-microgravity (as tests/cli/lqff_test.sh): the LQR + feedforward design, replayed
// without a model file (the derivative terms are covered in tests/files/export: at 50 Hz their
// backward differences make this loop diverge).
TEST_F(ExportControllerStageTest, LqffCReproducesTheReplay) {
  SimulateRequest sim;
  sim.scenario = "sdof-microgravity";
  sim.duration = "100";
  sim.output = dir_->File("micro.h5");
  sim.progress = false;
  RunSimulate(sim);
  LqffRequest lq;
  lq.model = "sdof-accel";
  lq.log = sim.output;
  lq.rho = 1e3;
  lq.w11 = 1e-3;
  lq.w22 = 0.0;
  lq.output = dir_->File("lqff.h5");
  RunLqff(lq);
  ReplayRequest rep;
  rep.ff = lq.output;
  rep.log = sim.output;
  rep.tones_hz = {0.1, 1.0, 3.2, 8.5};
  rep.divergence_db = 80.0;
  rep.output = dir_->File("lqff_replay.h5");
  rep.progress = false;
  RunReplay(rep);
  ExpectCReproduces(lq.output, rep.output, sim.output, "lqff");  // the replay stores no x here
}

TEST_F(ExportControllerStageTest, RefusalsLeaveNothingBehind) {
  SynthesizeRequest s;
  s.method = FeedforwardMethod::kSineCosine;  // tracking on: no C export
  s.model = dir_->File("model.h5");
  s.output = dir_->File("track.h5");
  s.progress = false;
  RunSynthesize(s);
  ExportControllerRequest ex;
  ex.design = s.output;
  ex.format = "c";
  ex.output = dir_->File("track_c");
  testing::ExpectErrorNaming([&] { RunExportController(ex); }, ErrorKind::kUsage, "sincos.track",
                             "--no-tracking");
  EXPECT_FALSE(std::ifstream(ex.output + ".h").good());
  EXPECT_FALSE(std::ifstream(ex.output + ".c").good());
  ex.format = "json";
  ex.output = s.output;  // the input
  testing::ExpectErrorNaming([&] { RunExportController(ex); }, ErrorKind::kOutput, "track.h5");
  ex.format = "yaml";
  ex.output = dir_->File("x.yaml");
  testing::ExpectErrorNaming([&] { RunExportController(ex); }, ErrorKind::kUsage, "--format",
                             "yaml");
}

}  // namespace
}  // namespace vibiso
