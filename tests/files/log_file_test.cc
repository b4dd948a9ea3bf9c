// Log file format (docs/hdf5-schema.md): round trips, streaming, validation messages and the
// no-partial-output guarantee.
#include "vibiso/files/log_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/core/version.h"
#include "vibiso/files/hdf5_util.h"

namespace vibiso {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using vibiso::testing::ScratchDir;

// float64 is stored as IEEE float64 with no conversion, so a round trip must be exact.
constexpr double kRoundTripTol = 0.0;

constexpr double kLogFs = 250.0;

// A deterministic pseudo-random block (values not representable in few bits, so any
// conversion or reordering shows).
Eigen::MatrixXd Pattern(Eigen::Index rows, Eigen::Index cols, double seed) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index k = 0; k < rows; ++k) {
      m(k, j) = std::sin(seed + 0.37 * static_cast<double>(k) + 1.91 * static_cast<double>(j)) /
                (1.0 + static_cast<double>(j)) * 3.3;
    }
  }
  return m;
}

Signals MakeSignals(Eigen::Index rows, const std::vector<std::string>& names,
                    const std::string& unit, double seed) {
  Signals s;
  s.fs = kLogFs;
  s.data = Pattern(rows, static_cast<Eigen::Index>(names.size()), seed);
  s.names = names;
  s.units.assign(names.size(), unit);
  return s;
}

Log MakeLog(Eigen::Index rows, bool with_x, bool with_truth) {
  Log log;
  log.u = MakeSignals(rows, {"act_1", "act_2"}, "V", 0.1);
  log.y = MakeSignals(rows, {"acc_1", "acc_2", "acc_3"}, "m/s^2", 0.2);
  if (with_x) log.x = MakeSignals(rows, {"tacho"}, "1", 0.3);
  if (with_truth) {
    LogTruth t;
    t.disturbance = MakeSignals(rows, log.y.names, "m/s^2", 0.4);
    t.sensor_noise = MakeSignals(rows, log.y.names, "m/s^2", 0.5);
    StateSpace p;
    p.A = Pattern(4, 4, 1.0) * 0.1;
    p.B = Pattern(4, 2, 2.0);
    p.C = Pattern(3, 4, 3.0);
    p.D = Pattern(3, 2, 4.0);
    p.dt = 1.0 / kLogFs;
    p.input_names = log.u.names;
    p.input_units = log.u.units;
    p.output_names = log.y.names;
    p.output_units = log.y.units;
    p.state_names = {"s1", "s2", "s3", "s4"};
    t.plant = p;
    t.scenario = "[plant]\nname = \"uqp\"\n# unicode: \xc2\xb5m\n";
    t.description = "two actuators, three accelerometers";
    log.truth = t;
  }
  log.provenance.command_line = "vibiso simulate --scenario hexapod -o out.h5";
  log.provenance.options = "duration = 4.0\nseed = 7\n";
  log.provenance.inputs = {{"a.csv", std::string(64, 'a')}, {"b c.mat", std::string(64, 'b')}};
  return log;
}

void ExpectSignalsEqual(const Signals& a, const Signals& b) {
  EXPECT_EQ(a.fs, b.fs);
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.units, b.units);
  EXPECT_TRUE(testing::MatrixNear(a.data, b.data, kRoundTripTol));
}

// Expects `fn` to throw vibiso::Error of `kind` whose message starts with `prefix` and contains
// every one of `parts`.
template <typename Fn>
void ExpectError(Fn fn, ErrorKind kind, const std::string& prefix,
                 const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one containing " << ::testing::PrintToString(parts);
  } catch (const Error& e) {
    ::testing::Test::RecordProperty("message", e.what());  // visible in --gtest_output=xml
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_THAT(std::string(e.what()), StartsWith(prefix));
    for (const auto& p : parts) EXPECT_THAT(std::string(e.what()), HasSubstr(p));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message must be one line";
  }
}

// "YYYY-MM-DDTHH:MM:SSZ"
bool IsIsoUtc(const std::string& s) {
  const std::string pattern = "dddd-dd-ddTdd:dd:ddZ";
  if (s.size() != pattern.size()) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (pattern[i] == 'd' ? !std::isdigit(static_cast<unsigned char>(s[i])) : s[i] != pattern[i]) {
      return false;
    }
  }
  return true;
}

