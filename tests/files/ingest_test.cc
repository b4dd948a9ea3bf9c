#include "vibiso/files/ingest/ingest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "ingest_reference.h"
#include "ingest_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/log_file.h"

namespace vibiso {
namespace {

using testing::BitEqual;
using testing::DataFile;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::ScratchDir;
using testing::WriteMat;
using testing::WriteText;
namespace ref = testing::ingest_reference;

// Values in the log are the source numbers bit for bit (text: correctly rounded parse; .mat
// and WAV: exact widening); the tests compare with memcmp, so there is no tolerance at all.
constexpr double kIngestRoundTripTol = 0.0;
// Column sums against math.fsum: only this test's own summation rounding, N <= 2048 terms.
constexpr double kIngestSumRelTol = 1e-12;

struct Caught {
  std::string what = "(no error)";
  ErrorKind kind = ErrorKind::kUsage;
  bool thrown = false;
};

Caught TryIngest(const IngestOptions& o) {
  Caught c;
  try {
    Ingest(o);
  } catch (const Error& e) {
    c.what = e.what();
    c.kind = e.kind();
    c.thrown = true;
  }
  return c;
}

IngestOptions Options(const std::string& in, const std::string& out, const std::string& fs,
                      const std::string& inputs, const std::string& outputs) {
  IngestOptions o;
  o.input = in;
  o.output = out;
  o.fs = fs;
  o.inputs = inputs;
  o.outputs = outputs;
  o.progress = false;
  return o;
}

// Writes `text` to `name` and expects ingesting it with these options to be an input error
// naming `message`.
void ExpectTextInputRefused(const std::string& name, const std::string& text, const std::string& fs,
                            const std::string& inputs, const std::string& outputs,
                            const std::string& message) {
  ScratchDir dir;
  WriteText(dir.File(name), text);
  testing::ExpectErrorNaming(
      [&] { Ingest(Options(dir.File(name), dir.File("out.h5"), fs, inputs, outputs)); },
      ErrorKind::kInput, message);
}

// Files in `dir` other than `keep` (catches outputs and temporaries left behind).
std::vector<std::string> Leftovers(const ScratchDir& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
  }
  return out;
}

void ExpectColumnSums(const Eigen::MatrixXd& m, const ref::DataFile& want, int first_col) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    const double s = want.column_sum[first_col + c];
    EXPECT_NEAR(m.col(c).sum(), s, kIngestSumRelTol * std::abs(s)) << want.path << " column " << c;
  }
}

// ---- real recordings ------------------------------------------------------------------------

TEST(Ingest, CdPlayerArmRoundTripsBitExactWithReferenceColumnSums) {
  ScratchDir dir;
  const std::string in = DataFile("daisy_cd_player_arm.dat");
  const IngestResult r = Ingest(Options(in, dir.File("cd.h5"), "1", "1,2", "3-4"));
  EXPECT_EQ(r.rows, ref::kCdPlayerArm.rows);
  const Log log = ReadLog(dir.File("cd.h5"));
  ASSERT_EQ(log.samples(), 2048);
  const Eigen::MatrixXd text = testing::StrtodTable(in, 0);
  EXPECT_TRUE(BitEqual(log.u.data, text.leftCols(2)));
  EXPECT_TRUE(BitEqual(log.y.data, text.rightCols(2)));
  ExpectColumnSums(log.u.data, ref::kCdPlayerArm, 0);
  ExpectColumnSums(log.y.data, ref::kCdPlayerArm, 2);
  EXPECT_THAT(log.u.names, ElementsAre("u1", "u2"));
  EXPECT_THAT(log.y.names, ElementsAre("y1", "y2"));
  EXPECT_THAT(log.y.units, ElementsAre("", ""));  // unknown unless --units says
  EXPECT_FALSE(log.x.has_value());
  EXPECT_EQ(log.fs(), 1.0);
  EXPECT_EQ(kIngestRoundTripTol, 0.0);
}

TEST(Ingest, CwruExcerptIsOutputOnlyWithHeaderNamesAndUnits) {
  ScratchDir dir;
  IngestOptions o = Options(DataFile("cwru_130_de_fe_first2000.csv"), dir.File("cwru.h5"), "12000",
                            "none", "de_accel,fe_accel");
  o.units = "g";
  const IngestResult r = Ingest(o);
  EXPECT_EQ(r.rows, 2000);
  EXPECT_DOUBLE_EQ(r.duration_s, 2000.0 / 12000.0);
  const Log log = ReadLog(dir.File("cwru.h5"));
  EXPECT_EQ(log.u.channels(), 0);
  EXPECT_EQ(log.u.samples(), 2000);
  EXPECT_THAT(log.y.names, ElementsAre("de_accel", "fe_accel"));
  EXPECT_THAT(log.y.units, ElementsAre("g", "g"));
  EXPECT_EQ(log.fs(), 12000.0);
  EXPECT_TRUE(BitEqual(log.y.data, testing::StrtodTable(o.input, 1)));
  ExpectColumnSums(log.y.data, ref::kCwru2000, 0);
}

TEST(Ingest, DryerIsSisoWithItsTwoLevelInput) {
  ScratchDir dir;
  Ingest(Options(DataFile("daisy_dryer.dat"), dir.File("d.h5"), "12.5", "1", "2"));
  const Log log = ReadLog(dir.File("d.h5"));
  ASSERT_EQ(log.samples(), ref::kDryer.rows);
  ExpectColumnSums(log.u.data, ref::kDryer, 0);
  ExpectColumnSums(log.y.data, ref::kDryer, 1);
  for (Eigen::Index k = 0; k < log.samples(); ++k) {
    ASSERT_TRUE(log.u.data(k, 0) == 3.41 || log.u.data(k, 0) == 6.41) << k;
  }
}

