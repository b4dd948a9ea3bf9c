#include "vibiso/stages/report_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "report/report_test_util.h"
#include "test_util.h"
#include "vibiso/control/feedforward_design.h"
#include "vibiso/core/error.h"
#include "vibiso/core/log.h"
#include "vibiso/files/field_hdf5.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/replay_file.h"
#include "vibiso/replay/closed_loop.h"
#include "vibiso/replay/metrics.h"
#include "vibiso/report/report_inputs.h"
#include "vibiso/report/report_tables.h"

namespace vibiso {
namespace {

namespace fs = std::filesystem;
using testing::HaveGnuplot;
using testing::ScratchDir;

// Table I's printed values have 7 significant digits and vibiso agrees with them to that
// precision; both pass through the CSV's 6 significant digits, so allow one unit in the 6th
// digit (at most 1e-5 relative).
constexpr double kTable1RelTol = 1e-5;

// The fake replay scales the whole record by 10^(-dB/20): the computed attenuation is that
// exactly, but for the rounding of the power sums.
constexpr double kMetricTol = 1e-9;

// The CSV holds %.6g of each metric: compare against that rounding, exactly.
double Rounded6(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return std::stod(buf);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `text` as report/<name> in `dir`, the report folder made first: what an earlier run or the
// user left there.
void WriteInReportFolder(const ScratchDir& dir, const std::string& name, const std::string& text) {
  fs::create_directory(dir.File("report"));
  std::ofstream(dir.File("report/" + name)) << text;
}

// A small replay file written by the replay file's own writer (files/replay_file.h), with
// metrics computed by the replay's own ComputeAttenuation: 2 s at 1 kHz, two sensors carrying a
// 50 Hz tone reduced by `attenuation_db`, one actuator saturating at 2 V.
void WriteFakeReplay(const std::string& path, double attenuation_db) {
  const double fs = 1000.0;
  const Eigen::Index n = 2000;
  Eigen::MatrixXd y0(n, 2), y(n, 2), u(n, 1);
  const double g = std::pow(10.0, -attenuation_db / 20.0);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    y0(k, 0) = std::sin(2 * M_PI * 50 * t) + 0.01 * std::sin(2 * M_PI * 317 * t);
    y0(k, 1) = 0.5 * std::cos(2 * M_PI * 50 * t) + 0.01 * std::cos(2 * M_PI * 211 * t);
    y(k, 0) = g * y0(k, 0);
    y(k, 1) = g * y0(k, 1);
    u(k, 0) = 1.5 * std::sin(2 * M_PI * 50 * t);
  }
  Log log;
  log.y.fs = log.u.fs = fs;
  log.y.data = y0;
  log.y.names = {"acc_1", "acc_2"};
  log.y.units = {"m/s^2", "m/s^2"};
  log.u.data = Eigen::MatrixXd::Zero(n, 1);
  log.u.names = {"piezo"};
  log.u.units = {"V"};
  FeedforwardDesign design;
  design.method_design = SineCosineDesign{};
  design.fs = fs;
  design.actuator_names = {"piezo"};
  design.actuator_units = {"V"};
  design.sensor_names = log.y.names;
  design.sensor_units = log.y.units;
  ClosedLoopResult loop;
  loop.fs = fs;
  loop.y = y;
  loop.u_command = u;
  loop.u = u.cwiseMin(2.0);
  loop.saturated_fraction = Eigen::VectorXd::Zero(1);
  ReplaySummary summary;
  summary.method = "sincos";
  summary.plant_source = "test plant";
  summary.status = "ok";
  summary.controller = "hand-made";
  summary.fs = fs;
  summary.samples = n;
  summary.saturation = Eigen::VectorXd::Constant(1, 2.0);
  summary.rate_limit = Eigen::VectorXd::Zero(1);
  AttenuationInputs in;
  in.fs = fs;
  in.sensor_names = log.y.names;
  in.sensor_units = log.y.units;
  in.actuator_names = design.actuator_names;
  in.actuator_units = design.actuator_units;
  in.saturated_fraction = loop.saturated_fraction;
  in.tone_hz = {50.0};
  summary.metrics = ComputeAttenuation(y0, y, loop.u, in, summary.metrics_options);
  summary.loop_options.divergence_db = 17.5;  // not the default: the file must say what ran
  ReplayRecord record;
  record.log = &log;
  record.design = &design;
  record.loop = &loop;
  record.uncontrolled = &y0;
  record.summary = &summary;
  Provenance p;
  p.command_line = "vibiso replay --ff ff.h5 --log log.h5 --saturation 2 -o " + path;
  p.inputs.push_back({"log.h5", std::string(64, 'a')});
  WriteReplayFile(record, path, p);
}

void WriteTinyLog(const std::string& path) {
  Log log;
  log.y.fs = log.u.fs = 100.0;
  log.y.data = Eigen::MatrixXd::Ones(10, 1);
  log.y.names = {"y1"};
  log.y.units = {"V"};
  log.u.data = Eigen::MatrixXd::Zero(10, 1);
  log.u.names = {"u1"};
  log.u.units = {"V"};
  WriteLog(log, path);
}

ReportRequest Request(const ScratchDir& dir, std::vector<std::string> inputs) {
  ReportRequest q;
  q.inputs = std::move(inputs);
  q.output = dir.File("report");
  q.progress = false;
  q.pdf = false;  // half the gnuplot work; PDFs are covered by gnuplot_test
  return q;
}

std::string ErrorOf(const ReportRequest& q, ErrorKind* kind) {
  return testing::ErrorOf([&] { RunReport(q); }, kind);
}

TEST(ReportInputs, RefusesALogNamingFileAndAcceptedSchemas) {
  ScratchDir dir;
  WriteTinyLog(dir.File("log.h5"));
  ErrorKind kind{};
  const std::string msg = ErrorOf(Request(dir, {dir.File("log.h5")}), &kind);
  EXPECT_EQ(kind, ErrorKind::kInput);
  EXPECT_NE(msg.find(dir.File("log.h5")), std::string::npos) << msg;
  EXPECT_NE(msg.find("vibiso.replay, vibiso.model and vibiso.ff"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir.File("report")));
}

TEST(ReportInputs, RefusesMissingAndNonHdf5Files) {
  ScratchDir dir;
  std::ofstream(dir.File("notes.txt")) << "not hdf5\n";
  for (const std::string& path : {dir.File("missing.h5"), dir.File("notes.txt")}) {
    ErrorKind kind{};
    const std::string msg = ErrorOf(Request(dir, {path}), &kind);
    EXPECT_EQ(kind, ErrorKind::kInput) << msg;
    EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;
  }
}

TEST(ReportInputs, ReadsReplayMetricsAndSeries) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), 20.0);
  const ReplayInput r = ReadReplayInput(dir.File("r.h5"), true);
  EXPECT_EQ(r.file.method, "sincos");
  EXPECT_EQ(r.file.sha256.size(), 64u);
  EXPECT_NEAR(r.metrics["attenuation_db"].get<double>(), 20.0, kMetricTol);
  ASSERT_TRUE(r.series.has_value());
  EXPECT_EQ(r.series->y.rows(), 2000);
  ASSERT_EQ(r.saturation.size(), 1);
  EXPECT_EQ(r.saturation(0), 2.0);  // from /actuator_limits, as the replay applied it
  ASSERT_EQ(r.rate_limit.size(), 1);
  EXPECT_EQ(r.rate_limit(0), 0.0);  // none
  EXPECT_FALSE(ReadReplayInput(dir.File("r.h5"), false).series.has_value());
}

