#include "vibiso/report/report_tables.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/report/escape.h"

namespace vibiso {

TableCell TableCell::Number(double v) {
  TableCell c;
  c.is_number = true;
  c.number = v;
  return c;
}

TableCell TableCell::Text(std::string t) {
  TableCell c;
  c.text = std::move(t);
  return c;
}

TableCell TableCell::Missing() { return Number(std::numeric_limits<double>::quiet_NaN()); }

void Table::Check() const {
  bool ok = !name.empty();
  for (char c : name) {
    ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-');
  }
  if (!ok)
    throw UsageError("table name '" + name + "': expected lowercase letters, digits, '_', '-'");
  if (columns.empty()) throw UsageError("table '" + name + "' has no columns");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != columns.size())
      throw UsageError("table '" + name + "': row " + std::to_string(r) + " has " +
                       std::to_string(rows[r].size()) + " cells, expected " +
                       std::to_string(columns.size()));
  }
}

std::string ColumnTitle(const TableColumn& c) {
  return c.unit.empty() ? c.header : c.header + " [" + c.unit + "]";
}

std::string CsvNumber(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return ShortNumber(v, CsvDigits());
}

std::string HumanNumber(double v, int digits) {
  if (std::isnan(v)) return "\u2013";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return ShortNumber(v, digits);
}

std::string CsvField(const std::string& t) {
  const bool quote = t.find_first_of(",\"\r\n") != std::string::npos ||
                     (!t.empty() && (t.front() == ' ' || t.back() == ' ' || t.front() == '\t' ||
                                     t.back() == '\t'));
  if (!quote) return t;
  std::string out = "\"";
  for (char c : t) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string TexEscape(const std::string& t) {
  static constexpr report_internal::CharReplacement kTex[] = {
      {'\\', "\\textbackslash{}"},
      {'&', "\\&"},
      {'%', "\\%"},
      {'$', "\\$"},
      {'#', "\\#"},
      {'_', "\\_"},
      {'{', "\\{"},
      {'}', "\\}"},
      {'~', "\\textasciitilde{}"},
      {'^', "\\textasciicircum{}"},
      {'<', "\\textless{}"},
      {'>', "\\textgreater{}"},
      {'|', "\\textbar{}"},
      {'\n', " "},
      {'\r', " "},
  };
  return report_internal::ReplaceChars(t, kTex);
}

std::string TexNumber(double v, int digits) {
  if (std::isnan(v)) return "--";
  if (std::isinf(v)) return v > 0 ? "$\\infty$" : "$-\\infty$";
  std::string s = ShortNumber(std::fabs(v), digits);
  const std::size_t e = s.find('e');
  if (e != std::string::npos) {
    const std::string mantissa = s.substr(0, e);
    const int exponent = std::stoi(s.substr(e + 1));
    s = "$" + mantissa + "\\times10^{" + std::to_string(exponent) + "}$";
  }
  return (v < 0 ? "$-$" : "") + s;
}

std::string ToCsv(const Table& t) {
  t.Check();
  std::ostringstream s;
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    s << (c ? "," : "") << CsvField(ColumnTitle(t.columns[c]));
  s << "\n";
  for (const auto& row : t.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      s << (c ? "," : "") << (row[c].is_number ? CsvNumber(row[c].number) : CsvField(row[c].text));
    }
    s << "\n";
  }
  return s.str();
}

std::vector<std::size_t> ShownColumns(const Table& t) {
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (!t.columns[c].csv_only) out.push_back(c);
  return out;
}

std::vector<std::size_t> TexColumns(const Table& t) {
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (!t.columns[c].csv_only && t.columns[c].tex) out.push_back(c);
  return out;
}

std::vector<std::string> TexHeaderLines(const TableColumn& column) {
  std::vector<std::string> lines;
  std::istringstream words(column.header);
  std::string word;
  while (words >> word) {
    if (!lines.empty() &&
        lines.back().size() + 1 + word.size() <= static_cast<std::size_t>(TexHeaderLineChars()))
      lines.back() += " " + word;
    else
      lines.push_back(word);
  }
  if (!column.unit.empty()) {
    const std::string unit = "[" + column.unit + "]";
    if (!lines.empty() &&
        lines.back().size() + 1 + unit.size() <= static_cast<std::size_t>(TexHeaderLineChars()))
      lines.back() += " " + unit;
    else
      lines.push_back(unit);
  }
  if (lines.empty()) lines.push_back("");
  return lines;
}