TEST(Ingest, SharedCwruFileIngestsAllSixtyThousandRows) {
  const std::string in = testing::SharedFile(
      "external/cwru-bearing-or007/cwru_130_OR007at6_0hp_12k_DE_FE_first60000.csv");
  if (!testing::Exists(in)) GTEST_SKIP() << in << " not present";
  ScratchDir dir;
  const IngestResult r = Ingest(Options(in, dir.File("c.h5"), "12000", "none", "1,2"));
  EXPECT_EQ(r.rows, 60000);
  EXPECT_EQ(r.input_sha256, "f23b0821fd6e81484281ad8ccb587cb27bd3eaa5bb463ae353111aefa8f07c6f");
  EXPECT_TRUE(BitEqual(ReadLog(dir.File("c.h5")).y.data, testing::StrtodTable(in, 1)));
}

TEST(Ingest, ProvenanceRecordsCommandLineOptionsAndInputChecksum) {
  ScratchDir dir;
  IngestOptions o = Options(DataFile("daisy_dryer.dat"), dir.File("d.h5"), "1", "1", "2");
  o.command_line = "vibiso ingest daisy_dryer.dat --fs 1 --inputs 1 --outputs 2 -o d.h5";
  const IngestResult r = Ingest(o);
  const Log log = ReadLog(dir.File("d.h5"));
  EXPECT_EQ(log.provenance.command_line, o.command_line);
  ASSERT_EQ(log.provenance.inputs.size(), 1u);
  EXPECT_EQ(log.provenance.inputs[0].path, o.input);
  // The committed file's digest (data/README.md), which is also `sha256sum`'s.
  EXPECT_EQ(log.provenance.inputs[0].sha256,
            "adcb2f5a1d9e174d08dd49f7f037626745b5e69cbda0bc1e8dca2a7c687d4538");
  EXPECT_EQ(r.input_sha256, log.provenance.inputs[0].sha256);
  EXPECT_THAT(log.provenance.options, HasSubstr("[ingest]\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("inputs = \"1\""));
  EXPECT_THAT(log.provenance.options, HasSubstr("fs_hz = 1.0"));
}

// ---- streaming ------------------------------------------------------------------------------

std::string RandomCsv(int rows, uint64_t seed, Eigen::MatrixXd* values) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(0.0, 1.0);
  std::string text = "t,u1,y1,y2,x1\r\n";
  values->resize(rows, 4);
  char buf[128];
  for (int k = 0; k < rows; ++k) {
    for (int c = 0; c < 4; ++c) (*values)(k, c) = d(rng) * std::pow(10.0, c - 2);
    std::snprintf(buf, sizeof(buf), "%d,%.17g,%.17g,%.17g,%.17g\r\n", k, (*values)(k, 0),
                  (*values)(k, 1), (*values)(k, 2), (*values)(k, 3));
    text += buf;
  }
  return text;
}

TEST(Ingest, StreamsManySmallBlocksIntoTheSameValues) {
  ScratchDir dir;
  Eigen::MatrixXd v;
  WriteText(dir.File("r.csv"), RandomCsv(20011, 11, &v));
  IngestOptions o = Options(dir.File("r.csv"), dir.File("r.h5"), "1000", "u1", "y1,y2");
  o.reference = "x1";
  o.write.chunk_rows = 1000;  // 21 blocks, the last one partial
  o.table.buffer_bytes = 4096;
  Ingest(o);
  const Log log = ReadLog(dir.File("r.h5"));
  ASSERT_EQ(log.samples(), 20011);
  EXPECT_TRUE(BitEqual(log.u.data, v.col(0)));
  EXPECT_TRUE(BitEqual(log.y.data, v.middleCols(1, 2)));
  ASSERT_TRUE(log.x.has_value());
  EXPECT_TRUE(BitEqual(log.x->data, v.col(3)));
  EXPECT_THAT(log.x->names, ElementsAre("x1"));
}

TEST(Ingest, BadLastLineOfALongFileLeavesNoOutputAndNoTemporary) {
  ScratchDir dir;
  Eigen::MatrixXd v;
  std::string text = RandomCsv(50000, 12, &v);
  text += "50000,1,2,oops,4\r\n";
  WriteText(dir.File("r.csv"), text);
  IngestOptions o = Options(dir.File("r.csv"), dir.File("r.h5"), "1000", "2", "3,4");
  o.write.chunk_rows = 512;
  const Caught c = TryIngest(o);
  EXPECT_EQ(c.kind, ErrorKind::kInput);
  EXPECT_THAT(c.what, HasSubstr("r.csv: line 50002, column 4 ('y2'): not a number: 'oops'"));
  EXPECT_THAT(Leftovers(dir, {"r.csv"}), ::testing::IsEmpty());
}

TEST(Ingest, UnusedColumnsMayHoldText) {
  ScratchDir dir;
  WriteText(dir.File("t.csv"), "time,u,y\n10:00:00.000,1,2\n10:00:00.001,3,4\n");
  Ingest(Options(dir.File("t.csv"), dir.File("t.h5"), "1000", "u", "y"));
  EXPECT_EQ(ReadLog(dir.File("t.h5")).y.data(1, 0), 4.0);
}

// ---- column selection, names and units ------------------------------------------------------

TEST(ParseColumnList, AcceptsNamesIndicesAndRangesInTheOrderGiven) {
  const std::vector<std::string> names = {"t", "u1", "u2", "y1", "y2"};
  EXPECT_THAT(ParseColumnList("u2,u1", names, 5, "--inputs", "f"), ElementsAre(2, 1));
  EXPECT_THAT(ParseColumnList("4-5", names, 5, "--outputs", "f"), ElementsAre(3, 4));
  EXPECT_THAT(ParseColumnList(" 1 , y2,2-3", names, 5, "--outputs", "f"), ElementsAre(0, 4, 1, 2));
  EXPECT_TRUE(ParseColumnList("none", names, 5, "--inputs", "f").empty());
  EXPECT_TRUE(ParseColumnList("", names, 5, "--reference", "f").empty());
}

