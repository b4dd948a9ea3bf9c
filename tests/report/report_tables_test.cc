#include "vibiso/report/report_tables.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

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
  EXPECT_NE(tex.find("\\begin{tabular}{l r l}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\toprule\nrun & attenuation [dB] & note \\\\\n\\midrule\n"),
            std::string::npos)
      << tex;
  EXPECT_NE(tex.find("strut\\_1 & $-$$1.5\\times10^{-7}$"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\bottomrule\n\\end{tabular}\n"), std::string::npos);
  int rows = 0;
  for (std::size_t p = tex.find(" \\\\\n"); p != std::string::npos; p = tex.find(" \\\\\n", p + 1))
    ++rows;
  EXPECT_EQ(rows, 4);  // header + 3 rows (the line break inside a cell became a space)
}

TEST(TableCheck, RejectsRaggedRow) {
  Table t = Sample();
  t.rows[1].pop_back();
  EXPECT_THROW(ToCsv(t), Error);
}

}  // namespace
}  // namespace vibiso