// Files in `dir`, for checking that nothing (not even a temporary) was left behind.
std::vector<std::string> Listing(const ScratchDir& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    out.push_back(e.path().filename().string());
  }
  return out;
}

// A test's scratch folder and the log file it writes there.
class ScratchLogTest : public ::testing::Test {
 protected:
  ScratchDir dir;
  const std::string path = dir.File("log.h5");
};
using LogRoundTripTest = ScratchLogTest;
using LogWriterTest = ScratchLogTest;
using WriteLogTest = ScratchLogTest;

// A writer at `path` for the u and y channels of `log` (no x), with its provenance.
LogWriter WriterFor(const std::string& path, const Log& log, const LogWriteOptions& options = {}) {
  return LogWriter(path, kLogFs, {log.u.names, log.u.units}, {log.y.names, log.y.units},
                   std::nullopt, log.provenance, options);
}

// Writes a valid log at `path` and returns it; the tests below then break one thing in it.
Log WriteGood(const std::string& path) {
  Log log = MakeLog(40, true, true);
  WriteLog(log, path);
  return log;
}

h5::File Modify(const std::string& path) { return h5::File(path, h5::File::Mode::kModify); }

// Overwrites sample `sample` of the 3-column `dataset` with zeros and a NaN in `column`.
void WriteNaN(h5::File& f, const std::string& dataset, Eigen::Index sample, Eigen::Index column) {
  Eigen::MatrixXd row = Eigen::MatrixXd::Zero(1, 3);
  row(0, column) = std::nan("");
  std::vector<double> buf;
  f.OpenDataset(dataset).WriteRows(sample, row, &buf);
}