TEST(ParseColumnList, HeaderNameWinsOverTheIndexReading) {
  const std::vector<std::string> names = {"2", "1"};
  EXPECT_THAT(ParseColumnList("1", names, 2, "--outputs", "f"), ElementsAre(1));
}

TEST(ParseColumnList, UnknownNameListsTheAvailableColumns) {
  const std::vector<std::string> names = {"de_accel", "fe_accel"};
  try {
    ParseColumnList("ba_accel", names, 2, "--outputs", "cwru.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_STREQ(e.what(),
                 "cwru.csv: --outputs: no column 'ba_accel'; available: 1 'de_accel', 2 "
                 "'fe_accel'");
  }
}

TEST(ParseColumnList, OutOfRangeAndEmptyEntriesAreUsageErrors) {
  const std::vector<std::string> none;
  EXPECT_THROW(ParseColumnList("5", none, 4, "--outputs", "f"), Error);
  EXPECT_THROW(ParseColumnList("0", none, 4, "--outputs", "f"), Error);
  EXPECT_THROW(ParseColumnList("3-2", none, 4, "--outputs", "f"), Error);
  EXPECT_THROW(ParseColumnList("1,,2", none, 4, "--outputs", "f"), Error);
  try {
    ParseColumnList("7", none, 4, "--outputs", "cd.dat");
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the file has 4 columns and no header, so use indices 1..4"));
  }
}

TEST(Ingest, ColumnUsedTwiceIsAUsageError) {
  ScratchDir dir;
  const std::string in = DataFile("daisy_cd_player_arm.dat");
  const Caught across = TryIngest(Options(in, dir.File("o.h5"), "1", "1,2", "2,3"));
  EXPECT_EQ(across.kind, ErrorKind::kUsage);
  EXPECT_THAT(across.what, HasSubstr("column 2 is selected twice (--inputs and --outputs)"));
  const Caught within = TryIngest(Options(in, dir.File("o.h5"), "1", "1", "3,3-4"));
  EXPECT_THAT(within.what, HasSubstr("column 3 is selected twice (in --outputs)"));
  EXPECT_THAT(Leftovers(dir, {}), ::testing::IsEmpty());
}

TEST(Ingest, GroupUnitsOverrideTheCommonUnit) {
  ScratchDir dir;
  IngestOptions o =
      Options(DataFile("daisy_cd_player_arm.dat"), dir.File("o.h5"), "1", "1,2", "3,4");
  o.units = "V";
  o.output_units = {"m/s^2", "m"};
  Ingest(o);
  const Log log = ReadLog(dir.File("o.h5"));
  EXPECT_THAT(log.u.units, ElementsAre("V", "V"));
  EXPECT_THAT(log.y.units, ElementsAre("m/s^2", "m"));
}

TEST(Ingest, UnitCountThatFitsNoGroupIsAUsageError) {
  ScratchDir dir;
  IngestOptions o =
      Options(DataFile("daisy_cd_player_arm.dat"), dir.File("o.h5"), "1", "1,2", "3,4");
  o.input_units = {"N", "N", "N"};
  const Caught c = TryIngest(o);
  EXPECT_EQ(c.kind, ErrorKind::kUsage);
  EXPECT_THAT(c.what, HasSubstr("--input-units: 3 units given for 2 channels"));
}

TEST(Ingest, SameHeaderNameOnTwoSelectedColumnsIsRejected) {
  ExpectTextInputRefused("d.csv", "a,y,y\n1,2,3\n", "1", "1", "2,3",
                         "column 2 ('y') and column 3 ('y') have the same name");
}

// ---- sample rate ----------------------------------------------------------------------------

TEST(Ingest, TextNeedsAPositiveSampleRate) {
  ScratchDir dir;
  const std::string in = DataFile("daisy_dryer.dat");
  for (const char* fs : {"", "0", "-5", "abc", "inf", "nan"}) {
    const Caught c = TryIngest(Options(in, dir.File("o.h5"), fs, "1", "2"));
    EXPECT_EQ(c.kind, ErrorKind::kUsage) << fs;
    EXPECT_THAT(c.what, HasSubstr("--fs")) << fs;
  }
  EXPECT_THAT(Leftovers(dir, {}), ::testing::IsEmpty());
}

// ---- bad inputs -----------------------------------------------------------------------------

TEST(Ingest, MissingEmptyAndHeaderOnlyInputsAreInputErrors) {
  ScratchDir dir;
  WriteText(dir.File("empty.csv"), "");
  WriteText(dir.File("header.csv"), "u,y\r\n\r\n");
  const Caught missing = TryIngest(Options(dir.File("no.csv"), dir.File("o.h5"), "1", "1", "2"));
  EXPECT_EQ(missing.kind, ErrorKind::kInput);
  EXPECT_THAT(missing.what, HasSubstr("no.csv: cannot open"));
  const Caught empty = TryIngest(Options(dir.File("empty.csv"), dir.File("o.h5"), "1", "1", "2"));
  EXPECT_THAT(empty.what, HasSubstr("empty.csv: empty file"));
  const Caught header = TryIngest(Options(dir.File("header.csv"), dir.File("o.h5"), "1", "u", "y"));
  EXPECT_EQ(header.kind, ErrorKind::kInput);
  EXPECT_THAT(header.what, HasSubstr("header.csv: header only"));
  EXPECT_THAT(Leftovers(dir, {"empty.csv", "header.csv"}), ::testing::IsEmpty());
}

