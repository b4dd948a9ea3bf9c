#include "vibiso/files/ingest/table_reader.h"

#include <sys/stat.h>

#include <cassert>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Field text for messages: at most 40 characters, control bytes shown as '?'.
std::string Quote(const char* b, const char* e) {
  std::string s(b, static_cast<size_t>(std::min<std::ptrdiff_t>(e - b, 40)));
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  if (e - b > 40) s += "...";
  return "'" + s + "'";
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (IsBlank(s.front()) || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (IsBlank(s.back()) || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string_view Unquote(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return s.substr(1, s.size() - 2);
  return s;
}

enum class ParseStatus { kOk, kInvalid, kNotFinite, kOutOfRange };

inline bool IsDigit(char c) { return static_cast<unsigned char>(c - '0') < 10; }

// Exact powers of ten as doubles (10^22 is the largest one a double holds exactly).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// Accumulates the digits at q into m (m = 10 m + digit); returns the first non-digit.
inline const char* Digits(const char* q, const char* e, uint64_t* m) {
  uint64_t acc = *m;
  while (q < e && IsDigit(*q)) {
    acc = acc * 10 + static_cast<uint64_t>(*q - '0');
    ++q;
  }
  *m = acc;
  return q;
}

// Clinger's fast path for the plain decimals instruments print ("-0.012345", "4.7660989e+00"):
// with a mantissa m < 2^53 and |e| <= 22, both m and 10^|e| are exact doubles, so the single
// IEEE multiplication or division m * 10^e is the correctly rounded result (W. D. Clinger,
// "How to read floating point numbers accurately", PLDI 1990). Returns false, consuming
// nothing, for anything else (more than 19 significant digits, big exponents, nan/inf, ...);
// the caller then uses from_chars, which handles every case correctly but more slowly.
inline bool FastDecimal(const char* p, const char* e, double* out, const char** next) {
  const char* q = p;
  bool neg = false;
  if (q < e && *q == '-') {
    neg = true;
    ++q;
  }
  // Every digit counts toward the 19 that fit a uint64_t, leading zeros included: that keeps
  // the loop branch-free, and the rare longer texts take the from_chars route.
  uint64_t m = 0;
  const char* start = q;
  q = Digits(q, e, &m);
  int n_digits = static_cast<int>(q - start);
  int exp10 = 0;
  if (q < e && *q == '.') {
    ++q;
    const char* frac = q;
    q = Digits(q, e, &m);
    exp10 = -static_cast<int>(q - frac);
    n_digits -= exp10;
  }
  if (n_digits == 0 || n_digits > 19) return false;
  if (q < e && (*q == 'e' || *q == 'E')) {
    const char* r = q + 1;
    bool eneg = false;
    if (r < e && (*r == '+' || *r == '-')) {
      eneg = *r == '-';
      ++r;
    }
    if (r >= e || !IsDigit(*r)) return false;
    int x = 0;
    while (r < e && IsDigit(*r)) {
      if (x > 10000) return false;
      x = x * 10 + (*r - '0');
      ++r;
    }
    exp10 += eneg ? -x : x;
    q = r;
  }
  double v;
  if (m == 0) {
    v = 0.0;
  } else if (m <= (uint64_t{1} << 53) && exp10 >= -22 && exp10 <= 22) {
    v = static_cast<double>(m);
    v = exp10 < 0 ? v / kPow10[-exp10] : v * kPow10[exp10];
  } else {
    return false;
  }
  *out = neg ? -v : v;
  *next = q;
  return true;
}

// Parses one number starting at p (no leading blanks), leaves *next after it. Accepts a leading
// '+' (from_chars does not) and a value wrapped in double quotes. from_chars reports underflow
// as out of range; strtod (correctly rounded in glibc, "C" locale) then gives the nearest
// subnormal or zero, as Python's float() does, and only true overflow is an error.
ParseStatus ParseNumber(const char* p, const char* e, double* out, const char** next) {
  const char* q = p;
  const bool quoted = q < e && *q == '"';
  if (quoted) ++q;
  if (q < e && *q == '+') {
    ++q;
    if (q < e && (*q == '+' || *q == '-')) return ParseStatus::kInvalid;
  }
  double v = 0.0;
  const char* fast_end = nullptr;
  if (FastDecimal(q, e, &v, &fast_end)) {
    q = fast_end;
    if (quoted) {
      if (q < e && *q == '"') {
        ++q;
      } else {
        return ParseStatus::kInvalid;
      }
    }
    *out = v;
    *next = q;
    return ParseStatus::kOk;
  }
  auto r = std::from_chars(q, e, v, std::chars_format::general);
  if (r.ec == std::errc::invalid_argument) return ParseStatus::kInvalid;
  if (r.ec == std::errc::result_out_of_range) {
    char small[128];
    std::string big;
    const size_t n = static_cast<size_t>(r.ptr - q);
    char* text = small;
    if (n + 1 > sizeof(small)) {
      big.assign(q, n);
      text = big.data();
    } else {
      std::memcpy(small, q, n);
      small[n] = '\0';
    }
    errno = 0;
    v = std::strtod(text, nullptr);
    if (std::isinf(v)) return ParseStatus::kOutOfRange;
  }
  q = r.ptr;
  if (quoted) {
    if (q < e && *q == '"') {
      ++q;
    } else {
      return ParseStatus::kInvalid;
    }
  }
  *out = v;
  *next = q;
  return std::isfinite(v) ? ParseStatus::kOk : ParseStatus::kNotFinite;
}

// ParseNumber for a field [p, token_end) written with a decimal comma: the token is copied with
// ',' -> '.' so the same exact parser reads it, and *next maps back into the line (the copy is
// one character for one). A '.' in the token is invalid: in a decimal-comma file it would be a
// thousands separator ("1.234,5"), which no reading here gets right.
ParseStatus ParseDecimalCommaNumber(const char* p, const char* token_end, double* out,
                                    const char** next) {
  const size_t n = static_cast<size_t>(token_end - p);
  char small[64];
  std::string big;
  char* text = small;
  if (n > sizeof(small)) {
    big.assign(p, n);
    text = big.data();
  } else if (n > 0) {
    std::memcpy(small, p, n);
  }
  for (size_t i = 0; i < n; ++i) {
    if (text[i] == '.') return ParseStatus::kInvalid;
    if (text[i] == ',') text[i] = '.';
  }
  const char* parsed_end = text;
  const ParseStatus st = ParseNumber(text, text + n, out, &parsed_end);
  *next = p + (parsed_end - text);
  return st;
}

bool IsNumberText(std::string_view s, bool decimal_comma) {
  s = Trim(s);
  if (s.empty()) return false;
  double v;
  const char* next = nullptr;
  const char* b = s.data();
  const char* e = b + s.size();
  const ParseStatus st =
      decimal_comma ? ParseDecimalCommaNumber(b, e, &v, &next) : ParseNumber(b, e, &v, &next);
  if (st == ParseStatus::kInvalid) return false;
  return next == e;
}

// Fields of `line` split on `delim` (trimmed; one trailing empty field dropped).
std::vector<std::string_view> SplitOn(std::string_view line, char delim) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (true) {
    const size_t j = line.find(delim, i);
    fields.push_back(Trim(line.substr(i, j == std::string_view::npos ? j : j - i)));
    if (j == std::string_view::npos) break;
    i = j + 1;
  }
  if (fields.size() > 1 && fields.back().empty()) fields.pop_back();  // trailing delimiter
  return fields;
}

// Fields of `line` split on runs of blanks.
std::vector<std::string_view> SplitOnBlanks(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    if (i >= line.size()) break;
    size_t j = i;
    while (j < line.size() && !IsBlank(line[j])) ++j;
    fields.push_back(line.substr(i, j - i));
    i = j;
  }
  return fields;
}

// The delimiter of Delimiter::kAuto, from the first line read (see table_reader.h).
Delimiter SniffDelimiter(std::string_view line, bool decimal_comma) {
  if (line.find('\t') != std::string_view::npos) {
    // A header split on tabs (its names may hold spaces); numeric rows split the same on runs
    // of blanks, which also takes the DaISy layout (blanks around tabs, a trailing tab). A
    // single tab-separated field (a stray trailing tab after "u,y") is no tab layout.
    const std::vector<std::string_view> fields = SplitOn(line, '\t');
    if (fields.size() > 1) {
      for (auto f : fields) {
        for (auto token : SplitOnBlanks(f)) {
          if (!IsNumberText(token, decimal_comma)) return Delimiter::kTab;
        }
      }
      return Delimiter::kWhitespace;
    }
  }
  if (line.find(';') != std::string_view::npos) return Delimiter::kSemicolon;
  if (!decimal_comma && line.find(',') != std::string_view::npos) return Delimiter::kComma;
  return Delimiter::kWhitespace;
}

// A comment character must not be able to start a number or a field.
bool IsAllowedComment(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  if (u <= 0x20 || u >= 0x7f) return false;
  return !IsDigit(c) && c != '+' && c != '-' && c != '.' && c != ',' && c != '"';
}

// The canonical names ToString gives; the parsers below also take the separators themselves and
// other spellings.
// Indexed by Delimiter.
constexpr const char* kDelimiterNames[] = {"auto", "comma", "semicolon", "tab", "whitespace"};

// Indexed by HeaderMode.
constexpr const char* kHeaderModeNames[] = {"auto", "yes", "no"};

}  // namespace