namespace {

bool NumericColumn(const Table& t, std::size_t c) {
  return std::any_of(t.rows.begin(), t.rows.end(),
                     [c](const std::vector<TableCell>& r) { return r[c].is_number; });
}

// Decimals of v printed with `digits` significant digits in %g form (0 for an exponent form).
int DecimalsOf(double v, int digits) {
  const std::string text = ShortNumber(std::fabs(v), digits);
  if (text.find('e') != std::string::npos) return 0;
  const std::size_t dot = text.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(text.size() - dot - 1);
}

std::string Printf(const char* format, int precision, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, precision, v);
  return buf;
}

// Characters a TeX cell takes on the page, roughly: a control word counts one, braces, $ and ^
// none.
double DisplayChars(const std::string& tex) {
  double n = 0;
  for (std::size_t i = 0; i < tex.size(); ++i) {
    const char c = tex[i];
    if (c == '\\') {
      // \times, \textbackslash{}: one glyph; \_ \& \%: one glyph.
      std::size_t j = i + 1;
      while (j < tex.size() && std::isalpha(static_cast<unsigned char>(tex[j]))) ++j;
      i = j == i + 1 ? j : j - 1;
      n += 1;
      continue;
    }
    if (c == '{' || c == '}' || c == '$' || c == '^') continue;
    n += 1;
  }
  return n;
}

}  // namespace

std::vector<std::string> TexColumnCells(const Table& t, std::size_t c) {
  std::vector<std::string> out;
  const int digits = std::max(1, t.columns[c].digits);
  double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
  int needed = 0;
  for (const auto& row : t.rows) {
    const TableCell& cell = row[c];
    if (!cell.is_number || !std::isfinite(cell.number) || cell.number == 0.0) continue;
    largest = std::max(largest, std::fabs(cell.number));
    smallest = std::min(smallest, std::fabs(cell.number));
    needed = std::max(needed, DecimalsOf(cell.number, digits));
  }
  const bool any = largest > 0.0;
  const bool scientific =
      any && (largest >= 1e6 || largest < 1e-3 || std::log10(largest / smallest) > TexFixedSpan());
  const int decimals =
      any ? std::clamp(digits - 1 - static_cast<int>(std::floor(std::log10(largest))), 0, needed)
          : 0;
  for (const auto& row : t.rows) {
    const TableCell& cell = row[c];
    if (!cell.is_number) {
      out.push_back(TexEscape(cell.text));
      continue;
    }
    const double v = cell.number;
    if (!std::isfinite(v) || v == 0.0 || !any) {
      out.push_back(v == 0.0 ? "0" : TexNumber(v, digits));
      continue;
    }
    std::string text;
    if (scientific) {
      const std::string e = Printf("%.*e", digits - 1, std::fabs(v));
      const std::size_t at = e.find('e');
      text = "$" + e.substr(0, at) + "\\times10^{" + std::to_string(std::stoi(e.substr(at + 1))) +
             "}$";
    } else {
      text = Printf("%.*f", decimals, std::fabs(v));
    }
    out.push_back((v < 0 ? "$-$" : "") + text);
  }
  return out;
}

double TexWidthPt(const Table& t, const std::vector<std::size_t>& columns) {
  constexpr double kCharPt = 4.5;      // \small digits are 0.5 em of 9 pt
  constexpr double kBetweenPt = 12.0;  // 2 \tabcolsep
  double width = 0.0;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    double chars = 0.0;
    for (const std::string& line : TexHeaderLines(t.columns[columns[k]]))
      chars = std::max(chars, DisplayChars(TexEscape(line)));
    for (const std::string& cell : TexColumnCells(t, columns[k]))
      chars = std::max(chars, DisplayChars(cell));
    width += chars * kCharPt + (k ? kBetweenPt : 0.0);
  }
  return width;
}

