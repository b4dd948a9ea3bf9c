#include "vibiso/files/ingest/table_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <random>
#include <string>

#include "ingest_reference.h"
#include "ingest_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::BitEqual;
using testing::ErrorOf;
using ::testing::HasSubstr;
using testing::ScratchDir;
using testing::WriteText;
namespace ref = testing::ingest_reference;

// Every parsed value must be the correctly rounded double of its text, bit for bit.
constexpr double kParseExactTol = 0.0;
// Column sums of the data files, summed here in a different order than math.fsum: the
// difference is this test's own rounding, at most ~N * eps relative (N <= 2048).
constexpr double kTableSumRelTol = 1e-12;

// Writes `text` to `name` in `dir` and returns the message of the error ReadTable throws on it
// (its kind in *kind), or "(no error)".
std::string TableErrorOf(const ScratchDir& dir, const std::string& name, const std::string& text,
                         const TableReadOptions& options = {}, ErrorKind* kind = nullptr) {
  WriteText(dir.File(name), text);
  return ErrorOf([&] { ReadTable(dir.File(name), options); }, kind);
}

Eigen::MatrixXd ReferenceColumn() {
  Eigen::MatrixXd m(std::size(ref::kNumberForms), 1);
  for (size_t i = 0; i < std::size(ref::kNumberForms); ++i) m(i, 0) = ref::kNumberForms[i].value;
  return m;
}

TEST(TableReader, ParsesEveryNumberFormExactlyAsPythonFloat) {
  ScratchDir dir;
  std::string text = "value\n";
  for (const auto& f : ref::kNumberForms) text += std::string(f.text) + "\n";
  WriteText(dir.File("forms.csv"), text);
  EXPECT_TRUE(BitEqual(ReadTable(dir.File("forms.csv")), ReferenceColumn()));
  EXPECT_EQ(kParseExactTol, 0.0);
}

TEST(TableReader, AgreesWithStrtodOnRandomTextsOfEveryPrecision) {
  // 60000 values, 1..17 significant digits, fixed and exponent forms, magnitudes 1e-30..1e30:
  // both sides of the fast decimal path and the from_chars fallback.
  ScratchDir dir;
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> mant(-10.0, 10.0);
  std::uniform_int_distribution<int> ex(-30, 30), prec(1, 17), style(0, 2);
  std::string text;
  char buf[64];
  for (int i = 0; i < 20000; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double v = mant(rng) * std::pow(10.0, ex(rng));
      const int p = prec(rng);
      const int s = style(rng);
      std::snprintf(buf, sizeof(buf), s == 0 ? "%.*g" : s == 1 ? "%.*e" : "%.*f", p, v);
      text += buf;
      text += c < 2 ? ',' : '\n';
    }
  }
  WriteText(dir.File("r.csv"), text);
  EXPECT_TRUE(BitEqual(ReadTable(dir.File("r.csv")), testing::StrtodTable(dir.File("r.csv"), 0)));
}

TEST(TableReader, NumberFormsSurviveCrlfQuotesBlanksAndTrailingDelimiters) {
  ScratchDir dir;
  std::string text = "\"a\" ; \"b\";\r\n";
  for (const auto& f : ref::kNumberForms) {
    text += "  " + std::string(f.text) + " ;\t\"" + f.text + "\" ;\r\n";
  }
  text += "\r\n   \r\n\n";
  WriteText(dir.File("forms.csv"), text);
  std::vector<std::string> names;
  const Eigen::MatrixXd m = ReadTable(dir.File("forms.csv"), {}, &names);
  ASSERT_EQ(m.cols(), 2);
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(BitEqual(m.col(0), ReferenceColumn()));
  EXPECT_TRUE(BitEqual(m.col(1), ReferenceColumn()));
}

TEST(TableReader, AutoDetectsCommaSemicolonAndWhitespace) {
  ScratchDir dir;
  WriteText(dir.File("c.csv"), "1,2,3\n4,5,6\n");
  WriteText(dir.File("s.csv"), "1;2;3\n4;5;6\n");
  WriteText(dir.File("w.dat"), "   1\t 2   3\t\n 4 5 6\n");
  const Eigen::MatrixXd want = (Eigen::MatrixXd(2, 3) << 1, 2, 3, 4, 5, 6).finished();
  for (const char* f : {"c.csv", "s.csv", "w.dat"}) {
    TableReader r(dir.File(f));
    EXPECT_EQ(r.columns(), 3) << f;
    EXPECT_FALSE(r.has_header()) << f;
    EXPECT_TRUE(BitEqual(ReadTable(dir.File(f)), want)) << f;
  }
  EXPECT_EQ(TableReader(dir.File("c.csv")).delimiter(), Delimiter::kComma);
  EXPECT_EQ(TableReader(dir.File("s.csv")).delimiter(), Delimiter::kSemicolon);
  EXPECT_EQ(TableReader(dir.File("w.dat")).delimiter(), Delimiter::kWhitespace);
}