// Writes the good log as `name` in a fresh directory, breaks one thing in it with `spoil`, and
// expects ReadLog to throw an input error whose message starts with the file's path followed by
// `where` (":/y" for a dataset, empty for the root) and contains every one of `parts`.
void ExpectSpoiledLogRejected(const std::function<void(h5::File&)>& spoil, const std::string& where,
                              const std::vector<std::string>& parts,
                              const std::string& name = "log.h5") {
  ScratchDir dir;
  const std::string path = dir.File(name);
  WriteGood(path);
  {
    h5::File f = Modify(path);
    spoil(f);
  }
  ExpectError([&] { ReadLog(path); }, ErrorKind::kInput, path + where, parts);
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST_F(LogRoundTripTest, WriteThenReadIsBitExactForEveryPart) {
  const Log log = MakeLog(1000, true, true);
  WriteLog(log, path);
  const Log back = ReadLog(path);

  ExpectSignalsEqual(back.u, log.u);
  ExpectSignalsEqual(back.y, log.y);
  ASSERT_TRUE(back.x.has_value());
  ExpectSignalsEqual(*back.x, *log.x);
  ASSERT_TRUE(back.truth.has_value());
  ExpectSignalsEqual(back.truth->disturbance, log.truth->disturbance);
  ExpectSignalsEqual(back.truth->sensor_noise, log.truth->sensor_noise);
  EXPECT_EQ(back.truth->scenario, log.truth->scenario);
  EXPECT_EQ(back.truth->description, log.truth->description);
  ASSERT_TRUE(back.truth->plant.has_value());
  const StateSpace& p = *back.truth->plant;
  const StateSpace& q = *log.truth->plant;
  EXPECT_TRUE(testing::MatrixNear(p.A, q.A, kRoundTripTol));
  EXPECT_TRUE(testing::MatrixNear(p.B, q.B, kRoundTripTol));
  EXPECT_TRUE(testing::MatrixNear(p.C, q.C, kRoundTripTol));
  EXPECT_TRUE(testing::MatrixNear(p.D, q.D, kRoundTripTol));
  EXPECT_EQ(p.dt, q.dt);
  EXPECT_EQ(p.input_names, q.input_names);
  EXPECT_EQ(p.input_units, q.input_units);
  EXPECT_EQ(p.output_names, q.output_names);
  EXPECT_EQ(p.output_units, q.output_units);
  EXPECT_EQ(p.state_names, q.state_names);

  EXPECT_EQ(back.provenance.command_line, log.provenance.command_line);
  EXPECT_EQ(back.provenance.options, log.provenance.options);
  ASSERT_EQ(back.provenance.inputs.size(), 2u);
  EXPECT_EQ(back.provenance.inputs[1].path, "b c.mat");
  EXPECT_EQ(back.provenance.inputs[1].sha256, std::string(64, 'b'));
}

TEST_F(LogRoundTripTest, PlantMatricesAreRowMajorOnDiskSoFileIndexIJIsMathIJ) {
  const Log log = MakeLog(10, false, true);
  WriteLog(log, path);
  h5::File f(path, h5::File::Mode::kRead);
  h5::Dataset c = f.OpenDataset("truth/plant/C");
  ASSERT_EQ(c.dims(), (std::vector<hsize_t>{3, 4}));  // h5py shape (q, n)
  // Raw row-major read: element (i, j) is at i * n + j.
  std::vector<double> raw(12);
  ASSERT_GE(H5Dread(c.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), 0);
  EXPECT_EQ(raw[1 * 4 + 2], log.truth->plant->C(1, 2));
  EXPECT_EQ(raw[2 * 4 + 0], log.truth->plant->C(2, 0));
}

TEST_F(LogRoundTripTest, TimeSeriesAreSamplesByChannelsOnDisk) {
  const Log log = MakeLog(17, false, false);
  WriteLog(log, path);
  h5::File f(path, h5::File::Mode::kRead);
  h5::Dataset y = f.OpenDataset("y");
  EXPECT_EQ(y.dims(), (std::vector<hsize_t>{17, 3}));
  std::vector<double> raw(17 * 3);
  ASSERT_GE(H5Dread(y.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), 0);
  EXPECT_EQ(raw[5 * 3 + 2], log.y.data(5, 2));
  EXPECT_EQ(y.TypeName(), "float64");
  EXPECT_GT(y.ChunkRows(), 0);
}

TEST_F(LogRoundTripTest, RootAttributesHaveTheDocumentedTypesAndValues) {
  WriteLog(MakeLog(33, false, false), path);
  h5::File f(path, h5::File::Mode::kRead);
  EXPECT_EQ(f.GetString("schema"), "vibiso.log");
  EXPECT_EQ(f.AttributeKind("schema_version"), h5::AttrKind::kInteger);
  EXPECT_EQ(f.GetInt("schema_version"), kLogSchemaVersion);
  EXPECT_EQ(f.AttributeKind("n_samples"), h5::AttrKind::kInteger);
  EXPECT_EQ(f.GetInt("n_samples"), 33);
  EXPECT_EQ(f.AttributeKind("sample_rate_hz"), h5::AttrKind::kFloat);
  EXPECT_EQ(f.GetDouble("sample_rate_hz"), kLogFs);
  EXPECT_EQ(f.GetString("vibiso_version"), kVersion);
  EXPECT_TRUE(IsIsoUtc(f.GetString("created_utc"))) << f.GetString("created_utc");
  EXPECT_EQ(f.OpenDataset("u").GetString("description"), "actuator commands");
  EXPECT_EQ(f.OpenDataset("y").GetString("description"), "sensor outputs");
}

TEST_F(LogRoundTripTest, GivenProvenanceVersionAndTimeAreKept) {
  Log log = MakeLog(5, false, false);
  log.provenance.vibiso_version = "9.9.9";
  log.provenance.created_utc = "2020-01-02T03:04:05Z";
  WriteLog(log, path);
  const Log back = ReadLog(path);
  EXPECT_EQ(back.provenance.vibiso_version, "9.9.9");
  EXPECT_EQ(back.provenance.created_utc, "2020-01-02T03:04:05Z");
}

TEST_F(LogRoundTripTest, EmptyInputListRoundTrips) {
  Log log = MakeLog(5, false, false);
  log.provenance.inputs.clear();
  WriteLog(log, path);
  EXPECT_TRUE(ReadLog(path).provenance.inputs.empty());
}

TEST_F(LogRoundTripTest, OutputOnlyLogWithZeroActuatorColumnsRoundTrips) {
  Log log = MakeLog(123, false, false);
  log.u.data.resize(123, 0);
  log.u.names.clear();
  log.u.units.clear();
  WriteLog(log, path);
  const Log back = ReadLog(path);
  EXPECT_EQ(back.u.samples(), 123);
  EXPECT_EQ(back.u.channels(), 0);
  EXPECT_EQ(back.u.fs, kLogFs);
  ExpectSignalsEqual(back.y, log.y);
  h5::File f(path, h5::File::Mode::kRead);
  EXPECT_EQ(f.OpenDataset("u").dims(), (std::vector<hsize_t>{123, 0}));
}

TEST_F(LogRoundTripTest, CompressedLogRoundTripsBitExactAndIsDeflated) {
  const std::string plain = dir.File("plain.h5");
  const std::string packed = dir.File("packed.h5");
  Log log = MakeLog(5000, true, true);
  log.y.data.col(0).setConstant(1.5);  // compressible
  WriteLog(log, plain);
  LogWriteOptions o;
  o.compression = 6;
  o.chunk_rows = 512;
  WriteLog(log, packed, o);
  const Log back = ReadLog(packed);
  ExpectSignalsEqual(back.y, log.y);
  ExpectSignalsEqual(back.u, log.u);
  ExpectSignalsEqual(back.truth->disturbance, log.truth->disturbance);
  h5::File f(packed, h5::File::Mode::kRead);
  EXPECT_THAT(f.OpenDataset("y").Filters(), ::testing::Contains("deflate"));
  EXPECT_EQ(f.OpenDataset("y").ChunkRows(), 512);
  EXPECT_LT(std::filesystem::file_size(packed), std::filesystem::file_size(plain));
}

// ---------------------------------------------------------------------------------------------
// Streaming

TEST_F(LogWriterTest, StreamingInUnevenBlocksEqualsOneBlock) {
  const Log log = MakeLog(1001, true, false);
  const ChannelSet u{log.u.names, log.u.units}, y{log.y.names, log.y.units},
      x{log.x->names, log.x->units};
  LogWriteOptions o;
  o.chunk_rows = 64;  // blocks straddle chunk boundaries
  {
    LogWriter w(dir.File("one.h5"), kLogFs, u, y, x, log.provenance, o);
    w.Append(log.u.data, log.y.data, log.x->data);
    w.Close();
  }
  {
    LogWriter w(dir.File("many.h5"), kLogFs, u, y, x, log.provenance, o);
    const std::vector<Eigen::Index> sizes = {1, 63, 0, 200, 7, 500, 230};  // sums to 1001
    Eigen::Index k = 0;
    for (Eigen::Index n : sizes) {
      w.Append(log.u.data.middleRows(k, n), log.y.data.middleRows(k, n),
               log.x->data.middleRows(k, n));
      k += n;
      EXPECT_EQ(w.rows_written(), k);
    }
    ASSERT_EQ(k, 1001);
    w.Close();
  }
  const Log one = ReadLog(dir.File("one.h5"));
  const Log many = ReadLog(dir.File("many.h5"));
  ExpectSignalsEqual(many.u, one.u);
  ExpectSignalsEqual(many.y, one.y);
  ExpectSignalsEqual(*many.x, *one.x);
  ExpectSignalsEqual(one.y, log.y);
}

TEST_F(LogWriterTest, LogShorterThanAChunkIsStoredInOneChunkOfItsLength) {
  WriteLog(MakeLog(100, true, false), path);  // default chunk_rows 8192
  h5::File f(path, h5::File::Mode::kRead);
  EXPECT_EQ(f.OpenDataset("y").ChunkRows(), 100);
  EXPECT_EQ(f.OpenDataset("x").ChunkRows(), 100);
  // Roughly the data (100 x 6 doubles = 4.8 kB) plus metadata, not three 8192-row chunks.
  EXPECT_LT(std::filesystem::file_size(path), 40000u);
}

TEST_F(LogWriterTest, ManySmallBlocksPastTheFirstChunkRoundTrip) {
  const Log log = MakeLog(100, false, false);
  LogWriteOptions o;
  o.chunk_rows = 16;
  LogWriter w = WriterFor(path, log, o);
  for (Eigen::Index k = 0; k < 100; k += 3) {
    const Eigen::Index n = std::min<Eigen::Index>(3, 100 - k);
    w.Append(log.u.data.middleRows(k, n), log.y.data.middleRows(k, n), Eigen::MatrixXd(n, 0));
  }
  w.Close();
  const Log back = ReadLog(path);
  ExpectSignalsEqual(back.u, log.u);
  ExpectSignalsEqual(back.y, log.y);
  EXPECT_EQ(h5::File(path, h5::File::Mode::kRead).OpenDataset("y").ChunkRows(), 16);
}

TEST_F(LogWriterTest, NonFiniteValueNamesDatasetChannelAndAbsoluteSample) {
  const Log log = MakeLog(30, false, false);
  LogWriter w = WriterFor(path, log);
  w.Append(log.u.data.topRows(10), log.y.data.topRows(10), Eigen::MatrixXd(10, 0));
  Eigen::MatrixXd u = log.u.data.middleRows(10, 10);
  u(3, 1) = std::numeric_limits<double>::infinity();
  ExpectError([&] { w.Append(u, log.y.data.middleRows(10, 10), Eigen::MatrixXd(10, 0)); },
              ErrorKind::kInput, path + ":/u", {"'act_2'", "sample 13", "Inf"});
  Eigen::MatrixXd y = log.y.data.middleRows(10, 10);
  y(9, 0) = std::nan("");
  ExpectError([&] { w.Append(log.u.data.middleRows(10, 10), y, Eigen::MatrixXd(10, 0)); },
              ErrorKind::kInput, path + ":/y", {"'acc_1'", "sample 19", "NaN"});
}

TEST_F(LogWriterTest, ExceptionMidStreamLeavesNoFileAndNoTemporary) {
  const Log log = MakeLog(30, false, false);
  try {
    LogWriter w = WriterFor(path, log);
    w.Append(log.u.data.topRows(10), log.y.data.topRows(10), Eigen::MatrixXd(10, 0));
    EXPECT_EQ(Listing(dir).size(), 1u) << "the temporary exists while writing";
    Eigen::MatrixXd y = log.y.data.middleRows(10, 10);
    y(2, 2) = std::nan("");
    w.Append(log.u.data.middleRows(10, 10), y, Eigen::MatrixXd(10, 0));
    FAIL() << "Append accepted NaN";
  } catch (const Error&) {
  }
  EXPECT_TRUE(Listing(dir).empty()) << ::testing::PrintToString(Listing(dir));
}

TEST_F(LogWriterTest, FailedWriteLeavesAnExistingTargetUntouched) {
  const Log old = WriteGood(path);
  Log bad = MakeLog(30, false, false);
  bad.y.data(4, 1) = std::nan("");
  EXPECT_THROW(WriteLog(bad, path), Error);
  ExpectSignalsEqual(ReadLog(path).y, old.y);
  EXPECT_EQ(Listing(dir).size(), 1u);
}

TEST_F(LogWriterTest, DestroyedWithoutCloseRemovesTheTemporary) {
  const Log log = MakeLog(30, false, false);
  {
    LogWriter w = WriterFor(path, log);
    w.Append(log.u.data, log.y.data, Eigen::MatrixXd(30, 0));
  }
  EXPECT_TRUE(Listing(dir).empty());
}

TEST_F(LogWriterTest, CloseWithoutSamplesFailsAndLeavesNothing) {
  const Log log = MakeLog(1, false, false);
  {
    LogWriter w = WriterFor(path, log);
    ExpectError([&] { w.Close(); }, ErrorKind::kInput, path, {"no samples"});
  }
  EXPECT_TRUE(Listing(dir).empty());
}

TEST_F(LogWriterTest, BlockWithWrongColumnCountIsRejected) {
  const Log log = MakeLog(10, false, false);
  LogWriter w = WriterFor(path, log);
  ExpectError([&] { w.Append(log.u.data, log.y.data.leftCols(2), Eigen::MatrixXd(10, 0)); },
              ErrorKind::kInput, path + ":/y", {"2 columns, expected 3"});
  ExpectError([&] { w.Append(log.u.data.topRows(9), log.y.data, Eigen::MatrixXd(10, 0)); },
              ErrorKind::kInput, path + ":/u", {"9 rows, expected 10"});
  ExpectError([&] { w.Append(log.u.data, log.y.data, Eigen::MatrixXd(10, 1)); }, ErrorKind::kInput,
              path + ":/x", {"without a reference"});
}

TEST_F(LogWriterTest, DuplicateChannelNamesAreRejectedBeforeAnyFileIsMade) {
  ExpectError(
      [&] {
        LogWriter w(path, kLogFs, {{"a"}, {"V"}}, {{"s", "s"}, {"m", "m"}}, std::nullopt, {});
      },
      ErrorKind::kInput, path + ":/y", {"duplicate channel name 's'"});
  EXPECT_TRUE(Listing(dir).empty());
}

TEST_F(LogWriterTest, NonPositiveSampleRateIsRejected) {
  ExpectError(
      [&] {
        LogWriter w(path, 0.0, {{}, {}}, {{"s"}, {"m"}}, std::nullopt, {});
      },
      ErrorKind::kInput, path, {"sample rate"});
}

TEST_F(LogWriterTest, InvalidOptionsAreAUsageError) {
  LogWriteOptions o;
  o.compression = 11;
  ExpectError(
      [&] {
        LogWriter w(dir.File("l.h5"), kLogFs, {{}, {}}, {{"s"}, {"m"}}, std::nullopt, {}, o);
      },
      ErrorKind::kUsage, dir.File("l.h5"), {"compression"});
}

TEST_F(LogWriterTest, RefusesToOverwriteAProtectedInput) {
  WriteGood(path);
  ExpectError([&] { WriteLog(MakeLog(5, false, false), path, {}, {path}); }, ErrorKind::kOutput,
              path, {"same file as input"});
  EXPECT_EQ(ReadLog(path).samples(), 40);
}

TEST_F(LogWriterTest, TruthLengthMustMatchTheLog) {
  const Log log = MakeLog(20, false, true);
  LogWriter w = WriterFor(path, log);
  w.Append(log.u.data.topRows(19), log.y.data.topRows(19), Eigen::MatrixXd(19, 0));
  w.SetTruth(*log.truth);
  ExpectError([&] { w.Close(); }, ErrorKind::kInput, path + ":/truth/disturbance",
              {"20 samples, expected 19"});
}

TEST_F(LogWriterTest, TruthPlantMustMatchTheChannels) {
  Log log = MakeLog(20, false, true);
  log.truth->plant->D.resize(3, 1);
  log.truth->plant->B.resize(4, 1);
  log.truth->plant->B.setZero();
  log.truth->plant->D.setZero();
  log.truth->plant->input_names = {"a"};
  log.truth->plant->input_units = {"V"};
  LogWriter w = WriterFor(path, log);
  ExpectError([&] { w.SetTruth(*log.truth); }, ErrorKind::kInput, path + ":/truth/plant",
              {"2 inputs and 3 outputs"});
}

TEST_F(WriteLogTest, ValidatesTheLogBeforeCreatingAFile) {
  Log log = MakeLog(20, true, false);
  log.x->data.resize(19, 1);
  log.x->data.setZero();
  ExpectError([&] { WriteLog(log, path); }, ErrorKind::kInput, path + ":/x",
              {"19 samples, expected 20"});
  EXPECT_TRUE(Listing(dir).empty());
}

// ---------------------------------------------------------------------------------------------
// Validation on read: one bad thing per file, one message each.

TEST(ReadLog, MissingFileSaysSo) {
  ScratchDir dir;
  const std::string path = dir.File("nope.h5");
  ExpectError([&] { ReadLog(path); }, ErrorKind::kInput, path, {"no such file"});
}

TEST(ReadLog, NonHdf5FileSaysSo) {
  ScratchDir dir;
  const std::string path = dir.File("text.h5");
  std::ofstream(path) << "time,y1\n0,1\n";
  ExpectError([&] { ReadLog(path); }, ErrorKind::kInput, path, {"not an HDF5 file"});
}

TEST(ReadLog, EmptyFileIsNotHdf5) {
  ScratchDir dir;
  const std::string path = dir.File("empty.h5");
  std::ofstream(path).close();
  ExpectError([&] { ReadLog(path); }, ErrorKind::kInput, path, {"not an HDF5 file"});
}

TEST(ReadLog, HdfFileWithoutSchemaIsNotAVibisoFile) {
  ScratchDir dir;
  const std::string path = dir.File("other.h5");
  {
    h5::File f(path, h5::File::Mode::kCreate);
    f.WriteMatrix("data", Eigen::MatrixXd::Ones(3, 2));
  }
  ExpectError([&] { ReadLog(path); }, ErrorKind::kInput, path,
              {"not a vibiso file", "no 'schema' attribute"});
}

TEST(ReadLog, ForeignSchemaIsNamed) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetString("schema", "acme.recording"); }, "",
                           {"not a vibiso file", "'acme.recording'", "expected 'vibiso.log'"});
}