TEST(ReplayFile, StoresTheLoopAndMetricsOptionsItRanWith) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), 20.0);
  h5::File f(dir.File("r.h5"), h5::File::Mode::kRead);
  // Start from values unlike the file's, so each field read back shows the attribute exists.
  ClosedLoopOptions loop;
  loop.divergence_db = loop.snapshot_interval_s = loop.adapt_start_s = -7.0;
  h5::ReadFields(f.OpenGroup("loop"), &loop);
  EXPECT_EQ(loop.divergence_db, 17.5);
  EXPECT_EQ(loop.snapshot_interval_s, ClosedLoopOptions{}.snapshot_interval_s);
  EXPECT_EQ(loop.adapt_start_s, 0.0);
  AttenuationOptions metrics;
  metrics.psd_bin_hz = metrics.final_fraction = -7.0;
  metrics.floor_search_bins = -7;
  h5::ReadFields(f.OpenGroup("metrics"), &metrics);
  EXPECT_EQ(metrics.psd_bin_hz, AttenuationOptions{}.psd_bin_hz);
  EXPECT_EQ(metrics.final_fraction, AttenuationOptions{}.final_fraction);
  EXPECT_EQ(metrics.floor_search_bins, AttenuationOptions{}.floor_search_bins);
}

TEST(RunReport, NeedsInputs) {
  ScratchDir dir;
  ErrorKind kind{};
  ErrorOf(Request(dir, {}), &kind);
  EXPECT_EQ(kind, ErrorKind::kUsage);
}

