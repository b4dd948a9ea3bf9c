// TableReader: streaming reader of numeric delimited text (CSV, DaISy-style .dat, TSV).
//
// A file is a sequence of lines (LF or CRLF). The first `skip_rows` lines are skipped unread;
// after them, blank lines and comment lines (first non-blank character the comment character,
// '#' by default) are skipped anywhere, so a DAQ export's preamble ("# exported by ...") is no
// data. The first remaining line is either a header of column names or the first data row;
// every following line is one sample (row) of `columns()` numbers. The reader holds one fixed-size
// byte buffer and parses rows straight into a caller-owned block matrix, so a file of any size is
// read in bounded memory with no per-row allocation.
//
// Accepted lexical forms (the same set as Python's float(), minus underscores and hex):
//   fields   separated by one delimiter character (',' ';' '\t', spaces around a field are
//            ignored) or by runs of blanks (whitespace mode, as DaISy .dat files); one trailing
//            delimiter at the end of a line is ignored; a field may be wrapped in double quotes
//   numbers  [+-]digits[.digits][(e|E)[+-]digits], also ".5" and "5."; parsed with
//            std::from_chars, i.e. correctly rounded to the nearest double (underflow gives the
//            nearest subnormal or zero, as strtod does)
//            with decimal_comma: the same with ',' as the decimal mark ("0,125", "1,5e-3"); a '.'
//            is then rejected (it could be a thousands separator)
//   rejected empty fields, text, decimal commas ("1,5") unless decimal_comma, values beyond
//            +-1.8e308, nan, inf
// Blank (whitespace-only) lines are skipped anywhere; a UTF-8 byte-order mark is ignored.
// Every rejection is an InputError naming the file, the line (1-based, the file's own line
// number: skipped and comment lines count) and column (1-based, with its header name when
// there is one).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace vibiso {

enum class Delimiter {
  // Sniffed on the first line read (the header or first row): a tab if the line has one and
  // is a header (tab-separated names may hold spaces: "drive end accel\tfan end accel"), else
  // ';' if present, else ',' if present (never with decimal_comma), else whitespace. A numeric
  // first line with tabs (DaISy .dat: blanks and tabs between numbers) is whitespace-separated.
  kAuto,
  kComma,       // ','
  kSemicolon,   // ';'
  kTab,         // '\t' (spaces inside a field, e.g. in header names, are kept)
  kWhitespace,  // runs of spaces and tabs; leading and trailing blanks ignored
};
// "auto", "comma", "semicolon", "tab", "whitespace" (also ",", ";", "\t", "space").
// Throws UsageError naming the option on anything else.
Delimiter DelimiterFromString(const std::string& text);
const char* ToString(Delimiter d);

enum class HeaderMode {
  kAuto,  // the first non-blank line is a header if any of its fields is not a number
  kYes,   // the first non-blank line is a header
  kNo,    // every line is data
};
// "auto", "yes", "no" (also "true"/"false", "1"/"0"). Throws UsageError otherwise.
HeaderMode HeaderModeFromString(const std::string& text);
const char* ToString(HeaderMode h);

struct TableReadOptions {
  Delimiter delimiter = Delimiter::kAuto;
  HeaderMode header = HeaderMode::kAuto;
  // Read buffer, bytes, >= 64. It grows only for a line longer than itself (rare), so memory
  // stays at about this size however long the file is.
  int64_t buffer_bytes = int64_t{1} << 20;
  // Longest line accepted, bytes (>= buffer_bytes): a guard against binary files without
  // newlines, which would otherwise be read into memory whole.
  int64_t max_line_bytes = int64_t{64} << 20;
  // Lines skipped before anything else is read (>= 0), e.g. a preamble without comment marks.
  int64_t skip_rows = 0;
  // Lines whose first non-blank character is this are skipped anywhere; '\0' = no comments.
  // Not a digit, sign, '.', ',', '"' or blank (those start numbers or fields).
  char comment = '#';
  // Numbers use ',' as the decimal mark. Needs a delimiter other than comma.
  bool decimal_comma = false;
  bool IsValid(std::string* why) const;
};

