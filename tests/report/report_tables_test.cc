#include "vibiso/report/report_tables.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "report_test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::Count;

// CSV numbers carry CsvDigits() = 6 significant digits: reading one back gives the value
// rounded to 6 digits, exactly what printf("%.6g") of the value parses to.
double Rounded6(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return std::stod(buf);
}

Table Sample() {
  Table t;
  t.name = "runs";
  t.caption = "test";
  t.columns = {{"run", "", 0}, {"attenuation", "dB", 3}, {"note", "", 0}};
  t.rows.push_back(
      {TableCell::Text("a,b"), TableCell::Number(12.345678), TableCell::Text("say \"hi\"")});
  t.rows.push_back({TableCell::Text(" lead"), TableCell::Missing(), TableCell::Text("two\nlines")});
  t.rows.push_back({TableCell::Text("strut_1"), TableCell::Number(-1.5e-7), TableCell::Text("")});
  return t;
}

TEST(Csv, RoundTripsTextAndNumbers) {
  const Table t = Sample();
  const auto rows = ParseCsv(ToCsv(t));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"run", "attenuation [dB]", "note"}));
  EXPECT_EQ(rows[1][0], "a,b");
  EXPECT_EQ(rows[1][2], "say \"hi\"");
  EXPECT_EQ(rows[2][0], " lead");
  EXPECT_EQ(rows[2][1], "");  // missing number
  EXPECT_EQ(rows[2][2], "two\nlines");
  EXPECT_EQ(std::stod(rows[1][1]), Rounded6(12.345678));
  EXPECT_EQ(std::stod(rows[3][1]), Rounded6(-1.5e-7));
}

TEST(Csv, NumbersReadBackToSixDigits) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mant(-10.0, 10.0);
  std::uniform_int_distribution<int> expo(-12, 12);
  for (int i = 0; i < 1000; ++i) {
    const double v = mant(rng) * std::pow(10.0, expo(rng));
    EXPECT_EQ(std::stod(CsvNumber(v)), Rounded6(v)) << v;
  }
  EXPECT_EQ(CsvNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(CsvNumber(std::nan("")), "");
}

TEST(Csv, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("q\"q"), "\"q\"\"q\"");
  EXPECT_EQ(CsvField("x "), "\"x \"");
}

TEST(Csv, ParserRejectsUnterminatedQuote) {
  EXPECT_THROW(ParseCsv("a,\"b\n"), Error);
  EXPECT_THROW(ParseCsv("a,b\"c\n"), Error);
}

TEST(Csv, ParserAcceptsCrLf) {
  const auto rows = ParseCsv("a,b\r\n1,2\r\n");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], (std::vector<std::string>{"1", "2"}));
}

TEST(TexEscape, EscapesEverySpecialCharacter) {
  EXPECT_EQ(TexEscape("a_b & 50% $x$ #1 {y} ~ ^ \\"),
            "a\\_b \\& 50\\% \\$x\\$ \\#1 \\{y\\} \\textasciitilde{} \\textasciicircum{} "
            "\\textbackslash{}");
  EXPECT_EQ(TexEscape("m/s^2"), "m/s\\textasciicircum{}2");
}

TEST(TexNumber, WritesPlainNumbers) {
  EXPECT_EQ(TexNumber(12.3456, 3), "12.3");
  EXPECT_EQ(TexNumber(-2.5, 3), "$-$2.5");
  EXPECT_EQ(TexNumber(1.5e-7, 2), "$1.5\\times10^{-7}$");
  EXPECT_EQ(TexNumber(std::nan(""), 3), "--");
  EXPECT_EQ(TexNumber(std::numeric_limits<double>::infinity(), 3), "$\\infty$");
}