TEST(TableReader, ForcedTabDelimiterKeepsSpacesInHeaderNames) {
  ScratchDir dir;
  WriteText(dir.File("t.tsv"), "drive end accel\tfan end accel\n1\t2\n");
  TableReadOptions o;
  o.delimiter = Delimiter::kTab;
  TableReader r(dir.File("t.tsv"), o);
  EXPECT_EQ(r.column_names(), (std::vector<std::string>{"drive end accel", "fan end accel"}));
}

TEST(TableReader, FirstRowIsHeaderOnlyWhenNotNumeric) {
  ScratchDir dir;
  WriteText(dir.File("h.csv"), "time,y1\n1,2\n");
  WriteText(dir.File("n.csv"), "1,2\n3,4\n");
  EXPECT_TRUE(TableReader(dir.File("h.csv")).has_header());
  EXPECT_FALSE(TableReader(dir.File("n.csv")).has_header());
  EXPECT_EQ(ReadTable(dir.File("n.csv")).rows(), 2);
}

TEST(TableReader, HeaderYesTakesANumericFirstRowAsNames) {
  ScratchDir dir;
  WriteText(dir.File("n.csv"), "1,2\n3,4\n");
  TableReadOptions o;
  o.header = HeaderMode::kYes;
  std::vector<std::string> names;
  const Eigen::MatrixXd m = ReadTable(dir.File("n.csv"), o, &names);
  EXPECT_EQ(names, (std::vector<std::string>{"1", "2"}));
  EXPECT_EQ(m.rows(), 1);
}

TEST(TableReader, HeaderNoMakesATextFirstRowAnError) {
  ScratchDir dir;
  TableReadOptions o;
  o.header = HeaderMode::kNo;
  EXPECT_THAT(TableErrorOf(dir, "h.csv", "time,y1\n1,2\n", o),
              HasSubstr("h.csv: line 1, column 1: not a number: 'time'"));
}

TEST(TableReader, IgnoresByteOrderMarkAndLastLineWithoutNewline) {
  ScratchDir dir;
  WriteText(dir.File("b.csv"), "\xEF\xBB\xBFu,y\n1,2\n3,4");
  std::vector<std::string> names;
  const Eigen::MatrixXd m = ReadTable(dir.File("b.csv"), {}, &names);
  EXPECT_EQ(names[0], "u");
  EXPECT_TRUE(BitEqual(m, (Eigen::MatrixXd(2, 2) << 1, 2, 3, 4).finished()));
}

TEST(TableReader, SmallBufferGivesTheSameRowsAsTheDefault) {
  // Rows straddle buffer refills many times over; one line (the header) is longer than the
  // 64-byte buffer, which must grow rather than fail.
  ScratchDir dir;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-1e3, 1e3);
  std::string text = "a_rather_long_header_name_for_column_one,and_another_long_one_for_two\n";
  char buf[64];
  for (int i = 0; i < 3000; ++i) {
    std::snprintf(buf, sizeof(buf), "%.17g,%.9g\n", d(rng), d(rng));
    text += buf;
  }
  WriteText(dir.File("r.csv"), text);
  TableReadOptions small;
  small.buffer_bytes = 64;
  const Eigen::MatrixXd a = ReadTable(dir.File("r.csv"));
  const Eigen::MatrixXd b = ReadTable(dir.File("r.csv"), small);
  EXPECT_EQ(a.rows(), 3000);
  EXPECT_TRUE(BitEqual(a, b));
  EXPECT_TRUE(BitEqual(a, testing::StrtodTable(dir.File("r.csv"), 1)));
}

