// DescribeFile: what `vibiso info` reports, checked against closed forms and against in-memory
// statistics of the same data.
#include "vibiso/files/file_info.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/log_file.h"

namespace vibiso {
namespace {

using ::testing::HasSubstr;
using vibiso::testing::ScratchDir;

// Streaming sums of squares differ from Eigen's vectorised ones only by rounding: a few ulps of
// the sum over ~1e3 samples.
constexpr double kRmsTol = 1e-12;
// sin over whole periods: sum sin^2 = N/2 up to rounding of the sine itself.
constexpr double kClosedFormTol = 1e-12;

constexpr double kInfoFs = 1000.0;
constexpr int kN = 2000;

Log SampleLog() {
  const double pi = std::acos(-1.0);
  Log log;
  log.u.fs = log.y.fs = kInfoFs;
  log.u.data.resize(kN, 1);
  log.y.data.resize(kN, 2);
  for (int k = 0; k < kN; ++k) {
    log.u.data(k, 0) = 2.0 * std::sin(2 * pi * 50 * k / kInfoFs);  // 100 whole periods
    log.y.data(k, 0) = -0.25;                                      // constant
    log.y.data(k, 1) = std::cos(0.37 * k) * std::exp(-k / 700.0);
  }
  log.u.names = {"shaker"};
  log.u.units = {"V"};
  log.y.names = {"acc_top", "acc_base"};
  log.y.units = {"m/s^2", "m/s^2"};
  LogTruth t;
  t.disturbance = log.y;
  StateSpace p;
  p.A = Eigen::MatrixXd::Identity(3, 3) * 0.5;
  p.B = Eigen::MatrixXd::Ones(3, 1);
  p.C = Eigen::MatrixXd::Ones(2, 3);
  p.D = Eigen::MatrixXd::Zero(2, 1);
  p.dt = 1.0 / kInfoFs;
  t.plant = p;
  t.description = "a test plant";
  log.truth = t;
  log.provenance.command_line = "vibiso simulate -o x.h5";
  log.provenance.options = "seed = 1\n";
  log.provenance.inputs = {{"study.toml", std::string(64, 'c')}};
  return log;
}

std::string WriteSample(const ScratchDir& dir, int64_t chunk_rows = 64) {
  const std::string path = dir.File("log.h5");
  LogWriteOptions o;
  o.chunk_rows = chunk_rows;
  WriteLog(SampleLog(), path, o);
  return path;
}

const SeriesInfo* Find(const FileInfo& info, const std::string& path) {
  for (const auto& s : info.series) {
    if (s.path == path) return &s;
  }
  return nullptr;
}

void ExpectInputError(const std::string& path, const std::vector<std::string>& parts) {
  try {
    DescribeFile(path);
    ADD_FAILURE() << "described " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

TEST(DescribeFile, ReportsSchemaSampleRateCountAndDuration) {
  ScratchDir dir;
  const FileInfo info = DescribeFile(WriteSample(dir));
  EXPECT_EQ(info.schema, "vibiso.log");
  EXPECT_EQ(info.schema_version, 1);
  EXPECT_TRUE(info.schema_known);
  EXPECT_EQ(info.sample_rate_hz, kInfoFs);
  EXPECT_EQ(info.n_samples, kN);
  EXPECT_DOUBLE_EQ(info.duration_s, 2.0);
  EXPECT_GT(info.file_bytes, 0);
  // The one note: the sample log's deliberately constant channel.
  ASSERT_EQ(info.notes.size(), 1u) << ::testing::PrintToString(info.notes);
  EXPECT_THAT(info.notes[0], HasSubstr("/y acc_top: constant at -0.25 m/s^2"));
}

TEST(DescribeFile, ListsTheLogSeriesFirstWithNamesAndUnits) {
  ScratchDir dir;
  const FileInfo info = DescribeFile(WriteSample(dir));
  ASSERT_EQ(info.series.size(), 3u);
  EXPECT_EQ(info.series[0].path, "/u");
  EXPECT_EQ(info.series[1].path, "/y");
  EXPECT_EQ(info.series[2].path, "/truth/disturbance");
  const SeriesInfo& y = info.series[1];
  EXPECT_EQ(y.description, "sensor outputs");
  EXPECT_EQ(y.samples, kN);
  EXPECT_EQ(y.columns, 2);
  EXPECT_EQ(y.chunk_rows, 64);
  ASSERT_EQ(y.channels.size(), 2u);
  EXPECT_EQ(y.channels[1].name, "acc_base");
  EXPECT_EQ(y.channels[1].unit, "m/s^2");
}

TEST(DescribeFile, RmsMatchesClosedFormsForSineAndConstant) {
  ScratchDir dir;
  const FileInfo info = DescribeFile(WriteSample(dir));
  EXPECT_NEAR(Find(info, "/u")->channels[0].rms, 2.0 / std::sqrt(2.0), kClosedFormTol);
  EXPECT_NEAR(Find(info, "/u")->channels[0].peak, 2.0, kClosedFormTol);
  EXPECT_EQ(Find(info, "/y")->channels[0].rms, 0.25);
  EXPECT_EQ(Find(info, "/y")->channels[0].peak, 0.25);
}

TEST(DescribeFile, StreamingRmsEqualsInMemoryRmsForEveryBlockSize) {
  ScratchDir dir;
  const std::string path = WriteSample(dir, 7);  // chunks that do not divide N
  const Eigen::VectorXd want = SampleLog().y.Rms();
  for (int64_t block : {1, 7, 100, 1999, 1 << 20}) {
    FileInfoOptions o;
    o.block_rows = block;
    const FileInfo info = DescribeFile(path, o);
    const SeriesInfo* y = Find(info, "/y");
    ASSERT_NE(y, nullptr);
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(y->channels[c].rms, want(c), kRmsTol * want(c)) << "block " << block;
    }
  }
}

TEST(DescribeFile, NonFiniteSamplesAreCountedNotIncluded) {
  ScratchDir dir;
  const std::string path = WriteSample(dir);
  {
    h5::File f(path, h5::File::Mode::kModify);
    Eigen::MatrixXd rows = Eigen::MatrixXd::Constant(2, 2, -0.25);
    rows(0, 0) = std::nan("");
    rows(1, 0) = INFINITY;
    std::vector<double> buf;
    f.OpenDataset("y").WriteRows(10, rows, &buf);
  }
  const FileInfo info = DescribeFile(path);
  const ChannelInfo& c = Find(info, "/y")->channels[0];
  EXPECT_EQ(c.non_finite, 2);
  EXPECT_EQ(c.rms, 0.25);
  EXPECT_THAT(::testing::PrintToString(info.notes), HasSubstr("'acc_top' has 2 non-finite"));
}

TEST(DescribeFile, ListsGroupsAndOtherDatasetsWithShapes) {
  ScratchDir dir;
  const FileInfo info = DescribeFile(WriteSample(dir));
  std::vector<std::string> groups;
  for (const auto& g : info.groups) groups.push_back(g.path);
  EXPECT_THAT(groups, ::testing::UnorderedElementsAre("/provenance", "/truth", "/truth/plant"));
  bool found_b = false;
  for (const auto& d : info.datasets) {
    if (d.path == "/truth/plant/B") {
      found_b = true;
      EXPECT_EQ(d.shape, (std::vector<int64_t>{3, 1}));
      EXPECT_EQ(d.type, "float64");
    }
  }
  EXPECT_TRUE(found_b);
}

TEST(DescribeFile, TableWithNamedColumnsIsNotATimeSeries) {
  // docs/hdf5-schema.md section 1: channel_names without the dataset's own sample_rate_hz names
  // a table's columns (FIR taps, a frequency response); it is listed by shape, not as a series.
  ScratchDir dir;
  const std::string path = WriteSample(dir);
  {
    h5::File f(path, h5::File::Mode::kModify);
    h5::Dataset taps = f.WriteMatrix("taps", Eigen::MatrixXd::Ones(5, 2));
    taps.SetStrings("channel_names", {"acc_top<-shaker", "acc_base<-shaker"});
  }
  const FileInfo info = DescribeFile(path);
  EXPECT_EQ(Find(info, "/taps"), nullptr);
  bool listed = false;
  for (const auto& d : info.datasets) listed = listed || d.path == "/taps";
  EXPECT_TRUE(listed);
  EXPECT_THAT(info.notes, ::testing::Not(::testing::Contains(HasSubstr("/taps"))));
}

TEST(DescribeFile, FileWithoutTimeAxisShowsNoSampleCount) {
  // A feedforward file has a sample rate but no n_samples: no "samples 0 = 0 s", JSON null.
  ScratchDir dir;
  const std::string path = dir.File("ff.h5");
  {
    h5::File f(path, h5::File::Mode::kCreate);
    f.SetString("schema", "vibiso.ff");
    f.SetInt("schema_version", 1);
    f.SetDouble("sample_rate_hz", kInfoFs);
    f.WriteMatrix("gains", Eigen::MatrixXd::Ones(2, 2));
  }
  const FileInfo info = DescribeFile(path);
  EXPECT_FALSE(info.has_time_axis);
  EXPECT_TRUE(info.notes.empty()) << info.notes.front();
  EXPECT_THAT(info.ToText(), ::testing::Not(HasSubstr("samples")));
  EXPECT_THAT(info.ToText(), HasSubstr("rate       1000 Hz (no time axis)"));
  EXPECT_TRUE(info.ToJson()["n_samples"].is_null());
  EXPECT_TRUE(info.ToJson()["duration_s"].is_null());
}

TEST(DescribeFile, ReportsProvenance) {
  ScratchDir dir;
  const FileInfo info = DescribeFile(WriteSample(dir));
  EXPECT_EQ(info.provenance.command_line, "vibiso simulate -o x.h5");
  EXPECT_EQ(info.provenance.options, "seed = 1\n");
  ASSERT_EQ(info.provenance.inputs.size(), 1u);
  EXPECT_EQ(info.provenance.inputs[0].path, "study.toml");
  EXPECT_EQ(info.provenance.inputs[0].sha256, std::string(64, 'c'));
  EXPECT_FALSE(info.provenance.created_utc.empty());
}

TEST(DescribeFile, TextNamesEverySeriesChannelAndInput) {
  ScratchDir dir;
  const std::string text = DescribeFile(WriteSample(dir)).ToText();
  EXPECT_THAT(text, HasSubstr("vibiso.log version 1"));
  EXPECT_THAT(text, HasSubstr("2000 at 1000 Hz = 2 s"));
  EXPECT_THAT(text, HasSubstr("/y  2000 x 2  sensor outputs"));
  EXPECT_THAT(text, HasSubstr("acc_base"));
  EXPECT_THAT(text, HasSubstr("study.toml  sha256 cccc"));
  EXPECT_THAT(text, HasSubstr("/truth/plant/A"));
  EXPECT_EQ(text.back(), '\n');
}

TEST(DescribeFile, JsonCarriesTheSameFactsAndParsesBack) {
  ScratchDir dir;
  const FileInfo info = DescribeFile(WriteSample(dir));
  const nlohmann::json j = nlohmann::json::parse(info.ToJson().dump());
  EXPECT_EQ(j["schema"], "vibiso.log");
  EXPECT_EQ(j["n_samples"], kN);
  EXPECT_EQ(j["sample_rate_hz"], kInfoFs);
  EXPECT_EQ(j["series"][1]["path"], "/y");
  EXPECT_EQ(j["series"][1]["channels"][0]["name"], "acc_top");
  EXPECT_EQ(j["series"][1]["channels"][0]["rms"], 0.25);
  EXPECT_EQ(j["provenance"]["inputs"][0]["sha256"], std::string(64, 'c'));
  EXPECT_TRUE(j["notes"].is_array());
}

TEST(DescribeFile, OutputOnlyLogShowsAnEmptyActuatorSeries) {
  ScratchDir dir;
  Log log = SampleLog();
  log.u.data.resize(kN, 0);
  log.u.names.clear();
  log.u.units.clear();
  log.truth.reset();
  const std::string path = dir.File("out_only.h5");
  WriteLog(log, path);
  const FileInfo info = DescribeFile(path);
  const SeriesInfo* u = Find(info, "/u");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->samples, kN);
  EXPECT_EQ(u->columns, 0);
  ASSERT_EQ(info.notes.size(), 1u) << ::testing::PrintToString(info.notes);
  EXPECT_THAT(info.notes[0], HasSubstr("acc_top: constant"));
}

TEST(DescribeFile, NewerSchemaVersionIsDescribedWithANote) {
  ScratchDir dir;
  const std::string path = WriteSample(dir);
  h5::File(path, h5::File::Mode::kModify).SetInt("schema_version", 7);
  const FileInfo info = DescribeFile(path);
  EXPECT_FALSE(info.schema_known);
  EXPECT_EQ(info.schema_version, 7);
  EXPECT_THAT(::testing::PrintToString(info.notes), HasSubstr("written by a newer vibiso"));
  EXPECT_EQ(info.series.size(), 3u);
}

TEST(DescribeFile, OtherVibisoKindIsDescribedFromTheSharedConventions) {
  ScratchDir dir;
  const std::string path = WriteSample(dir);
  h5::File(path, h5::File::Mode::kModify).SetString("schema", "vibiso.unheard-of");
  const FileInfo info = DescribeFile(path);
  EXPECT_EQ(info.schema, "vibiso.unheard-of");
  EXPECT_FALSE(info.schema_known);
  EXPECT_THAT(::testing::PrintToString(info.notes), HasSubstr("not known"));
}

TEST(DescribeFile, ForeignSchemaIsRefusedNamingIt) {
  ScratchDir dir;
  const std::string path = dir.File("other.h5");
  {
    h5::File f(path, h5::File::Mode::kCreate);
    f.SetString("schema", "acme.daq");
  }
  ExpectInputError(path, {"not a vibiso file", "'acme.daq'"});
}

TEST(DescribeFile, HdfFileWithoutSchemaIsRefused) {
  ScratchDir dir;
  const std::string path = dir.File("plain.h5");
  {
    h5::File f(path, h5::File::Mode::kCreate);
    f.WriteMatrix("data", Eigen::MatrixXd::Zero(2, 2));
  }
  ExpectInputError(path, {"not a vibiso file", "no 'schema' attribute"});
}

TEST(DescribeFile, NonHdf5FileIsRefused) {
  ScratchDir dir;
  const std::string path = dir.File("notes.txt");
  std::ofstream(path) << "not hdf5\n";
  ExpectInputError(path, {"not an HDF5 file"});
}

TEST(DescribeFile, MissingFileIsRefused) {
  ScratchDir dir;
  ExpectInputError(dir.File("missing.h5"), {"no such file"});
}

}  // namespace
}  // namespace vibiso