TEST(ReadLog, OtherVibisoKindIsNamed) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetString("schema", "vibiso.model"); }, "",
                           {"schema is 'vibiso.model', expected 'vibiso.log'"}, "model.h5");
}

TEST(ReadLog, SchemaThatIsNotTextIsRejected) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetInt("schema", 1); }, "",
                           {"'schema' attribute is not text"});
}

TEST(ReadLog, NewerSchemaVersionSaysWrittenByANewerVibiso) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetInt("schema_version", kLogSchemaVersion + 1); },
                           "", {"schema_version 2", "written by a newer vibiso"});
}

TEST(ReadLog, UnknownSchemaVersionIsRejected) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetInt("schema_version", 0); }, "",
                           {"unknown schema_version 0"});
}

TEST(ReadLog, MissingSchemaVersionIsRejected) {
  ExpectSpoiledLogRejected([](h5::File& f) { ASSERT_GE(H5Adelete(f.id(), "schema_version"), 0); },
                           "", {"'schema_version' is missing"});
}

TEST(ReadLog, SchemaVersionWrittenAsWholeDoubleIsAccepted) {
  ScratchDir dir;
  const std::string path = dir.File("log.h5");
  WriteGood(path);
  Modify(path).SetDouble("schema_version", 1.0);  // as MATLAB's h5writeatt would store it
  EXPECT_EQ(ReadLog(path).samples(), 40);
}