TEST(TableReader, BlockReadsFillRowsInOrderAndSkipUnselectedColumns) {
  ScratchDir dir;
  std::string text = "stamp,a,b\n";
  for (int i = 0; i < 10; ++i) {
    text += "2024-06-11T10:00:0" + std::to_string(i) + "," + std::to_string(i) + "," +
            std::to_string(10 * i) + "\n";
  }
  WriteText(dir.File("t.csv"), text);
  TableReader r(dir.File("t.csv"));
  Eigen::MatrixXd block(4, 2);
  const std::vector<int> dest = {-1, 1, 0};  // time stamp skipped, a -> col 1, b -> col 0
  std::vector<double> a, b;
  while (Eigen::Index n = r.ReadBlock(block, dest)) {
    for (Eigen::Index k = 0; k < n; ++k) {
      b.push_back(block(k, 0));
      a.push_back(block(k, 1));
    }
  }
  ASSERT_EQ(a.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(a[i], i);
    EXPECT_EQ(b[i], 10 * i);
  }
  EXPECT_EQ(r.rows_read(), 10);
  EXPECT_EQ(r.bytes_consumed(), r.file_size());
}

TEST(TableReader, ReadsDaisyDryerWithColumnSumsOfTheReference) {
  const Eigen::MatrixXd m = ReadTable(testing::DataFile("daisy_dryer.dat"));
  ASSERT_EQ(m.rows(), ref::kDryer.rows);
  ASSERT_EQ(m.cols(), ref::kDryer.columns);
  for (int c = 0; c < m.cols(); ++c) {
    EXPECT_NEAR(m.col(c).sum(), ref::kDryer.column_sum[c],
                kTableSumRelTol * std::abs(ref::kDryer.column_sum[c]));
  }
  EXPECT_TRUE(BitEqual(m, testing::StrtodTable(testing::DataFile("daisy_dryer.dat"), 0)));
}

TEST(TableReader, MatchesStrtodOnSharedDaisyMechanicalFiles) {
  for (const char* f : {"external/daisy-mechanical-siso/robot_arm.dat",
                        "external/daisy-mechanical-siso/flutter.dat"}) {
    const std::string p = testing::SharedFile(f);
    if (!testing::Exists(p)) GTEST_SKIP() << p << " not present";
    const Eigen::MatrixXd m = ReadTable(p);
    EXPECT_EQ(m.rows(), 1024) << f;
    EXPECT_TRUE(BitEqual(m, testing::StrtodTable(p, 0))) << f;
  }
}

TEST(TableReader, LineBeyondTheLengthLimitIsRejectedNotBuffered) {
  ScratchDir dir;
  TableReadOptions o;
  o.buffer_bytes = 256;
  o.max_line_bytes = 1024;
  EXPECT_THAT(TableErrorOf(dir, "b.csv", "1,2\n" + std::string(5000, '7'), o),
              HasSubstr("b.csv: line 2 is longer than 1024 bytes; is this a text file?"));
}

// ---- rejections: one line naming file, line, column and the offending text -----------------

// A text ReadTable rejects, with the message it must contain.
struct TableRejection {
  const char* behaviour;  // the test's name
  const char* file;
  const char* text;
  const char* message;
  HeaderMode header = HeaderMode::kAuto;
};

const TableRejection kTableRejections[] = {
    {"ShortRowNamesLineAndFieldCounts", "r.csv", "a,b,c\n1,2,3\n4,5\n",
     "r.csv: line 3 has 2 fields, expected 3 (as in the header)"},
    {"LongRowNamesLineAndFieldCounts", "r.dat", "1 2\n3 4\n5 6 7\n",
     "r.dat: line 3 has 3 fields, expected 2 (as in the first row)"},
    {"NanIsRejectedWithLineAndColumn", "n.csv", "1,2\n3,NaN\n",
     "n.csv: line 2, column 2: NaN is not allowed: 'NaN'"},
    {"InfIsRejectedWithLineAndColumn", "i.csv", "1,2\n-inf,4\n",
     "i.csv: line 2, column 1: Inf is not allowed: '-inf'"},
    {"EmptyFieldIsRejected", "e.csv", "1,2,3\n4,,6\n",
     "line 2, column 2: empty field, expected a number"},
    {"DecimalCommaGetsAHint", "d.csv", "u;y\n1,5;2,25\n",
     "column 1 ('u'): not a number: '1,5' (a decimal comma? pass --decimal-comma)"},
    {"OverflowIsRejected", "o.csv", "1e308\n1e309\n", "line 2, column 1: out of the double range"},
    {"DoubleSignIsNotANumber", "s.csv", "+-1\n", "not a number: '+-1'", HeaderMode::kNo},
    {"HexIsNotANumber", "h.csv", "1\n0x10\n", "not a number: '0x10'"},
};