Delimiter DelimiterFromString(const std::string& text) {
  if (text == "\t") return Delimiter::kTab;
  const std::string t = Lower(text);
  if (t == "auto") return Delimiter::kAuto;
  if (t == "comma" || t == ",") return Delimiter::kComma;
  if (t == "semicolon" || t == ";") return Delimiter::kSemicolon;
  if (t == "tab" || t == "\\t") return Delimiter::kTab;
  if (t == "whitespace" || t == "space" || t == " ") return Delimiter::kWhitespace;
  throw UsageError("--delimiter: expected auto, comma, semicolon, tab or whitespace, got '" + text +
                   "'");
}

const char* ToString(Delimiter d) { return NameAt(kDelimiterNames, d, "?"); }

HeaderMode HeaderModeFromString(const std::string& text) {
  const std::string t = Lower(text);
  if (t == "auto") return HeaderMode::kAuto;
  if (t == "yes" || t == "true" || t == "1") return HeaderMode::kYes;
  if (t == "no" || t == "false" || t == "0") return HeaderMode::kNo;
  throw UsageError("--header: expected auto, yes or no, got '" + text + "'");
}

const char* ToString(HeaderMode h) { return NameAt(kHeaderModeNames, h, "?"); }

bool TableReadOptions::IsValid(std::string* why) const {
  if (buffer_bytes < 64) {
    if (why) *why = "table reader: buffer_bytes must be >= 64, got " + std::to_string(buffer_bytes);
    return false;
  }
  if (max_line_bytes < buffer_bytes) {
    if (why) *why = "table reader: max_line_bytes must be >= buffer_bytes";
    return false;
  }
  if (skip_rows < 0) {
    if (why)
      *why = "--skip-rows: expected a number of lines >= 0, got " + std::to_string(skip_rows);
    return false;
  }
  if (comment != '\0' && !IsAllowedComment(comment)) {
    if (why) *why = "--comment: '" + std::string(1, comment) + "' cannot mark comments";
    return false;
  }
  if (decimal_comma && delimiter == Delimiter::kComma) {
    if (why) {
      *why =
          "--decimal-comma: needs a delimiter other than comma (--delimiter semicolon, tab, "
          "whitespace or auto)";
    }
    return false;
  }
  return true;
}

