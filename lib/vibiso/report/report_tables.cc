#include "vibiso/report/report_tables.h"

#include <cmath>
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

std::string ToBooktabs(const Table& t) {
  t.Check();
  std::ostringstream s;
  s << "% " << TexEscape(t.name) << ": " << t.caption << "\n";
  s << "% Written by vibiso report; needs \\usepackage{booktabs}.\n";
  // Columns holding numbers are right-aligned, text left-aligned (decided by the first row).
  s << "\\begin{tabular}{";
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const bool number = !t.rows.empty() && t.rows.front()[c].is_number;
    s << (c ? " " : "") << (number ? "r" : "l");
  }
  s << "}\n\\toprule\n";
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    s << (c ? " & " : "") << TexEscape(ColumnTitle(t.columns[c]));
  s << " \\\\\n\\midrule\n";
  for (const auto& row : t.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      s << (c ? " & " : "")
        << (row[c].is_number ? TexNumber(row[c].number, t.columns[c].digits)
                             : TexEscape(row[c].text));
    }
    s << " \\\\\n";
  }
  s << "\\bottomrule\n\\end{tabular}\n";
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