TEST(ReadLog, MissingYIsNamed) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.Remove("y"); }, "", {"missing dataset /y"});
}

TEST(ReadLog, MissingUIsNamed) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.Remove("u"); }, "", {"missing dataset /u"});
}

TEST(ReadLog, NonFiniteValueNamesDatasetChannelAndSample) {
  ExpectSpoiledLogRejected([](h5::File& f) { WriteNaN(f, "y", 17, 1); }, ":/y",
                           {"'acc_2'", "non-finite", "sample 17"});
}

TEST(ReadLog, LengthMismatchNamesBothLengths) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.OpenDataset("u").Resize(39); }, ":/u",
                           {"39 samples, expected 40"});
}

TEST(ReadLog, ChannelNameCountMismatchIsNamed) {
  ExpectSpoiledLogRejected(
      [](h5::File& f) {
        f.OpenDataset("y").SetStrings("channel_names", {"a", "b"});
      },
      ":/y", {"channel_names", "2 entries", "3 columns"});
}

TEST(ReadLog, UnitsCountMismatchIsNamed) {
  ExpectSpoiledLogRejected(
      [](h5::File& f) {
        f.OpenDataset("u").SetStrings("units", {"V", "V", "V"});
      },
      ":/u", {"units", "3 entries", "2 columns"});
}