TEST(Ingest, OutputThatIsTheInputIsRefusedAndTheInputKept) {
  ScratchDir dir;
  WriteText(dir.File("in.csv"), "u,y\n1,2\n");
  ASSERT_EQ(symlink(dir.File("in.csv").c_str(), dir.File("link.h5").c_str()), 0);
  const Caught same = TryIngest(Options(dir.File("in.csv"), dir.File("in.csv"), "1", "u", "y"));
  EXPECT_EQ(same.kind, ErrorKind::kOutput);
  EXPECT_THAT(same.what, HasSubstr("same file as input"));
  const Caught link = TryIngest(Options(dir.File("in.csv"), dir.File("link.h5"), "1", "u", "y"));
  EXPECT_EQ(link.kind, ErrorKind::kOutput);
  EXPECT_EQ(testing::ReadText(dir.File("in.csv")), "u,y\n1,2\n");
  EXPECT_THAT(Leftovers(dir, {"in.csv", "link.h5"}), ::testing::IsEmpty());
}

TEST(Ingest, HdfFileAsInputIsNamedAsSuch) {
  ScratchDir dir;
  Ingest(Options(DataFile("daisy_dryer.dat"), dir.File("d.h5"), "1", "1", "2"));
  testing::ExpectErrorNaming(
      [&] { Ingest(Options(dir.File("d.h5"), dir.File("e.h5"), "1", "1", "2")); },
      ErrorKind::kInput, "is an HDF5 file");
}

// ---- MAT-files ------------------------------------------------------------------------------

struct MatCase {
  mat_ft ft;
  const char* name;
};

TEST(Ingest, MatVariablesRoundTripBitExactInV5AndV73) {
  ScratchDir dir;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> d(0.0, 1.0);
  std::vector<double> u(2 * 3000), y(3000), x(3000);
  for (auto* v : {&u, &y, &x}) {
    for (auto& e : *v) e = d(rng);
  }
  for (const MatCase& mc : {MatCase{MAT_FT_MAT5, "v5.mat"}, MatCase{MAT_FT_MAT73, "v73.mat"}}) {
    WriteMat(dir.File(mc.name), mc.ft,
             {{"u", 3000, 2, MAT_C_DOUBLE, u},
              {"y", 1, 3000, MAT_C_DOUBLE, y},  // a row vector, as MATLAB users often save
              {"shaker", 3000, 1, MAT_C_DOUBLE, x},
              {"Fs", 1, 1, MAT_C_DOUBLE, {5000.0}}});
    IngestOptions o =
        Options(dir.File(mc.name), dir.File(std::string(mc.name) + ".h5"), "Fs", "u", "y");
    o.reference = "shaker";
    const IngestResult r = Ingest(o);
    EXPECT_EQ(r.format, "mat");
    const Log log = ReadLog(o.output);
    EXPECT_EQ(log.fs(), 5000.0) << mc.name;
    EXPECT_TRUE(BitEqual(log.u.data, Eigen::Map<Eigen::MatrixXd>(u.data(), 3000, 2))) << mc.name;
    EXPECT_TRUE(BitEqual(log.y.data, Eigen::Map<Eigen::MatrixXd>(y.data(), 3000, 1))) << mc.name;
    EXPECT_TRUE(BitEqual(log.x->data, Eigen::Map<Eigen::MatrixXd>(x.data(), 3000, 1)));
    EXPECT_THAT(log.u.names, ElementsAre("u_1", "u_2"));
    EXPECT_THAT(log.y.names, ElementsAre("y"));
    EXPECT_THAT(log.x->names, ElementsAre("shaker"));
  }
}

TEST(Ingest, MatColumnOfAMatrixVariableIsSelectedWithVarColon) {
  ScratchDir dir;
  std::vector<double> data(4 * 10);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<double>(i);
  WriteMat(dir.File("m.mat"), MAT_FT_MAT5, {{"data", 10, 4, MAT_C_DOUBLE, data}});
  Ingest(Options(dir.File("m.mat"), dir.File("m.h5"), "100", "data:1", "data:3-4"));
  const Log log = ReadLog(dir.File("m.h5"));
  EXPECT_THAT(log.u.names, ElementsAre("data_1"));
  EXPECT_THAT(log.y.names, ElementsAre("data_3", "data_4"));
  EXPECT_EQ(log.y.data(0, 0), 20.0);  // column 3 starts at linear index 20
  EXPECT_EQ(log.y.data(9, 1), 39.0);
  const Caught dup =
      TryIngest(Options(dir.File("m.mat"), dir.File("n.h5"), "100", "data:1", "data"));
  EXPECT_EQ(dup.kind, ErrorKind::kUsage);
  EXPECT_THAT(dup.what, HasSubstr("'data:1' is selected twice (--inputs and --outputs)"));
}

TEST(Ingest, MatUnknownVariableIsAUsageErrorListingTheVariables) {
  ScratchDir dir;
  WriteMat(dir.File("c.mat"), MAT_FT_MAT5,
           {{"X130_DE_time", 5, 1, MAT_C_DOUBLE, {1, 2, 3, 4, 5}},
            {"X130RPM", 1, 1, MAT_C_DOUBLE, {1796}}});
  const Caught c = TryIngest(Options(dir.File("c.mat"), dir.File("c.h5"), "12000", "none", "DE"));
  EXPECT_EQ(c.kind, ErrorKind::kUsage);
  EXPECT_THAT(c.what, HasSubstr("c.mat: --outputs: no variable 'DE'; the file has: "
                                "X130_DE_time (5x1 double), X130RPM (1x1 double)"));
  const Caught fs =
      TryIngest(Options(dir.File("c.mat"), dir.File("c.h5"), "", "none", "X130_DE_time"));
  EXPECT_EQ(fs.kind, ErrorKind::kUsage);
  EXPECT_THAT(fs.what, HasSubstr("--fs: required for .mat input"));
  EXPECT_THAT(Leftovers(dir, {"c.mat"}), ::testing::IsEmpty());
}