HeaderField SplitHeaderUnit(const std::string& header) {
  HeaderField out{header, ""};
  const std::string_view h = Trim(header);
  if (h.size() < 3) return out;
  const char close = h.back();
  if (close != ']' && close != ')') return out;
  const char open = close == ']' ? '[' : '(';
  const size_t at = h.rfind(open);
  if (at == std::string_view::npos || at == 0) return out;
  // "geo1 (mV)" but not "sin(t)": a parenthesised unit follows a blank.
  if (open == '(' && !IsBlank(h[at - 1])) return out;
  const std::string_view unit = Trim(h.substr(at + 1, h.size() - at - 2));
  const std::string_view name = Trim(h.substr(0, at));
  if (unit.empty() || name.empty()) return out;
  for (char c : unit) {
    if (c == '[' || c == ']' || c == '(' || c == ')') return out;
  }
  out.name = std::string(name);
  out.unit = std::string(unit);
  return out;
}

char CommentFromString(const std::string& text) {
  const std::string t = std::string(Trim(text));
  if (t.empty() || Lower(t) == "none") return '\0';
  if (t.size() != 1 || !IsAllowedComment(t[0])) {
    throw UsageError(
        "--comment: expected one character that cannot start a number (such as #, "
        "%, !, ;) or 'none', got '" +
        text + "'");
  }
  return t[0];
}

