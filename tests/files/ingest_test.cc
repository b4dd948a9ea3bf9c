#include "vibiso/files/ingest/ingest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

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

}  // namespace
}  // namespace vibiso