TEST(Ingest, MatVariablesOfDifferentLengthsAreRejected) {
  ScratchDir dir;
  WriteMat(dir.File("l.mat"), MAT_FT_MAT73,
           {{"u", 5, 1, MAT_C_DOUBLE, {1, 2, 3, 4, 5}}, {"y", 4, 1, MAT_C_DOUBLE, {1, 2, 3, 4}}});
  testing::ExpectErrorNaming(
      [&] { Ingest(Options(dir.File("l.mat"), dir.File("l.h5"), "10", "u", "y")); },
      ErrorKind::kInput, "variable 'y' has 4 samples but 'u' has 5");
}

TEST(Ingest, MatExtensionOnATextFileIsNamed) {
  ExpectTextInputRefused("t.mat", "1 2\n", "10", "1", "2", "t.mat: not a MATLAB v5/v7.3 MAT-file");
}

// ---- WAV ------------------------------------------------------------------------------------

Eigen::MatrixXd WavCodes() {
  Eigen::MatrixXd codes(800, 3);
  for (Eigen::Index k = 0; k < codes.rows(); ++k) {
    codes(k, 0) = (k * 37) % 65536 - 32768;
    codes(k, 1) = -((k * 101) % 30000);
    codes(k, 2) = (k % 2) ? 32767 : -32768;
  }
  return codes;
}

TEST(Ingest, WavTakesItsRateFromTheFileAndChannelsAsColumns) {
  ScratchDir dir;
  const Eigen::MatrixXd codes = WavCodes();
  testing::WriteWav(dir.File("a.wav"), 8000, codes);
  IngestOptions o = Options(dir.File("a.wav"), dir.File("a.h5"), "", "1", "2-3");
  o.output_units = {"1"};
  const IngestResult r = Ingest(o);
  EXPECT_EQ(r.format, "wav");
  const Log log = ReadLog(dir.File("a.h5"));
  EXPECT_EQ(log.fs(), 8000.0);
  EXPECT_TRUE(BitEqual(log.u.data, codes.col(0) / 32768.0));
  EXPECT_TRUE(BitEqual(log.y.data, codes.rightCols(2) / 32768.0));
  EXPECT_THAT(log.y.names, ElementsAre("y1", "y2"));
  EXPECT_THAT(log.y.units, ElementsAre("1", "1"));
}

TEST(Ingest, WavRateGivenOnTheCommandLineMustAgree) {
  ScratchDir dir;
  testing::WriteWav(dir.File("a.wav"), 8000, WavCodes());
  EXPECT_FALSE(
      TryIngest(Options(dir.File("a.wav"), dir.File("ok.h5"), "8000", "none", "1")).thrown);
  const Caught c = TryIngest(Options(dir.File("a.wav"), dir.File("bad.h5"), "8001", "none", "1"));
  EXPECT_EQ(c.kind, ErrorKind::kUsage);
  EXPECT_THAT(c.what, HasSubstr("--fs 8001 disagrees with the sample rate of"));
  EXPECT_THAT(c.what, HasSubstr("(8000 Hz)"));
  EXPECT_THAT(Leftovers(dir, {"a.wav", "ok.h5"}), ::testing::IsEmpty());
}

// ---- DAQ exports: time column, header units, preambles --------------------------------------

// Jitter figures recomputed here from the same doubles in the same order: only the rounding of
// the square root and of the sums, N <= 4000 terms.
constexpr double kDaqJitterRelTol = 1e-9;

// A DAQ-style export: a comment preamble, `header`, then rows "t;v1;v2..." with the time in the
// header's unit (t_s / seconds_per_unit) and every number printed to round-trip.
std::string DaqExport(const std::string& header, const std::vector<double>& t_s,
                      const Eigen::MatrixXd& v, double seconds_per_unit = 1.0) {
  std::string text = "# exported by DAQ-Studio 4.2 (test)\n# operator: bench 3\n" + header + "\n";
  char buf[64];
  for (size_t k = 0; k < t_s.size(); ++k) {
    std::snprintf(buf, sizeof(buf), "%.17g", t_s[k] / seconds_per_unit);
    text += buf;
    for (Eigen::Index c = 0; c < v.cols(); ++c) {
      std::snprintf(buf, sizeof(buf), ";%.17g", v(static_cast<Eigen::Index>(k), c));
      text += buf;
    }
    text += "\n";
  }
  return text;
}

std::vector<double> GridTimes(int rows, double fs) {
  std::vector<double> t(static_cast<size_t>(rows));
  for (int k = 0; k < rows; ++k) t[k] = k / fs;
  return t;
}

Eigen::MatrixXd TwoChannels(int rows, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(0.0, 1.0);
  Eigen::MatrixXd v(rows, 2);
  for (int k = 0; k < rows; ++k) v.row(k) << d(rng), 0.1 * d(rng);
  return v;
}

IngestOptions TimeOptions(const ScratchDir& dir, const std::string& in, const std::string& outputs,
                          const std::string& time_column = "time") {
  IngestOptions o = Options(dir.File(in), dir.File("out.h5"), "", "none", outputs);
  o.time_column = time_column;
  return o;
}