TEST(RunReport, RefusesMissingParentDirectory) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), 20.0);
  ReportRequest q = Request(dir, {dir.File("r.h5")});
  q.output = dir.File("no/such/report");
  ErrorKind kind{};
  const std::string msg = ErrorOf(q, &kind);
  EXPECT_EQ(kind, ErrorKind::kOutput);
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST(RunReport, RefusesToReplaceADirectoryThatIsNotAReport) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), 20.0);
  WriteInReportFolder(dir, "thesis.tex", "precious\n");
  ErrorKind kind{};
  ErrorOf(Request(dir, {dir.File("r.h5")}), &kind);
  EXPECT_EQ(kind, ErrorKind::kOutput);
  EXPECT_EQ(Slurp(dir.File("report/thesis.tex")), "precious\n");
}

TEST(RunReport, RefusesAFolderHoldingAnInput) {
  ScratchDir dir;
  WriteInReportFolder(dir, "index.html", "old\n");
  WriteFakeReplay(dir.File("report/r.h5"), 20.0);
  ErrorKind kind{};
  const std::string msg = ErrorOf(Request(dir, {dir.File("report/r.h5")}), &kind);
  EXPECT_EQ(kind, ErrorKind::kOutput);
  EXPECT_NE(msg.find("holds the input"), std::string::npos) << msg;
  EXPECT_TRUE(fs::exists(dir.File("report/r.h5")));
}

TEST(RunReport, FailureLeavesTheEarlierReportUntouched) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), 20.0);
  WriteInReportFolder(dir, "index.html", "earlier report\n");
  ReportRequest q = Request(dir, {dir.File("r.h5")});
  q.gnuplot.executable = "/bin/false";  // gnuplot "fails"
  ErrorKind kind{};
  const std::string msg = ErrorOf(q, &kind);
  EXPECT_EQ(kind, ErrorKind::kOutput) << msg;
  EXPECT_NE(msg.find("gnuplot failed"), std::string::npos) << msg;
  EXPECT_EQ(Slurp(dir.File("report/index.html")), "earlier report\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 2);  // r.h5 and report: no temporary left behind
}

TEST(RunReport, GnuplotMissingIsAnOutputErrorNamingThePackage) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("r.h5"), 20.0);
  ReportRequest q = Request(dir, {dir.File("r.h5")});
  q.gnuplot.executable = dir.File("no-gnuplot-here");
  ErrorKind kind{};
  const std::string msg = ErrorOf(q, &kind);
  EXPECT_EQ(kind, ErrorKind::kOutput);
  EXPECT_NE(msg.find("gnuplot-nox"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir.File("report")));
}

class RunReportWithGnuplot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox)";
  }
};

TEST_F(RunReportWithGnuplot, AttenuationTableEqualsTheReplayMetrics) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("a.h5"), 20.0);
  WriteFakeReplay(dir.File("b.h5"), 7.25);
  const ReportSummary s = RunReport(Request(dir, {dir.File("a.h5"), dir.File("b.h5")}));
  const auto rows = ParseCsv(Slurp(dir.File("report/tables/attenuation.csv")));
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string>& h = rows[0];
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
  };
  ASSERT_LT(col("attenuation [dB]"), h.size());
  ASSERT_LT(col("tone 50 Hz reduction [dB]"), h.size());
  // Each cell is the replay file's own metric (as `vibiso replay --json` gives it), rounded.
  const nlohmann::json a = ReadReplayInput(dir.File("a.h5"), false).metrics;
  const nlohmann::json b = ReadReplayInput(dir.File("b.h5"), false).metrics;
  EXPECT_EQ(std::stod(rows[2][col("attenuation [dB]")]),
            Rounded6(b["attenuation_db"].get<double>()));
  EXPECT_NEAR(std::stod(rows[2][col("attenuation [dB]")]), 7.25, 1e-4);
  ASSERT_EQ(a["tones"].size(), 1u);
  EXPECT_EQ(std::stod(rows[1][col("tone 50 Hz reduction [dB]")]),
            Rounded6(a["tones"][0]["tone_reduction_db"].get<double>()));
  EXPECT_EQ(std::stod(rows[1][col("largest actuator RMS [V]")]),
            Rounded6(a["actuator_rms"].get<double>()));
  EXPECT_NEAR(std::stod(rows[1][col("largest actuator RMS [V]")]), 1.5 / std::sqrt(2.0), 1e-3);
  // No sensor noise record, so the residual over noise is undefined: null, an empty cell.
  EXPECT_TRUE(a["residual_over_noise_db"].is_null());
  EXPECT_EQ(rows[1][col("residual over noise [dB]")], "");
  EXPECT_EQ(s.runs, 2);
  EXPECT_EQ(s.runs_with_figures, 2);
}

