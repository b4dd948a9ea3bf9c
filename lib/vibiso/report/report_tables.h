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
// TeX: \begin{tabular}{@{}l r ...@{}} \toprule header \midrule rows \bottomrule \end{tabular}
// (the booktabs package), preceded by comment lines with the caption, made to fit one paper
// column (TexColumnWidthPt(), 8.9 cm, set in \small):
// - compact: headers wrapped onto lines of about TexHeaderLineChars() characters, the unit on
//   the last line; no outer column padding; columns marked csv_only or tex = false left out
//   (file paths, statuses: Table::notes say what they held, under the table);
// - numbers aligned: every number of a column is printed in one format, fixed-point with the
//   decimals that give the column's largest value its significant digits, or, when the column
//   spans more than TexFixedSpan() decades or holds values below 1e-3 or from 1e6 up,
//   scientific with one mantissa width ($1.50\times10^{-7}$); right-aligned in r columns, so
//   the decimal points line up. A minus sign is in math mode ($-$), missing values "--",
//   infinities $\infty$; text is escaped (TexEscape) so channel names such as strut_1 and
//   units such as m/s^2 compile;
// - split: a table whose estimated width (TexWidthPt) exceeds the column is written as
//   several tabulars one below the other (\par\medskip between them), each repeating the
//   first Table::tex_key_columns columns (the run or frequency a row is about).
#pragma once

#include <string>
#include <vector>

namespace vibiso {

struct TableColumn {
  std::string header;  // e.g. "attenuation"
  std::string unit;    // e.g. "dB"; "" for text and counts (no brackets)
  int digits = 4;      // significant digits in TeX, HTML and Markdown (CSV: CsvDigits())
  bool csv_only =
      false;        // only in the CSV file (e.g. the input's path): not in HTML, Markdown, TeX
  bool tex = true;  // false: in the CSV, HTML and Markdown, not in the TeX table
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
  // Sentences shown under the table (HTML, Markdown; TeX: comment lines and a footnote-size
  // line below the rule), e.g. the statuses of a column kept only in the CSV.
  std::vector<std::string> notes;
  // Leading columns (among those shown in TeX) that every part of a split TeX table repeats.
  int tex_key_columns = 1;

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

// The TeX table's target: one paper column, 8.9 cm = 252 pt, in \small (9 pt type).
constexpr double TexColumnWidthPt() { return 252.0; }
// Header lines are wrapped at about this many characters (a longer word keeps its line).
constexpr int TexHeaderLineChars() { return 11; }
// A numeric column whose nonzero magnitudes span more decades than this is printed scientific.
constexpr double TexFixedSpan() { return 3.0; }

// Columns shown in HTML and Markdown (not csv_only), and in TeX (neither csv_only nor tex false).
std::vector<std::size_t> ShownColumns(const Table& table);
std::vector<std::size_t> TexColumns(const Table& table);
// A header wrapped into lines for TeX (unit last, in brackets).
std::vector<std::string> TexHeaderLines(const TableColumn& column);
// The TeX cells of column c, one per row, in the column's one format (see above).
std::vector<std::string> TexColumnCells(const Table& table, std::size_t c);
// Estimated typeset width in pt, at \small, of a tabular holding these columns of the table
// (4.5 pt per character, 12 pt between columns, none outside).
double TexWidthPt(const Table& table, const std::vector<std::size_t>& columns);

std::string ToCsv(const Table& table);
std::string ToBooktabs(const Table& table);

// Parses CSV text (RFC 4180: quoted fields, doubled quotes, CRLF or LF line ends) into rows of
// fields; the inverse of ToCsv for tests and tools. Throws InputError for an unterminated quote
// or a quote inside an unquoted field.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text);

}  // namespace vibiso