TEST(Ingest, DaqExportTakesRateNamesAndUnitsFromTheFile) {
  ScratchDir dir;
  const double fs = 2000.0;
  const Eigen::MatrixXd v = TwoChannels(500, 21);
  // Time in ms; the columns selected by bare name and by full header text.
  WriteText(dir.File("daq.csv"),
            DaqExport("time [ms];geo1 [mV];piezo1 [V]", GridTimes(500, fs), v, 1e-3));
  const IngestResult r = Ingest(TimeOptions(dir, "daq.csv", "geo1,piezo1 [V]"));
  EXPECT_EQ(r.fs, fs);  // a uniform grid: (N - 1) / (t_last - t_first) to 12 digits
  ASSERT_TRUE(r.time.has_value());
  EXPECT_EQ(r.time->column, "1 ('time [ms]')");
  EXPECT_EQ(r.time->unit, "ms");
  EXPECT_EQ(r.time->rows_in, 500);
  EXPECT_EQ(r.time->gaps, 0);
  EXPECT_FALSE(r.time->resampled);
  EXPECT_LT(r.time->jitter_max_rel, 1e-9);  // only the rounding of ms -> s
  const Log log = ReadLog(dir.File("out.h5"));
  EXPECT_THAT(log.y.names, ElementsAre("geo1", "piezo1"));
  EXPECT_THAT(log.y.units, ElementsAre("mV", "V"));
  EXPECT_EQ(log.u.channels(), 0);
  EXPECT_TRUE(BitEqual(log.y.data, v));  // the time column is not a channel
  EXPECT_EQ(log.fs(), fs);
  EXPECT_THAT(r.BriefReport(), HasSubstr("\ntime: column 1 ('time [ms]'), median step 0.0005 s "
                                         "(2000 Hz); jitter max"));
}

TEST(Ingest, TimeColumnSelectedByIndexAndSecondsByDefault) {
  ScratchDir dir;
  const Eigen::MatrixXd v = TwoChannels(100, 22);
  WriteText(dir.File("t.csv"), DaqExport("t;a;b", GridTimes(100, 48000.0), v));
  IngestOptions o = TimeOptions(dir, "t.csv", "2-3", "1");
  const IngestResult r = Ingest(o);
  EXPECT_EQ(r.fs, 48000.0);
  EXPECT_EQ(r.time->unit, "s");
}

TEST(Ingest, TimeColumnJitterIsTheMaxAndRmsDeviationFromTheMedianStep) {
  ScratchDir dir;
  const int n = 4001;
  const double h = 1e-3;
  std::vector<double> t(n);
  for (int k = 0; k < n; ++k) t[k] = k * h + 0.1 * h * std::sin(0.7 * k);
  WriteText(dir.File("j.csv"), DaqExport("time [s];geo1 [mV];geo2 [mV]", t, TwoChannels(n, 23)));
  const IngestResult r = Ingest(TimeOptions(dir, "j.csv", "geo1,geo2"));
  std::vector<double> steps;
  for (int k = 1; k < n; ++k) steps.push_back(t[k] - t[k - 1]);
  std::vector<double> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2 - 1] +
                        0.5 * (sorted[sorted.size() / 2] - sorted[sorted.size() / 2 - 1]);
  double max_rel = 0.0, sum_sq = 0.0;
  for (double s : steps) {
    max_rel = std::max(max_rel, std::abs(s - median) / median);
    sum_sq += ((s - median) / median) * ((s - median) / median);
  }
  EXPECT_EQ(r.time->median_step_s, median);  // exact: 4000 steps, all in the sample
  EXPECT_EQ(r.time->median_sample, 4000);
  EXPECT_EQ(r.fs, 1.0 / median);
  EXPECT_NEAR(r.time->jitter_max_rel, max_rel, kDaqJitterRelTol * max_rel);
  const double rms = std::sqrt(sum_sq / (n - 1));
  EXPECT_NEAR(r.time->jitter_rms_rel, rms, kDaqJitterRelTol * rms);
  // Steps deviate by 0.1 (sin(0.7 k) - sin(0.7 (k - 1))), up to 0.2 sin(0.35) = 0.0686.
  EXPECT_GT(r.time->jitter_max_rel, 0.06);
  EXPECT_EQ(r.time->gaps, 0);
}

TEST(Ingest, TimeGapIsAnInputErrorNamingFileColumnLineAndFlag) {
  ScratchDir dir;
  std::vector<double> t = GridTimes(300, 100.0);
  for (size_t k = 150; k < t.size(); ++k) t[k] += 0.04;  // row 150 comes 5 steps after row 149
  WriteText(dir.File("g.csv"), DaqExport("time [s];geo1 [mV];geo2 [mV]", t, TwoChannels(300, 24)));
  IngestOptions o = TimeOptions(dir, "g.csv", "geo1,geo2");
  const Caught c = TryIngest(o);
  EXPECT_EQ(c.kind, ErrorKind::kInput);
  // Two preamble lines and the header: row 150 is line 154.
  EXPECT_THAT(c.what, HasSubstr(dir.File("g.csv") + ": time column 1 ('time [s]'): gap of 0.05 s "
                                                    "(5 x the median step 0.01 s) after t = 1.49"));
  EXPECT_THAT(c.what, HasSubstr("at line 154;"));
  EXPECT_THAT(c.what, HasSubstr("--allow-gaps"));
  EXPECT_EQ(c.what.find('\n'), std::string::npos);
  EXPECT_THAT(Leftovers(dir, {"g.csv"}), ::testing::IsEmpty());

  o.allow_gaps = true;
  const IngestResult r = Ingest(o);
  EXPECT_EQ(r.rows, 300);
  EXPECT_EQ(r.time->gaps, 1);
  EXPECT_NEAR(r.time->largest_gap_s, 0.05, 1e-12);
  EXPECT_EQ(r.time->first_gap_time_s, t[149]);
  EXPECT_EQ(r.time->first_gap_line, 154);
  EXPECT_LT(r.time->jitter_max_rel, 1e-9);  // the gap is not jitter
  EXPECT_THAT(r.BriefReport(), HasSubstr("1 gap above 1.5 x the median step (largest 0.05 s"));

  // A wider tolerance takes the step as jitter instead.
  std::filesystem::remove(dir.File("out.h5"));
  o.allow_gaps = false;
  o.max_gap = 6.0;
  const IngestResult wide = Ingest(o);
  EXPECT_EQ(wide.time->gaps, 0);
  EXPECT_NEAR(wide.time->jitter_max_rel, 4.0, 1e-9);  // a step of 5 median steps
}