TEST(Booktabs, HasRulesAndOneLinePerRow) {
  const std::string tex = ToBooktabs(Sample());
  EXPECT_NE(tex.find("\\begin{tabular}{@{}l r l@{}}"), std::string::npos) << tex;
  // Headers wrapped, units on the last header line beside the shorter headers.
  EXPECT_NE(tex.find("\\toprule\n & attenuation &  \\\\\nrun & [dB] & note \\\\\n\\midrule\n"),
            std::string::npos)
      << tex;
  // The column spans 12 to 1.5e-7: scientific for all, with one mantissa width.
  EXPECT_NE(tex.find("strut\\_1 & $-$$1.50\\times10^{-7}$"), std::string::npos) << tex;
  EXPECT_NE(tex.find("$1.23\\times10^{1}$"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\bottomrule\n\\end{tabular}\n"), std::string::npos);
  int rows = 0;
  for (std::size_t p = tex.find(" \\\\\n"); p != std::string::npos; p = tex.find(" \\\\\n", p + 1))
    ++rows;
  EXPECT_EQ(rows, 5);  // 2 header lines + 3 rows (the line break inside a cell became a space)
}

Table Attenuations(int runs, int tones) {
  Table t;
  t.name = "attenuation";
  t.caption = "test";
  t.columns = {{"run", "", 0}, {"file", "", 0}, {"status", "", 0}, {"attenuation", "dB", 3}};
  t.columns[1].csv_only = true;
  t.columns[2].tex = false;
  for (int k = 0; k < tones; ++k)
    t.columns.push_back({"tone " + std::to_string(100 + k) + " Hz reduction", "dB", 3});
  t.columns.push_back({"largest actuator RMS", "V", 3});
  t.columns.push_back({"saturated fraction", "1", 3});
  for (int r = 0; r < runs; ++r) {
    std::vector<TableCell> row = {TableCell::Text("replay-run" + std::to_string(r)),
                                  TableCell::Text("/tmp/some/where/replay.h5"),
                                  TableCell::Text("ok"), TableCell::Number(48.3241 - 20.0 * r)};
    for (int k = 0; k < tones; ++k) row.push_back(TableCell::Number(70.5 + k + 0.01 * r));
    row.push_back(TableCell::Number(0.264917 + 0.1 * r));
    row.push_back(TableCell::Number(0.0));
    t.rows.push_back(std::move(row));
  }
  return t;
}

TEST(Booktabs, PrintsEachNumericColumnWithOneNumberOfDecimals) {
  const Table t = Attenuations(3, 1);
  // 48.3, 28.3, 8.32 at 3 digits: one decimal for all, so the points line up.
  EXPECT_EQ(TexColumnCells(t, 3), (std::vector<std::string>{"48.3", "28.3", "8.3"}));
  EXPECT_EQ(TexColumnCells(t, 5), (std::vector<std::string>{"0.265", "0.365", "0.465"}));
  EXPECT_EQ(TexColumnCells(t, 6), (std::vector<std::string>{"0", "0", "0"}));
}

TEST(Booktabs, LeavesOutCsvOnlyAndNonTexColumnsAndKeepsThemInCsv) {
  const Table t = Attenuations(2, 1);
  const std::string tex = ToBooktabs(t), csv = ToCsv(t);
  EXPECT_EQ(tex.find("/tmp/some"), std::string::npos) << tex;
  EXPECT_EQ(tex.find("status"), std::string::npos) << tex;
  EXPECT_NE(csv.find("/tmp/some/where/replay.h5"), std::string::npos);
  EXPECT_NE(csv.find(",status,"), std::string::npos);
  EXPECT_EQ(ShownColumns(t).size(), t.columns.size() - 1);
  EXPECT_EQ(TexColumns(t).size(), t.columns.size() - 2);
}

// What the demo-sized comparison with several tones has: more columns than a paper column
// takes at \small. The TeX is split into parts that each fit, each repeating the run column.
TEST(Booktabs, SplitsAWideTableIntoPartsThatFitAPaperColumn) {
  Table t = Attenuations(3, 4);  // 7 columns beside the run: 3 + 2 + 2, not 3 + 3 + 1
  t.notes = {"Status: every run ok."};
  ASSERT_GT(TexWidthPt(t, TexColumns(t)), TexColumnWidthPt()) << "the sample must be too wide";
  const std::string tex = ToBooktabs(t);
  EXPECT_GE(Count(tex, "\\begin{tabular}"), 2) << tex;
  EXPECT_EQ(Count(tex, "\\begin{tabular}"), Count(tex, "\\end{tabular}"));
  // Every run name once per part, every other TeX column's header exactly once.
  EXPECT_EQ(Count(tex, "replay-run0"), Count(tex, "\\begin{tabular}"));
  for (int k = 0; k < 4; ++k) EXPECT_EQ(Count(tex, "tone " + std::to_string(100 + k)), 1) << tex;
  EXPECT_EQ(Count(tex, "saturated"), 1);
  EXPECT_NE(tex.find("{\\footnotesize Status: every run ok.\\par}"), std::string::npos) << tex;
  // The columns shared out evenly: no part holds more than one column more than another.
  std::vector<int> sizes;
  for (std::size_t at = tex.find("\\begin{tabular}{"); at != std::string::npos;
       at = tex.find("\\begin{tabular}{", at + 1)) {
    const std::string spec = tex.substr(at, tex.find("}\n", at) - at);
    sizes.push_back(Count(spec, " r") + Count(spec, "{r"));
  }
  ASSERT_FALSE(sizes.empty());
  EXPECT_LE(
      *std::max_element(sizes.begin(), sizes.end()) - *std::min_element(sizes.begin(), sizes.end()),
      1)
      << tex;
}

TEST(Booktabs, EstimatesEveryPartWithinThePaperColumn) {
  const Table t = Attenuations(3, 7);
  const std::vector<std::size_t> all = TexColumns(t);
  // Each part's column count from its tabular spec: the run plus the next columns in order.
  const std::string tex = ToBooktabs(t);
  std::size_t at = 0, parts = 0, next = 1;
  while ((at = tex.find("\\begin{tabular}{", at)) != std::string::npos) {
    const std::size_t end = tex.find("}\n", at);
    const std::string spec = tex.substr(at + 16, end - at - 16);
    const std::size_t columns = static_cast<std::size_t>(Count(spec, "l") + Count(spec, "r"));
    ASSERT_GE(columns, 2u);
    std::vector<std::size_t> part(all.begin(), all.begin() + 1);
    // The split takes the columns in order.
    for (std::size_t k = 1; k < columns; ++k) part.push_back(all[next++]);
    EXPECT_LE(TexWidthPt(t, part), TexColumnWidthPt()) << "part " << parts << "\n" << tex;
    ++parts;
    at = end;
  }
  EXPECT_GE(parts, 2u);
}

TEST(TableCheck, RejectsRaggedRow) {
  Table t = Sample();
  t.rows[1].pop_back();
  EXPECT_THROW(ToCsv(t), Error);
}

}  // namespace
}  // namespace vibiso