std::string CommentToString(char comment) {
  return comment == '\0' ? "none" : std::string(1, comment);
}

TableReader::TableReader(const std::string& path, const TableReadOptions& options)
    : path_(path),
      max_line_bytes_(options.max_line_bytes),
      delimiter_(options.delimiter),
      comment_(options.comment),
      decimal_comma_(options.decimal_comma) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a data file");
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw InputError(path + ": cannot open: " + std::strerror(errno));
  file_size_ = static_cast<int64_t>(st.st_size);
  buf_.resize(static_cast<size_t>(options.buffer_bytes));

  try {
    Refill();
    if (end_ >= 3 && std::memcmp(buf_.data(), "\xEF\xBB\xBF", 3) == 0) pos_ = 3;

    const char* b = nullptr;
    const char* e = nullptr;
    for (int64_t k = 0; k < options.skip_rows; ++k) {
      if (!NextLine(&b, &e)) break;
    }
    const int64_t skipped = line_no_;
    bool found = false;
    int64_t comments = 0;
    while (NextLine(&b, &e)) {
      const char* p = b;
      while (p < e && IsBlank(*p)) ++p;
      if (p == e) continue;
      if (comment_ != '\0' && *p == comment_) {
        ++comments;
        continue;
      }
      found = true;
      break;
    }
    if (!found) {
      std::string what;
      if (file_size_ == 0) {
        what = ": empty file, expected a header or data rows";
      } else if (skipped > 0 || comments > 0) {
        what = ": no header or data rows after " + std::to_string(skipped) +
               " skipped (--skip-rows)" + " and " + std::to_string(comments) + " comment lines";
      } else {
        what = ": no data (only blank lines)";
      }
      throw InputError(path + what);
    }
    const std::string_view line(b, static_cast<size_t>(e - b));
    if (delimiter_ == Delimiter::kAuto) delimiter_ = SniffDelimiter(line, decimal_comma_);
    delim_char_ = delimiter_ == Delimiter::kSemicolon ? ';'
                  : delimiter_ == Delimiter::kTab     ? '\t'
                                                      : ',';
    if (comment_ != '\0' && delimiter_ != Delimiter::kWhitespace && comment_ == delim_char_) {
      throw UsageError("--comment: '" + std::string(1, comment_) + "' is also the delimiter of " +
                       path + "; a row with an empty first field would be skipped unseen");
    }

    // Split the first line into fields (allocation here is once per file).
    const std::vector<std::string_view> fields =
        delimiter_ == Delimiter::kWhitespace ? SplitOnBlanks(line) : SplitOn(line, delim_char_);
    columns_ = static_cast<int>(fields.size());

    bool header = options.header == HeaderMode::kYes;
    if (options.header == HeaderMode::kAuto) {
      for (auto f : fields) {
        if (!IsNumberText(f, decimal_comma_)) header = true;
      }
    }
    has_header_ = header;
    if (header) {
      for (auto f : fields) names_.emplace_back(Unquote(Trim(f)));
    } else {
      // The first line is data: step back so ReadBlock parses it (no refill happened since
      // NextLine returned it, so its offset in the buffer is still valid).
      pos_ = b - buf_.data();
      --line_no_;
    }
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

TableReader::~TableReader() {
  if (file_ != nullptr) std::fclose(file_);
}

std::string TableReader::ColumnLabel(int c) const {
  std::string s = std::to_string(c + 1);
  if (has_header_ && c < static_cast<int>(names_.size()) && !names_[c].empty()) {
    s += " ('" + names_[c] + "')";
  }
  return s;
}

bool TableReader::Refill() {
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, static_cast<size_t>(end_ - pos_));
    consumed_before_buffer_ += pos_;
    end_ -= pos_;
    pos_ = 0;
  }
  // Only a line longer than the whole buffer gets here with a full buffer. The cap keeps a
  // binary file without newlines from being read into memory whole.
  if (end_ == static_cast<int64_t>(buf_.size())) {
    if (static_cast<int64_t>(buf_.size()) >= max_line_bytes_) {
      throw InputError(path_ + ": line " + std::to_string(line_no_ + 1) + " is longer than " +
                       std::to_string(max_line_bytes_) + " bytes; is this a text file?");
    }
    buf_.resize(static_cast<size_t>(
        std::min<int64_t>(static_cast<int64_t>(buf_.size()) * 2, max_line_bytes_)));
  }
  const size_t want = buf_.size() - static_cast<size_t>(end_);
  const size_t got = std::fread(buf_.data() + end_, 1, want, file_);
  end_ += static_cast<int64_t>(got);
  if (got < want) {
    if (std::ferror(file_)) {
      throw InputError(path_ + ": read error after " +
                       std::to_string(consumed_before_buffer_ + end_) +
                       " bytes: " + std::strerror(errno));
    }
    eof_ = true;
  }
  return got > 0;
}