std::string ToBooktabs(const Table& t) {
  t.Check();
  const std::vector<std::size_t> shown = TexColumns(t);
  std::ostringstream s;
  s << "% " << TexEscape(t.name) << ": " << t.caption << "\n";
  for (const std::string& n : t.notes) s << "% " << n << "\n";
  s << "% Written by vibiso report; needs \\usepackage{booktabs}; sized for one paper column "
       "in \\small.\n";
  if (shown.empty()) return s.str();
  // Parts: the key columns, then as many further columns as fit the paper column.
  const std::size_t keys =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(0, t.tex_key_columns)), shown.size());
  std::vector<std::vector<std::size_t>> parts;
  std::vector<std::size_t> part(shown.begin(), shown.begin() + static_cast<std::ptrdiff_t>(keys));
  for (std::size_t k = keys; k < shown.size(); ++k) {
    std::vector<std::size_t> wider = part;
    wider.push_back(shown[k]);
    if (part.size() > keys && TexWidthPt(t, wider) > TexColumnWidthPt()) {
      parts.push_back(part);
      part.assign(shown.begin(), shown.begin() + static_cast<std::ptrdiff_t>(keys));
      part.push_back(shown[k]);
    } else {
      part = std::move(wider);
    }
  }
  parts.push_back(part);
  // The same number of parts with the columns shared out evenly, when each still fits: three
  // parts of 3, 2 and 2 columns rather than 3, 3 and 1.
  if (parts.size() > 1) {
    const std::size_t data = shown.size() - keys, n = parts.size();
    std::vector<std::vector<std::size_t>> even;
    bool fits = true;
    for (std::size_t p = 0, next = keys; p < n; ++p) {
      std::vector<std::size_t> e(shown.begin(), shown.begin() + static_cast<std::ptrdiff_t>(keys));
      const std::size_t count = data / n + (p < data % n ? 1 : 0);
      for (std::size_t k = 0; k < count; ++k) e.push_back(shown[next++]);
      fits = fits && (e.size() == keys + 1 || TexWidthPt(t, e) <= TexColumnWidthPt());
      even.push_back(std::move(e));
    }
    if (fits) parts = std::move(even);
  }
  std::vector<std::vector<std::string>> cells(t.columns.size());
  for (std::size_t c : shown) cells[c] = TexColumnCells(t, c);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::vector<std::size_t>& cols = parts[p];
    if (p) s << "\\par\\medskip\n";
    if (parts.size() > 1) s << "% part " << p + 1 << " of " << parts.size() << "\n";
    s << "\\begin{tabular}{@{}";
    for (std::size_t k = 0; k < cols.size(); ++k)
      s << (k ? " " : "") << (NumericColumn(t, cols[k]) ? "r" : "l");
    s << "@{}}\n\\toprule\n";
    std::vector<std::vector<std::string>> header;
    std::size_t lines = 1;
    for (std::size_t c : cols) {
      header.push_back(TexHeaderLines(t.columns[c]));
      lines = std::max(lines, header.back().size());
    }
    // Header lines bottom-aligned: the units share the last line.
    for (std::size_t l = 0; l < lines; ++l) {
      for (std::size_t k = 0; k < cols.size(); ++k) {
        const std::size_t pad = lines - header[k].size();
        s << (k ? " & " : "") << (l >= pad ? TexEscape(header[k][l - pad]) : "");
      }
      s << " \\\\\n";
    }
    s << "\\midrule\n";
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      for (std::size_t k = 0; k < cols.size(); ++k) s << (k ? " & " : "") << cells[cols[k]][r];
      s << " \\\\\n";
    }
    s << "\\bottomrule\n\\end{tabular}\n";
  }
  if (!t.notes.empty()) {
    s << "\\par\\smallskip{\\footnotesize";
    for (const std::string& n : t.notes) s << " " << TexEscape(n);
    s << "\\par}\n";
  }
  return s.str();
}

std::vector<std::vector<std::string>> ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, was_quoted = false, any = false;
  int line = 1;
  auto end_field = [&]() {
    row.push_back(field);
    field.clear();
    was_quoted = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    any = true;
    if (c == '"') {
      if (!field.empty() || was_quoted)
        throw InputError("CSV line " + std::to_string(line) + ": quote inside an unquoted field");
      quoted = was_quoted = true;
    } else if (c == ',') {
      end_field();
    } else if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      continue;
    } else if (c == '\n') {
      end_field();
      rows.push_back(std::move(row));
      row.clear();
      any = false;
      ++line;
    } else {
      if (was_quoted)
        throw InputError("CSV line " + std::to_string(line) + ": text after a closing quote");
      field += c;
    }
  }
  if (quoted) throw InputError("CSV line " + std::to_string(line) + ": unterminated quote");
  if (any || !field.empty() || !row.empty()) {
    end_field();
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace vibiso