TEST_F(RunReportWithGnuplot, LinksEveryFigureAndListsEveryFile) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("a.h5"), 20.0);
  const ReportSummary s = RunReport(Request(dir, {dir.File("a.h5")}));
  const std::string html = Slurp(dir.File("report/index.html"));
  // Linked, never inlined: the page carries no SVG of its own.
  EXPECT_EQ(html.find("<svg"), std::string::npos);
  for (const std::string& f : s.figures)
    EXPECT_NE(html.find("<img src=\"figures/" + f + ".svg\" width=\""), std::string::npos) << f;
  // Summary set: the PSD panels (one figure) and the time history.
  EXPECT_EQ(s.figures, (std::vector<std::string>{"a-psd", "a-time"}));
  for (const std::string& f : s.files) EXPECT_TRUE(fs::exists(dir.File("report/" + f))) << f;
  for (const std::string& f : s.figures) {
    EXPECT_TRUE(fs::exists(dir.File("report/figures/" + f + ".svg"))) << f;
    EXPECT_FALSE(fs::exists(dir.File("report/figures/" + f + ".pdf"))) << f;  // pdf = false
  }
  for (const std::string& t : s.tables) {
    EXPECT_TRUE(fs::exists(dir.File("report/tables/" + t + ".csv"))) << t;
    EXPECT_TRUE(fs::exists(dir.File("report/tables/" + t + ".tex"))) << t;
  }
  EXPECT_TRUE(fs::exists(dir.File("report/report.md")));
}

TEST_F(RunReportWithGnuplot, AllFiguresAddEnvelopeAndActuator) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("a.h5"), 20.0);
  ReportRequest q = Request(dir, {dir.File("a.h5")});
  q.figures = FigureSet::kAll;
  const ReportSummary s = RunReport(q);
  EXPECT_EQ(s.figures, (std::vector<std::string>{"a-psd", "a-time", "a-envelope", "a-actuator"}));
  // Each SVG's tooltip is its caption, and no tick is labelled in exponent notation.
  for (const std::string& f : s.figures) {
    const std::string svg = Slurp(dir.File("report/figures/" + f + ".svg"));
    EXPECT_EQ(svg.find("<title>Gnuplot</title>"), std::string::npos) << f;
    static const std::regex kExponentText(">[-0-9.]+e[-+]?[0-9]+<");
    EXPECT_FALSE(std::regex_search(svg, kExponentText)) << f;
  }
}

TEST_F(RunReportWithGnuplot, ReplacesAnEarlierReport) {
  ScratchDir dir;
  WriteFakeReplay(dir.File("a.h5"), 20.0);
  WriteInReportFolder(dir, "index.html", "earlier\n");
  std::ofstream(dir.File("report/stale.txt")) << "stale\n";
  RunReport(Request(dir, {dir.File("a.h5")}));
  EXPECT_FALSE(fs::exists(dir.File("report/stale.txt")));
  EXPECT_NE(Slurp(dir.File("report/index.html")), "earlier\n");
}

TEST_F(RunReportWithGnuplot, LimitsPerRunFiguresForManyRuns) {
  ScratchDir dir;
  std::vector<std::string> inputs;
  for (int i = 0; i < 4; ++i) {
    inputs.push_back(dir.File("run" + std::to_string(i) + ".h5"));
    WriteFakeReplay(inputs.back(), 10.0 + i);
  }
  ReportRequest q = Request(dir, inputs);
  q.max_run_figures = 1;
  const ReportSummary s = RunReport(q);
  EXPECT_EQ(s.runs_with_figures, 1);
  int run0 = 0, others = 0;
  for (const std::string& f : s.figures) {
    run0 += f.rfind("run0-", 0) == 0;
    others += f.rfind("run1-", 0) == 0 || f.rfind("run2-", 0) == 0 || f.rfind("run3-", 0) == 0;
  }
  EXPECT_GT(run0, 0);
  EXPECT_EQ(others, 0);
  EXPECT_NE(std::find(s.figures.begin(), s.figures.end(), "attenuation-per-run"), s.figures.end());
  EXPECT_EQ(ParseCsv(Slurp(dir.File("report/tables/attenuation.csv"))).size(), 5u);
}

TEST_F(RunReportWithGnuplot, Table1MatchesThePrintedValues) {
  ScratchDir dir;
  ReportRequest q = Request(dir, {});
  q.table1 = true;
  RunReport(q);
  const auto rows = ParseCsv(Slurp(dir.File("report/tables/table1.csv")));
  ASSERT_EQ(rows.size(), 126u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double ours = std::stod(rows[i][3]), paper = std::stod(rows[i][4]);
    EXPECT_NEAR(ours, paper, kTable1RelTol * std::fabs(paper)) << i;
  }
}

}  // namespace
}  // namespace vibiso