bool TableReader::NextLine(const char** begin, const char** end) {
  int64_t searched = pos_;
  while (true) {
    const char* base = buf_.data();
    const void* nl = std::memchr(base + searched, '\n', static_cast<size_t>(end_ - searched));
    if (nl != nullptr) {
      const char* q = static_cast<const char*>(nl);
      *begin = base + pos_;
      *end = q;
      pos_ = (q - base) + 1;
      break;
    }
    if (eof_) {
      if (pos_ >= end_) return false;
      *begin = base + pos_;
      *end = base + end_;
      pos_ = end_;
      break;
    }
    const int64_t kept = end_ - pos_;
    Refill();
    searched = kept;  // the kept bytes hold no newline
  }
  ++line_no_;
  if (*end > *begin && (*end)[-1] == '\r') --*end;
  return true;
}

int TableReader::CountFields(const char* b, const char* e) const {
  int n = 0;
  if (delimiter_ == Delimiter::kWhitespace) {
    const char* p = b;
    while (p < e) {
      while (p < e && IsBlank(*p)) ++p;
      if (p >= e) break;
      ++n;
      while (p < e && !IsBlank(*p)) ++p;
    }
    return n;
  }
  n = 1;
  const char* last = b;
  for (const char* p = b; p < e; ++p) {
    if (*p == delim_char_) {
      ++n;
      last = p + 1;
    }
  }
  // A trailing delimiter does not open a field.
  const char* p = last;
  while (p < e && IsBlank(*p)) ++p;
  if (n > 1 && p == e) --n;
  return n;
}

void TableReader::FieldCountError(int got) {
  throw InputError(path_ + ": line " + std::to_string(line_no_) + " has " + std::to_string(got) +
                   (got == 1 ? " field" : " fields") + ", expected " + std::to_string(columns_) +
                   (has_header_ ? " (as in the header)" : " (as in the first row)"));
}

void TableReader::FieldError(int column, const char* fb, const char* fe, const char* what) {
  std::string m =
      path_ + ": line " + std::to_string(line_no_) + ", column " + ColumnLabel(column) + ": ";
  if (fb == fe) {
    m += "empty field, expected a number";
  } else {
    m += std::string(what) + " " + Quote(fb, fe);
    if (decimal_comma_) {
      if (std::memchr(fb, '.', static_cast<size_t>(fe - fb)) != nullptr) {
        m += " (--decimal-comma expects ',' as the decimal mark)";
      }
    } else if (delimiter_ != Delimiter::kComma &&
               std::memchr(fb, ',', static_cast<size_t>(fe - fb)) != nullptr) {
      m += " (a decimal comma? pass --decimal-comma)";
    }
  }
  throw InputError(m);
}