TEST(ReadLog, MissingChannelNamesIsNamed) {
  ExpectSpoiledLogRejected(
      [](h5::File& f) { ASSERT_GE(H5Adelete(f.OpenDataset("x").id(), "channel_names"), 0); }, ":/x",
      {"'channel_names' is missing"});
}

TEST(ReadLog, ZeroSampleRateIsRejected) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetDouble("sample_rate_hz", 0.0); }, "",
                           {"sample_rate_hz", "positive"});
}

TEST(ReadLog, NegativeSampleRateIsRejected) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetDouble("sample_rate_hz", -250.0); }, "",
                           {"sample_rate_hz", "-250"});
}

TEST(ReadLog, DatasetSampleRateDisagreeingWithRootIsRejected) {
  ExpectSpoiledLogRejected(
      [](h5::File& f) { f.OpenDataset("y").SetDouble("sample_rate_hz", 500.0); }, ":/y",
      {"sample_rate_hz", "500", "250"});
}

TEST(ReadLog, SampleCountAttributeDisagreeingWithDataIsRejected) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.SetInt("n_samples", 41); }, "",
                           {"n_samples", "41", "40 rows"});
}

TEST(ReadLog, OneDimensionalSeriesIsRejected) {
  ExpectSpoiledLogRejected(
      [](h5::File& f) {
        f.Remove("x");
        f.WriteStrings("x", {"not", "numbers"});
      },
      ":/x", {"2-D"});
}

TEST(ReadLog, TruthPlantWithMissingMatrixIsNamed) {
  ExpectSpoiledLogRejected([](h5::File& f) { f.Remove("truth/plant/B"); }, "", {"/truth/plant/B"});
}

TEST(ReadLog, NaNInTruthDisturbanceIsNamed) {
  ExpectSpoiledLogRejected([](h5::File& f) { WriteNaN(f, "truth/disturbance", 3, 2); },
                           ":/truth/disturbance", {"'acc_3'", "sample 3"});
}

}  // namespace
}  // namespace vibiso