TEST(Ingest, NonIncreasingTimeIsAnInputError) {
  ScratchDir dir;
  WriteText(dir.File("n.csv"), "t;y\n0;1\n0.1;2\n0.1;3\n0.3;4\n");
  const Caught c = TryIngest(TimeOptions(dir, "n.csv", "y", "t"));
  EXPECT_EQ(c.kind, ErrorKind::kInput);
  EXPECT_THAT(c.what, HasSubstr("n.csv: line 4, time column 1 ('t'): 0.1 s is not after the "
                                "previous row's 0.1 s"));
  WriteText(dir.File("one.csv"), "t;y\n0;1\n");
  EXPECT_THAT(TryIngest(TimeOptions(dir, "one.csv", "y", "t")).what,
              HasSubstr("time column 1 ('t'): 1 row; a rate needs at least 2 time stamps"));
}

TEST(Ingest, FsAndTimeColumnMustAgree) {
  ScratchDir dir;
  WriteText(dir.File("a.csv"),
            DaqExport("time;y", GridTimes(50, 1000.0), TwoChannels(50, 25).leftCols(1)));
  IngestOptions o = TimeOptions(dir, "a.csv", "y");
  o.fs = "1000.5";  // 5e-4 relative: agrees, and the given rate is used
  EXPECT_EQ(Ingest(o).fs, 1000.5);
  std::filesystem::remove(dir.File("out.h5"));
  o.fs = "1024";
  const Caught c = TryIngest(o);
  EXPECT_EQ(c.kind, ErrorKind::kUsage);
  EXPECT_THAT(c.what, HasSubstr("--fs 1024 disagrees with --time-column time (1 / median step = "
                                "1000 Hz)"));
  EXPECT_THAT(Leftovers(dir, {"a.csv"}), ::testing::IsEmpty());
}

TEST(Ingest, TimeColumnOptionsAreCheckedBeforeReading) {
  ScratchDir dir;
  WriteText(dir.File("u.csv"), "time [mV];y\n0;1\n1;2\n");
  const Caught unit = TryIngest(TimeOptions(dir, "u.csv", "y"));
  EXPECT_EQ(unit.kind, ErrorKind::kUsage);
  EXPECT_THAT(unit.what, HasSubstr("--time-column: column 1 ('time [mV]') has the unit 'mV', not "
                                   "a time (s, ms, us or ns)"));
  WriteText(dir.File("s.csv"), "time [s];y\n0;1\n1;2\n");
  const Caught twice = TryIngest(TimeOptions(dir, "s.csv", "time"));
  EXPECT_THAT(twice.what, HasSubstr("is selected twice (--time-column and --outputs)"));
  IngestOptions o = Options(dir.File("u.csv"), dir.File("o.h5"), "1", "none", "y");
  o.resample = true;
  EXPECT_THAT(TryIngest(o).what, HasSubstr("--resample: needs --time-column"));
  o = TimeOptions(dir, "u.csv", "y");
  o.max_gap = 1.0;
  EXPECT_THAT(TryIngest(o).what,
              HasSubstr("--max-gap: expected a multiple of the median step > 1"));
  testing::WriteWav(dir.File("w.wav"), 8000, Eigen::MatrixXd::Zero(10, 2));
  o = TimeOptions(dir, "w.wav", "2", "1");
  const Caught wav = TryIngest(o);
  EXPECT_EQ(wav.kind, ErrorKind::kUsage);
  EXPECT_THAT(wav.what, HasSubstr("--time-column: only for text input"));
}

TEST(Ingest, ResamplingAJitteredSineMatchesTheExactSineOnTheGrid) {
  ScratchDir dir;
  const int n = 3001;
  const double fs = 1000.0, f = 20.0, w = 2.0 * M_PI * f;
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  std::vector<double> t(n);
  Eigen::MatrixXd v(n, 2);
  for (int k = 0; k < n; ++k) {
    t[k] = 0.5 + (k + jitter(rng)) / fs;
    v.row(k) << std::sin(w * t[k]), std::cos(w * t[k]);
  }
  WriteText(dir.File("s.csv"), DaqExport("time [s];geo1 [mV];geo2 [mV]", t, v));
  IngestOptions o = TimeOptions(dir, "s.csv", "geo1,geo2");
  o.resample = true;
  o.write.chunk_rows = 64;  // grid rows straddle many blocks; the previous row is carried over
  const IngestResult r = Ingest(o);
  ASSERT_TRUE(r.time->resampled);
  const double fs_r = r.fs;
  EXPECT_NEAR(fs_r, fs, 0.01 * fs);  // the median of jittered steps
  const int64_t want_rows = static_cast<int64_t>(std::floor((t[n - 1] - t[0]) * fs_r + 1e-9)) + 1;
  EXPECT_EQ(r.rows, want_rows);
  const Log log = ReadLog(dir.File("out.h5"));
  ASSERT_EQ(log.samples(), want_rows);
  EXPECT_EQ(log.y.data(0, 0), v(0, 0));  // grid time t0 is the first row's own time
  // Linear interpolation between samples h apart is within h^2 / 8 max|x''| = h^2 w^2 / 8 of a
  // sine of unit amplitude (plus the rounding of the times, far below).
  double max_step = 0.0;
  for (int k = 1; k < n; ++k) max_step = std::max(max_step, t[k] - t[k - 1]);
  const double interp_bound = max_step * max_step * w * w / 8.0 + 1e-12;
  double err = 0.0, err_uniform = 0.0;
  for (Eigen::Index k = 0; k < log.samples(); ++k) {
    const double tg = t[0] + static_cast<double>(k) / fs_r;
    err = std::max(err, std::abs(log.y.data(k, 0) - std::sin(w * tg)));
    err = std::max(err, std::abs(log.y.data(k, 1) - std::cos(w * tg)));
    if (k < n) err_uniform = std::max(err_uniform, std::abs(v(k, 0) - std::sin(w * tg)));
  }
  EXPECT_LT(err, interp_bound);
  // Taking the jittered rows as uniform samples is several times worse: resampling matters.
  EXPECT_GT(err_uniform, 3.0 * interp_bound);
  EXPECT_THAT(r.BriefReport(), HasSubstr("resampled from 3001 rows onto a uniform grid"));
}