// "geo1 [mV]" -> {"geo1", "mV"}, "geo1 (mV)" -> {"geo1", "mV"}, "geo1" -> {"geo1", ""}: a
// header's channel name and unit. The unit is a trailing bracketed text ("piezo1[V]" too) or
// a parenthesised one after a blank ("sin(t)" stays a name), holding no brackets, after a
// non-empty name; anything else is a name without a unit.
struct HeaderField {
  std::string name;
  std::string unit;
};
HeaderField SplitHeaderUnit(const std::string& header);

// "#" -> '#', "none" (or "") -> '\0'. UsageError naming --comment on anything that is not one
// allowed character (see TableReadOptions::comment).
char CommentFromString(const std::string& text);
// The text form of TableReadOptions::comment: "#" or "none".
std::string CommentToString(char comment);

class TableReader {
 public:
  // Opens `path`, skips `skip_rows` lines, reads the first line that is neither blank nor a
  // comment, settles delimiter, header and column count. InputError when the file is missing,
  // unreadable, a directory, empty or has no columns.
  TableReader(const std::string& path, const TableReadOptions& options = {});
  ~TableReader();
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;

  const std::string& path() const { return path_; }
  int columns() const { return columns_; }
  bool has_header() const { return has_header_; }
  // Header names (trimmed, quotes removed), one per column; empty when there is no header.
  const std::vector<std::string>& column_names() const { return names_; }
  Delimiter delimiter() const { return delimiter_; }
  // Label of column c (0-based) for messages: "3 ('y1')" or "3".
  std::string ColumnLabel(int c) const;

  // Parses up to block.rows() data rows into `block`. Field c of a row goes to column dest[c]
  // of the block; dest[c] = -1 skips the field (only its presence is checked, so an unused
  // column may hold text such as a time stamp). dest.size() must equal columns() and each
  // destination must be < block.cols(). Returns the number of rows filled (row i of the
  // block is the i-th row read); 0 means end of file. Throws InputError on a malformed row.
  // If `lines` is given (block.rows() entries), lines[i] is the file line number of row i.
  Eigen::Index ReadBlock(Eigen::Ref<Eigen::MatrixXd> block, const std::vector<int>& dest,
                         int64_t* lines = nullptr);

  int64_t rows_read() const { return rows_read_; }
  // Bytes of the file consumed so far (for progress) and its size at open time.
  int64_t bytes_consumed() const { return consumed_before_buffer_ + pos_; }
  int64_t file_size() const { return file_size_; }
  // Line number (1-based) of the last line returned, for messages.
  int64_t line_number() const { return line_no_; }

 private:
  bool NextLine(const char** begin, const char** end);
  bool Refill();
  void ParseRow(const char* b, const char* e, double* row_out, Eigen::Index stride,
                const std::vector<int>& dest);
  [[noreturn]] void FieldError(int column, const char* fb, const char* fe, const char* what);
  [[noreturn]] void FieldCountError(int got);
  int CountFields(const char* b, const char* e) const;

  std::string path_;
  int64_t max_line_bytes_;
  std::FILE* file_ = nullptr;
  int64_t file_size_ = 0;
  std::vector<char> buf_;
  int64_t pos_ = 0;                     // next unread byte in buf_
  int64_t end_ = 0;                     // one past the last valid byte in buf_
  int64_t consumed_before_buffer_ = 0;  // file bytes that were discarded from buf_ already
  bool eof_ = false;
  int64_t line_no_ = 0;
  int64_t rows_read_ = 0;

  Delimiter delimiter_ = Delimiter::kAuto;
  char delim_char_ = ',';  // for the single-character modes
  char comment_ = '#';
  bool decimal_comma_ = false;
  bool has_header_ = false;
  int columns_ = 0;
  std::vector<std::string> names_;
};

// Reads every data row of a table into memory (rows x columns). For tests and small files;
// ingest streams with TableReader::ReadBlock instead.
Eigen::MatrixXd ReadTable(const std::string& path, const TableReadOptions& options = {},
                          std::vector<std::string>* column_names = nullptr);

}  // namespace vibiso
