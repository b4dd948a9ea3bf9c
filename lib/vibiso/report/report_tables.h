// Tables of `vibiso report` and their two file forms: CSV (tables/<name>.csv, for scripts and
// spreadsheets) and a LaTeX booktabs tabular (tables/<name>.tex, for papers).
//
// CSV (RFC 4180): one header row whose entries carry the unit in brackets ("attenuation [dB]"),
// then one row per record; fields holding a comma, a double quote, a line break or leading or
// trailing blanks are quoted, quotes doubled. Numbers are printed with CsvDigits() = 6
// significant digits (printf %.6g), so a value v from a replay file reads back as
// float("%.6g" % v); a missing value (JSON null, NaN) is an empty field; infinities are "inf" and
// "-inf".
//
// TeX: \begin{tabular}{l r ...} \toprule header \midrule rows \bottomrule \end{tabular} (the
// booktabs package), preceded by comment lines with the caption. Numbers are plain text with
// the column's significant digits: a minus sign in math mode ($-$), exponents as
// $1.5\times10^{-7}$, missing values as "--", infinities as $\infty$; text is escaped
// (TexEscape) so channel names such as strut_1 and units such as m/s^2 compile.
#pragma once

#include <string>
#include <vector>

namespace vibiso {

struct TableColumn {
  std::string header;  // e.g. "attenuation"
  std::string unit;    // e.g. "dB"; "" for text and counts (no brackets)
  int digits = 4;      // significant digits in TeX, HTML and Markdown (CSV: CsvDigits())
};

struct TableCell {
  bool is_number = false;
  double number = 0.0;  // NaN = missing
  std::string text;
  static TableCell Number(double v);
  static TableCell Text(std::string t);
  static TableCell Missing();  // a number that is not there (NaN)
};

struct Table {
  std::string name;     // file stem, [a-z0-9_-]+, unique within a report
  std::string caption;  // for people
  std::vector<TableColumn> columns;
  std::vector<std::vector<TableCell>> rows;  // each rows[i].size() == columns.size()

  // Throws UsageError naming the table: bad name, no columns, a row of the wrong width.
  void Check() const;
};

// Significant digits of numbers in CSV files.
constexpr int CsvDigits() { return 6; }

// "attenuation [dB]", or just the header when the unit is empty.
std::string ColumnTitle(const TableColumn& column);

// A number for CSV: %.6g, "" for NaN, "inf" / "-inf".
std::string CsvNumber(double v);
// A number for people (HTML, Markdown): %.<digits>g, "–" for NaN, "inf" / "-inf".
std::string HumanNumber(double v, int digits);
// One CSV field, quoted when needed (see above).
std::string CsvField(const std::string& text);
// Text with the LaTeX specials escaped: \ & % $ # _ { } ~ ^ (and < > | as text symbols).
std::string TexEscape(const std::string& text);
// A number for TeX (see above).
std::string TexNumber(double v, int digits);

std::string ToCsv(const Table& table);
std::string ToBooktabs(const Table& table);

// Parses CSV text (RFC 4180: quoted fields, doubled quotes, CRLF or LF line ends) into rows of
// fields; the inverse of ToCsv for tests and tools. Throws InputError for an unterminated quote
// or a quote inside an unquoted field.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text);

}  // namespace vibiso