// Shown by gtest for GetParam(), in place of the struct's bytes.
void PrintTo(const TableRejection& c, std::ostream* os) { *os << c.file; }

class TableReaderRejects : public ::testing::TestWithParam<TableRejection> {};

TEST_P(TableReaderRejects, WithALineNamingWhereAndWhat) {
  const TableRejection& c = GetParam();
  ScratchDir dir;
  TableReadOptions options;
  options.header = c.header;
  EXPECT_THAT(TableErrorOf(dir, c.file, c.text, options), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(TableReader, TableReaderRejects, ::testing::ValuesIn(kTableRejections),
                         [](const ::testing::TestParamInfo<TableRejection>& info) {
                           return info.param.behaviour;
                         });

TEST(TableReader, NonNumericFieldNamesLineColumnAndText) {
  ScratchDir dir;
  ErrorKind kind{};
  EXPECT_EQ(TableErrorOf(dir, "r.csv", "u,y\n1,2\n3,4.5x\n", {}, &kind),
            dir.File("r.csv") + ": line 3, column 2 ('y'): not a number: '4.5x'");
  EXPECT_EQ(kind, ErrorKind::kInput);
}

TEST(TableReader, UnderflowRoundsLikePython) {
  ScratchDir dir;
  WriteText(dir.File("u.csv"), "1e-400\n-3e-324\n");
  const Eigen::MatrixXd m = ReadTable(dir.File("u.csv"));
  EXPECT_EQ(m(0, 0), 0.0);
  EXPECT_EQ(m(1, 0), -0x0.0000000000001p-1022);  // nearest subnormal, as float('-3e-324')
}

TEST(TableReader, MissingEmptyBlankAndDirectoryInputsAreNamed) {
  ScratchDir dir;
  WriteText(dir.File("empty.csv"), "");
  WriteText(dir.File("blank.csv"), "\n  \r\n");
  EXPECT_THAT(ErrorOf([&] { TableReader r(dir.File("none.csv")); }),
              HasSubstr("none.csv: cannot open: No such file or directory"));
  EXPECT_THAT(ErrorOf([&] { TableReader r(dir.File("empty.csv")); }),
              HasSubstr("empty.csv: empty file"));
  EXPECT_THAT(ErrorOf([&] { TableReader r(dir.File("blank.csv")); }),
              HasSubstr("blank.csv: no data (only blank lines)"));
  EXPECT_THAT(ErrorOf([&] { TableReader r(dir.path().string()); }), HasSubstr("is a directory"));
}

TEST(TableReader, DelimiterAndHeaderOptionsParseFromText) {
  EXPECT_EQ(DelimiterFromString("comma"), Delimiter::kComma);
  EXPECT_EQ(DelimiterFromString(";"), Delimiter::kSemicolon);
  EXPECT_EQ(DelimiterFromString("TAB"), Delimiter::kTab);
  EXPECT_EQ(DelimiterFromString("whitespace"), Delimiter::kWhitespace);
  EXPECT_EQ(HeaderModeFromString("yes"), HeaderMode::kYes);
  EXPECT_EQ(HeaderModeFromString("no"), HeaderMode::kNo);
  ErrorKind kind{};
  EXPECT_THAT(ErrorOf([] { DelimiterFromString("pipe"); }, &kind), HasSubstr("--delimiter"));
  EXPECT_EQ(kind, ErrorKind::kUsage);
  EXPECT_THAT(ErrorOf([] { HeaderModeFromString("maybe"); }), HasSubstr("--header"));
}

// ---- DAQ exports: preambles, comments, decimal commas, units in headers --------------------

TEST(TableReader, CommentPreambleAndCommentRowsAreSkippedWithRealLineNumbers) {
  ScratchDir dir;
  const std::string text =
      "# exported by DAQ-Studio 4.2\n"
      "  # channels: 2\n"
      "\n"
      "time;geo1\n"
      "0;1\n"
      "# marker: shaker on\n"
      "0.5;2\n"
      "1;abc\n";
  WriteText(dir.File("c.csv"), text);
  TableReader r(dir.File("c.csv"));
  EXPECT_TRUE(r.has_header());
  EXPECT_EQ(r.column_names(), (std::vector<std::string>{"time", "geo1"}));
  EXPECT_EQ(r.delimiter(), Delimiter::kSemicolon);
  // Line 8 of the file, counting the preamble, the blank line and the comment between rows.
  EXPECT_THAT(TableErrorOf(dir, "c.csv", text),
              HasSubstr("c.csv: line 8, column 2 ('geo1'): not a number: 'abc'"));
  WriteText(dir.File("ok.csv"), text.substr(0, text.rfind("1;abc")));
  EXPECT_TRUE(
      BitEqual(ReadTable(dir.File("ok.csv")), (Eigen::MatrixXd(2, 2) << 0, 1, 0.5, 2).finished()));
}

TEST(TableReader, CommentNoneReadsHashLinesAsText) {
  ScratchDir dir;
  TableReadOptions o;
  o.comment = '\0';
  WriteText(dir.File("h.csv"), "#u,y\n1,2\n");
  TableReader r(dir.File("h.csv"), o);
  EXPECT_EQ(r.column_names(), (std::vector<std::string>{"#u", "y"}));
  o.comment = '%';
  EXPECT_THAT(TableErrorOf(dir, "p.csv", "% matlab\nu,y\n1,2\n#3,4\n", o),
              HasSubstr("p.csv: line 4, column 1 ('u'): not a number: '#3'"));
  o.comment = ';';
  ErrorKind kind{};
  EXPECT_THAT(TableErrorOf(dir, "d.csv", "u;y\n;2\n", o, &kind),
              HasSubstr("--comment: ';' is also the delimiter of"));
  EXPECT_EQ(kind, ErrorKind::kUsage);
}

TEST(TableReader, SkipRowsSkipsLinesBeforeAnythingElse) {
  ScratchDir dir;
  // An instrument banner without comment marks, with a ';' that would fool the sniffer.
  const std::string text = "Recorder XY-8; serial 1234\nDate 2026-12-24\nu,y\n1,2\n3,x\n";
  TableReadOptions o;
  o.skip_rows = 2;
  WriteText(dir.File("s.csv"), text);
  TableReader r(dir.File("s.csv"), o);
  EXPECT_EQ(r.delimiter(), Delimiter::kComma);
  EXPECT_EQ(r.column_names(), (std::vector<std::string>{"u", "y"}));
  EXPECT_THAT(TableErrorOf(dir, "s.csv", text, o), HasSubstr("s.csv: line 5, column 2 ('y')"));
  o.skip_rows = 10;
  ErrorKind kind{};
  EXPECT_THAT(TableErrorOf(dir, "s.csv", text, o, &kind),
              HasSubstr("s.csv: no header or data rows after 5 skipped (--skip-rows)"));
  EXPECT_EQ(kind, ErrorKind::kInput);
}

TEST(TableReader, DecimalCommaParsesTheSameDoublesAsTheDottedText) {
  ScratchDir dir;
  TableReadOptions o;
  o.decimal_comma = true;
  WriteText(dir.File("d.csv"), "0,125;1,5e-3\n-2,5;\"3,25\"\n,5;7\n");
  TableReader r(dir.File("d.csv"), o);
  EXPECT_EQ(r.delimiter(), Delimiter::kSemicolon);
  EXPECT_FALSE(r.has_header());
  const Eigen::MatrixXd want =
      (Eigen::MatrixXd(3, 2) << 0.125, 1.5e-3, -2.5, 3.25, 0.5, 7.0).finished();
  EXPECT_TRUE(BitEqual(ReadTable(dir.File("d.csv"), o), want));
  // Tab-separated and whitespace layouts take decimal commas too.
  WriteText(dir.File("t.tsv"), "time [s]\tgeo 1 [mV]\n0,001\t-1,25\n");
  std::vector<std::string> names;
  EXPECT_TRUE(BitEqual(ReadTable(dir.File("t.tsv"), o, &names),
                       (Eigen::MatrixXd(1, 2) << 0.001, -1.25).finished()));
  EXPECT_EQ(names, (std::vector<std::string>{"time [s]", "geo 1 [mV]"}));
  // A '.' is refused (a thousands separator in such files), and so is a long garbage field.
  EXPECT_THAT(TableErrorOf(dir, "p.csv", "u;y\n1,5;1.234,5\n", o),
              HasSubstr("line 2, column 2 ('y'): not a number: '1.234,5' (--decimal-comma "
                        "expects ',' as the decimal mark)"));
  EXPECT_THAT(TableErrorOf(dir, "g.csv", "u;y\n1;" + std::string(200, ',') + "\n", o),
              HasSubstr("line 2, column 2 ('y'): not a number"));
}

TEST(TableReader, DecimalCommaWithACommaDelimiterIsAUsageError) {
  ScratchDir dir;
  TableReadOptions o;
  o.decimal_comma = true;
  o.delimiter = Delimiter::kComma;
  ErrorKind kind{};
  EXPECT_THAT(TableErrorOf(dir, "d.csv", "1;2\n", o, &kind),
              HasSubstr("--decimal-comma: needs a delimiter other than comma"));
  EXPECT_EQ(kind, ErrorKind::kUsage);
}

TEST(TableReader, SnifferSplitsAHeaderWithSpacedNamesOnTabs) {
  ScratchDir dir;
  WriteText(dir.File("t.tsv"), "time [s]\tdrive end accel [g]\tfan end accel [g]\n0\t1\t2\n");
  TableReader r(dir.File("t.tsv"));
  EXPECT_EQ(r.delimiter(), Delimiter::kTab);
  EXPECT_EQ(r.columns(), 3);
  EXPECT_EQ(r.column_names()[1], "drive end accel [g]");
  // Tabs beat ';' and ',' inside names; a numeric tabbed row (DaISy) splits on blanks.
  WriteText(dir.File("m.tsv"), "a;b\tc,d\n1\t2\n");
  EXPECT_EQ(TableReader(dir.File("m.tsv")).delimiter(), Delimiter::kTab);
  WriteText(dir.File("n.dat"), "   1.5\t  -2\t\n 3 4\n");
  EXPECT_EQ(TableReader(dir.File("n.dat")).delimiter(), Delimiter::kWhitespace);
  WriteText(dir.File("s.csv"), "time [s];geo1 [mV];piezo1 [V]\n0;1;2\n");
  EXPECT_EQ(TableReader(dir.File("s.csv")).delimiter(), Delimiter::kSemicolon);
  // One stray trailing tab does not make a comma file tab-separated.
  WriteText(dir.File("c.csv"), "u,y\t\n1,2\n");
  EXPECT_EQ(TableReader(dir.File("c.csv")).delimiter(), Delimiter::kComma);
}

TEST(TableReader, HeaderUnitsSplitFromNames) {
  auto split = [](const std::string& h) {
    const HeaderField f = SplitHeaderUnit(h);
    return f.name + "|" + f.unit;
  };
  EXPECT_EQ(split("geo1 [mV]"), "geo1|mV");
  EXPECT_EQ(split("geo1 (mV)"), "geo1|mV");
  EXPECT_EQ(split("piezo1[V]"), "piezo1|V");
  EXPECT_EQ(split("drive end accel [m/s^2]"), "drive end accel|m/s^2");
  EXPECT_EQ(split("time [ s ]"), "time|s");
  EXPECT_EQ(split("geo1"), "geo1|");
  EXPECT_EQ(split("[mV]"), "[mV]|");            // no name: the whole text is the name
  EXPECT_EQ(split("geo1 []"), "geo1 []|");      // no unit
  EXPECT_EQ(split("a [b [c]]"), "a [b [c]]|");  // nested: not a unit
  EXPECT_EQ(split("f(x"), "f(x|");
  EXPECT_EQ(split("sin(t)"), "sin(t)|");  // a parenthesised unit follows a blank
  EXPECT_EQ(split(""), "|");
}

TEST(TableReader, CommentOptionParsesFromText) {
  EXPECT_EQ(CommentFromString("#"), '#');
  EXPECT_EQ(CommentFromString(" % "), '%');
  EXPECT_EQ(CommentFromString("none"), '\0');
  EXPECT_EQ(CommentToString('\0'), "none");
  EXPECT_EQ(CommentToString('!'), "!");
  for (const char* bad : {"5", "-", ".", "##", ","}) {
    ErrorKind kind{};
    EXPECT_THAT(ErrorOf([&] { CommentFromString(bad); }, &kind), HasSubstr("--comment")) << bad;
    EXPECT_EQ(kind, ErrorKind::kUsage) << bad;
  }
}

TEST(TableReader, BlockLineNumbersAreTheFilesOwn) {
  ScratchDir dir;
  WriteText(dir.File("l.csv"), "# pre\nu\n1\n\n# c\n2\n3\n");
  TableReader r(dir.File("l.csv"));
  Eigen::MatrixXd block(8, 1);
  int64_t lines[8] = {};
  ASSERT_EQ(r.ReadBlock(block, {0}, lines), 3);
  EXPECT_EQ(lines[0], 3);
  EXPECT_EQ(lines[1], 6);
  EXPECT_EQ(lines[2], 7);
}

}  // namespace
}  // namespace vibiso