void TableReader::ParseRow(const char* b, const char* e, double* row_out, Eigen::Index stride,
                           const std::vector<int>& dest) {
  const bool ws = delimiter_ == Delimiter::kWhitespace;
  const char dc = delim_char_;
  // Blanks around a field: spaces always, tabs too unless the tab is the delimiter.
  auto trim = [ws, dc](char c) { return c == ' ' || (c == '\t' && (ws || dc != '\t')); };
  auto field_end = [&](const char* p) {
    if (ws) {
      while (p < e && !IsBlank(*p)) ++p;
      return p;
    }
    const void* d = std::memchr(p, dc, static_cast<size_t>(e - p));
    const char* q = d ? static_cast<const char*>(d) : e;
    while (q > p && trim(q[-1])) --q;
    return q;
  };

  const char* p = b;
  for (int c = 0; c < columns_; ++c) {
    while (p < e && trim(*p)) ++p;
    if (ws && p >= e) FieldCountError(c);
    const char* fb = p;
    const int d = dest[c];
    if (d >= 0) {
      double v = 0.0;
      const char* next = p;
      const ParseStatus st = decimal_comma_ ? ParseDecimalCommaNumber(p, field_end(p), &v, &next)
                                            : ParseNumber(p, e, &v, &next);
      if (st == ParseStatus::kInvalid) FieldError(c, fb, field_end(fb), "not a number:");
      if (st == ParseStatus::kOutOfRange) {
        FieldError(c, fb, field_end(fb), "out of the double range (|x| > 1.8e308):");
      }
      p = next;
      if (ws) {
        if (p < e && !IsBlank(*p)) FieldError(c, fb, field_end(fb), "not a number:");
      } else {
        while (p < e && trim(*p)) ++p;
        if (p < e && *p != dc) FieldError(c, fb, field_end(fb), "not a number:");
      }
      if (st == ParseStatus::kNotFinite) {
        FieldError(c, fb, field_end(fb),
                   std::isnan(v) ? "NaN is not allowed:" : "Inf is not allowed:");
      }
      row_out[d * stride] = v;
    } else if (ws) {
      while (p < e && !IsBlank(*p)) ++p;
    } else {
      const void* q = std::memchr(p, dc, static_cast<size_t>(e - p));
      p = q ? static_cast<const char*>(q) : e;
    }
    if (ws) continue;
    // p is at this field's delimiter or at the end of the line.
    if (c + 1 < columns_) {
      if (p >= e) FieldCountError(c + 1);
      ++p;
    } else if (p < e) {
      ++p;  // a delimiter after the last field: fine only if nothing follows it
      while (p < e && IsBlank(*p)) ++p;
      if (p < e) FieldCountError(CountFields(b, e));
    }
  }
  if (ws) {
    while (p < e && IsBlank(*p)) ++p;
    if (p < e) FieldCountError(CountFields(b, e));
  }
}

Eigen::Index TableReader::ReadBlock(Eigen::Ref<Eigen::MatrixXd> block, const std::vector<int>& dest,
                                    int64_t* lines) {
  assert(static_cast<int>(dest.size()) == columns_);
#ifndef NDEBUG
  for (int d : dest) assert(d < block.cols());
#endif
  double* base = block.data();
  const Eigen::Index stride = block.outerStride();
  const Eigen::Index rows = block.rows();
  Eigen::Index n = 0;
  while (n < rows) {
    const char* b = nullptr;
    const char* e = nullptr;
    if (!NextLine(&b, &e)) break;
    const char* p = b;
    while (p < e && IsBlank(*p)) ++p;
    if (p == e) continue;                              // blank line
    if (comment_ != '\0' && *p == comment_) continue;  // comment line
    ParseRow(b, e, base + n, stride, dest);
    if (lines != nullptr) lines[n] = line_no_;
    ++n;
  }
  rows_read_ += n;
  return n;
}

Eigen::MatrixXd ReadTable(const std::string& path, const TableReadOptions& options,
                          std::vector<std::string>* column_names) {
  TableReader reader(path, options);
  if (column_names) *column_names = reader.column_names();
  std::vector<int> dest(static_cast<size_t>(reader.columns()));
  for (int c = 0; c < reader.columns(); ++c) dest[c] = c;
  Eigen::MatrixXd block(4096, reader.columns());
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index total = 0;
  while (true) {
    const Eigen::Index n = reader.ReadBlock(block, dest);
    if (n == 0) break;
    parts.push_back(block.topRows(n));
    total += n;
  }
  Eigen::MatrixXd out(total, reader.columns());
  Eigen::Index r = 0;
  for (const auto& p : parts) {
    out.middleRows(r, p.rows()) = p;
    r += p.rows();
  }
  return out;
}

}  // namespace vibiso