TEST(Ingest, MedianOfALongRecordComesFromABoundedSample) {
  ScratchDir dir;
  // 100000 steps: 1 ms, with every fourth 1.2 ms (jitter). The median is 1 ms however the
  // steps are sampled, but the sample holds at most 65536 of them.
  const int n = 100001;
  std::vector<double> t(n);
  t[0] = 0.0;
  for (int k = 1; k < n; ++k) t[k] = t[k - 1] + (k % 4 == 0 ? 1.2e-3 : 1e-3);
  WriteText(dir.File("l.csv"), DaqExport("time;y", t, Eigen::MatrixXd::Zero(n, 1)));
  const IngestResult r = Ingest(TimeOptions(dir, "l.csv", "y"));
  EXPECT_LE(r.time->median_sample, 65536);
  EXPECT_GT(r.time->median_sample, 32768);
  // The steps are differences of times up to 100 s: within a few ulp(100 s) = 1.4e-14 s.
  EXPECT_NEAR(r.time->median_step_s, 1e-3, 1e-13);
  EXPECT_NEAR(r.time->jitter_max_rel, 0.2, 1e-9);
}

TEST(Ingest, CommandLineUnitOverridesTheHeaderUnitWithANote) {
  ScratchDir dir;
  WriteText(dir.File("h.csv"), "time [s];geo1 [mV];geo2 (mV)\n0;1;2\n0.5;-1;-2\n1;1;2\n");
  IngestOptions o = TimeOptions(dir, "h.csv", "geo1,geo2");
  o.output_units = {"V", "mV"};
  const IngestResult r = Ingest(o);
  EXPECT_THAT(r.y.units, ElementsAre("V", "mV"));
  EXPECT_THAT(r.notes, ::testing::Contains("geo1: unit 'V' from --output-units overrides the "
                                           "header's 'mV'"));
  for (const auto& n : r.notes) EXPECT_THAT(n, ::testing::Not(HasSubstr("geo2: unit"))) << n;
}

TEST(Ingest, TimeColumnGetsNoDataQualityNotes) {
  ScratchDir dir;
  // geo1 sits on a large offset, and the time column itself is one long ramp (drift).
  Eigen::MatrixXd v = TwoChannels(400, 27);
  v.col(0).array() += 50.0;
  WriteText(dir.File("q.csv"), DaqExport("time [s];geo1 [mV];geo2 [mV]", GridTimes(400, 100.0), v));
  const IngestResult r = Ingest(TimeOptions(dir, "q.csv", "geo1,geo2"));
  ASSERT_FALSE(r.notes.empty());
  EXPECT_THAT(r.notes[0], HasSubstr("geo1: offset"));
  for (const auto& n : r.notes) EXPECT_THAT(n, ::testing::Not(HasSubstr("time"))) << n;
}

TEST(Ingest, DecimalCommaTabExportWithSkippedBanner) {
  ScratchDir dir;
  std::string text = "Recorder XY-8, serial 1234\n# comment\ntime [s]\tgeo 1 [mV]\tpiezo 1 [V]\n";
  for (int k = 0; k < 200; ++k) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.3f\t%.4f\t%.4f\n", k * 0.001, 0.5 * k, -0.25 * k);
    std::string row = buf;
    std::replace(row.begin(), row.end(), '.', ',');
    text += row;
  }
  WriteText(dir.File("d.txt"), text);
  IngestOptions o = TimeOptions(dir, "d.txt", "geo 1,piezo 1 [V]");
  o.table.skip_rows = 1;
  o.table.decimal_comma = true;
  const IngestResult r = Ingest(o);
  EXPECT_EQ(r.fs, 1000.0);
  EXPECT_EQ(r.format_detail, "tab-separated text, header, 3 columns");
  const Log log = ReadLog(dir.File("out.h5"));
  EXPECT_THAT(log.y.names, ElementsAre("geo 1", "piezo 1"));
  EXPECT_THAT(log.y.units, ElementsAre("mV", "V"));
  EXPECT_EQ(log.y.data(199, 0), 99.5);
  EXPECT_EQ(log.y.data(3, 1), -0.75);
  EXPECT_THAT(log.provenance.options, HasSubstr("skip_rows = 1\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("decimal_comma = true\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("comment = \"#\"\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("time_column = \"time\"\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("resample = false\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("max_gap = 1.5\n"));
  EXPECT_THAT(log.provenance.options, HasSubstr("time_fs_hz = "));
}

TEST(ParseColumnList, BareNameAndFullHeaderTextSelectTheSameColumn) {
  const std::vector<std::string> names = {"time [s]", "geo1 [mV]", "geo2 (mV)", "geo2 [V]"};
  EXPECT_THAT(ParseColumnList("geo1", names, 4, "--outputs", "f.csv"), ElementsAre(1));
  EXPECT_THAT(ParseColumnList("geo1 [mV],time [s]", names, 4, "--outputs", "f.csv"),
              ElementsAre(1, 0));
  EXPECT_THAT(ParseColumnList("geo2 [V]", names, 4, "--outputs", "f.csv"), ElementsAre(3));
  ErrorKind kind{};
  EXPECT_THAT(
      testing::ErrorOf([&] { ParseColumnList("geo2", names, 4, "--outputs", "f.csv"); }, &kind),
      HasSubstr("f.csv: --outputs: 'geo2' names column 3 ('geo2 (mV)') and column 4 "
                "('geo2 [V]'); give the full header text"));
  EXPECT_EQ(kind, ErrorKind::kUsage);
}

}  // namespace
}  // namespace vibiso
