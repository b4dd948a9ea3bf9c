#include "vibiso/report/report_html.h"

#include <algorithm>
#include <map>
#include <regex>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/report/escape.h"

namespace vibiso {
namespace {

// One stylesheet for every report, no web fonts, three media:
// - screen, any width: the text column at most 1100 px; figures scale with it but never below
//   a width at which their text gets too small (figure min-width, inside a box that scrolls);
//   long tokens (hashes, paths) break anywhere rather than widen the page; a table wider than
//   the screen scrolls inside its own box; command lines wrap;
// - narrow screens (phones): less padding, the contents list in one column;
// - print: no navigation, no table or figure split across pages, table headers repeated on
//   every page, code wrapped instead of clipped, the file links left out, figures two abreast
//   at about a paper column's width each.
constexpr const char* kCss = R"css(
html { -webkit-text-size-adjust: 100%; text-size-adjust: 100%; }
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; color: #222;
       max-width: 1100px; margin: 0 auto; padding: 1.5em 2em 4em; line-height: 1.45;
       font-size: 16px; overflow-wrap: anywhere; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; }
h2 { font-size: 1.35em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
h3 { font-size: 1.1em; margin-top: 1.6em; }
h1, h2, h3 { break-after: avoid; page-break-after: avoid; }
p.meta { color: #666; margin-top: 0; }
nav ul { columns: 2; padding-left: 1.2em; }
figure { margin: 1.2em 0; max-width: 100%; }
div.figure-box { overflow-x: auto; }
figure svg, figure img { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 0.92em; color: #333; max-width: 760px; }
table { border-collapse: collapse; margin: 0.6em 0 0.3em; font-size: 0.88em;
        overflow-wrap: normal; }
p.table-caption { font-size: 0.95em; margin: 1.2em 0 0.3em; }
thead th { border-top: 2px solid #222; border-bottom: 1px solid #222; vertical-align: bottom; }
tbody tr:last-child td { border-bottom: 2px solid #222; }
th, td { padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
/* Numbers and the row's name (the first column: a run, a sensor) keep one line; headers wrap. */
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
td.num, tbody td:first-child { white-space: nowrap; }
td.long { overflow-wrap: anywhere; word-break: break-all; min-width: 12ch; }
div.scroll { overflow-x: auto; max-width: 100%; }
p.files, p.table-note { font-size: 0.85em; color: #555; margin-top: 0.1em; }
pre { background: #f5f5f5; padding: 0.6em; font-size: 0.85em; white-space: pre-wrap;
      overflow-wrap: anywhere; }
code { font-size: 0.9em; overflow-wrap: anywhere; }
@media (max-width: 600px) {
  body { padding: 0.8em 0.8em 3em; }
  nav ul { columns: 1; }
  h1 { font-size: 1.4em; }
}
@media print {
  @page { margin: 15mm 14mm; }
  body { max-width: none; padding: 0; font-size: 10pt; line-height: 1.3; }
  nav, p.files, span.files { display: none; }
  h2 { margin-top: 1.2em; }
  figure, table, pre, tr, div.table-block { break-inside: avoid; page-break-inside: avoid; }
  p.table-caption { break-after: avoid; page-break-after: avoid; }
  /* Figures two abreast, each about a paper column wide (8.9 cm), as in a two-column paper. */
  /* 2 x 48 % + margins + the space between two inline blocks < 100 %. */
  figure { display: inline-block; vertical-align: top; width: 48%; margin: 0.5em 0.5%; }
  figure svg, figure img { width: 100%; max-width: 100%; min-width: 0; }
  figcaption { font-size: 8pt; }
  div.scroll, div.figure-box { overflow: visible; }
  table { font-size: 8pt; width: 100%; }
  thead { display: table-header-group; }
  th, td { padding: 0.1em 0.35em; }
  pre { white-space: pre-wrap; overflow: visible; background: none; border: 1px solid #ccc; }
  a { color: inherit; text-decoration: none; }
}
)css";

// Cells whose text is one long token (a hash, a path) may break anywhere; others wrap at
// spaces.
bool LongToken(const std::string& text) {
  std::size_t run = 0, longest = 0;
  for (char c : text) {
    run = c == ' ' ? 0 : run + 1;
    longest = std::max(longest, run);
  }
  return longest > 24;
}

void HtmlTable(const Table& t, int number, std::ostringstream& s) {
  const std::vector<std::size_t> cols = ShownColumns(t);
  auto numeric = [&](std::size_t c) {
    return std::any_of(t.rows.begin(), t.rows.end(),
                       [c](const std::vector<TableCell>& r) { return r[c].is_number; });
  };
  // The caption sits above the scrolling box, not in it: a <caption> is as wide as its table,
  // so on a phone it would scroll out of view with the table's right half.
  s << "<div class=\"table-block\"><p class=\"table-caption\" id=\"caption-" << t.name
    << "\">Table " << number << ". " << HtmlEscape(t.caption)
    << "</p>\n<div class=\"scroll\"><table id=\"table-" << t.name << "\" aria-labelledby=\"caption-"
    << t.name << "\">\n<thead><tr>";
  for (std::size_t c : cols)
    s << (numeric(c) ? "<th class=\"num\">" : "<th>") << HtmlEscape(ColumnTitle(t.columns[c]))
      << "</th>";
  s << "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    s << "<tr>";
    for (std::size_t c : cols) {
      if (row[c].is_number)
        s << "<td class=\"num\">" << HtmlEscape(HumanNumber(row[c].number, t.columns[c].digits))
          << "</td>";
      else
        s << (LongToken(row[c].text) ? "<td class=\"long\">" : "<td>") << HtmlEscape(row[c].text)
          << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</tbody>\n</table></div>\n";
  for (const std::string& n : t.notes) s << "<p class=\"table-note\">" << HtmlEscape(n) << "</p>\n";
  s << "<p class=\"files\">Files: <a href=\"tables/" << t.name << ".csv\">tables/" << t.name
    << ".csv</a>, <a href=\"tables/" << t.name << ".tex\">tables/" << t.name
    << ".tex</a></p></div>\n";
}

// Table cells: as MarkdownEscape, but brackets stay as they are ("attenuation [dB]" cannot form
// a link without a following "(" or a reference definition).
std::string MarkdownCell(const std::string& text) {
  std::string out;
  for (char c : MarkdownEscape(text)) {
    if ((c == '[' || c == ']') && !out.empty() && out.back() == '\\') out.pop_back();
    out += c;
  }
  return out;
}

}  // namespace

std::string HtmlEscape(const std::string& t) {
  static constexpr report_internal::CharReplacement kHtml[] = {
      {'&', "&amp;"}, {'<', "&lt;"}, {'>', "&gt;"}, {'"', "&quot;"}, {'\'', "&#39;"},
  };
  return report_internal::ReplaceChars(t, kHtml);
}

std::string MarkdownEscape(const std::string& t) {
  static constexpr report_internal::CharReplacement kMarkdown[] = {
      {'\\', "\\\\"}, {'`', "\\`"}, {'*', "\\*"}, {'_', "\\_"}, {'[', "\\["}, {']', "\\]"},
      {'<', "\\<"},   {'>', "\\>"}, {'|', "\\|"}, {'#', "\\#"}, {'\n', " "},  {'\r', " "},
  };
  return report_internal::ReplaceChars(t, kMarkdown);
}

std::string HtmlId(const std::string& text) {
  std::string out;
  for (char c : text) {
    char d = c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
    const bool ok = (d >= 'a' && d <= 'z') || (d >= '0' && d <= '9');
    if (!ok) d = '-';
    if (d == '-' && (out.empty() || out.back() == '-')) continue;
    out += d;
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "section" : out;
}

std::string PrepareInlineSvg(const std::string& svg, const std::string& prefix,
                             const std::string& label) {
  const std::size_t start = svg.find("<svg");
  if (start == std::string::npos)
    throw OutputError("figure '" + prefix + "': gnuplot's SVG has no <svg> element");
  std::string body = svg.substr(start);
  // Anything after the closing tag (none from gnuplot) is dropped as well.
  const std::size_t end = body.rfind("</svg>");
  if (end != std::string::npos) body.resize(end + 6);
  // gnuplot quotes attributes with " or '.
  static const std::regex kId("\\bid=([\"'])([^\"']*)\\1");
  static const std::regex kHref("href=([\"'])#([^\"']*)\\1");
  static const std::regex kUrl("url\\(#([^)]*)\\)");
  // Namespace declarations are implied for <svg> inside HTML, and an http: string in a
  // self-contained document only invites the question whether something is fetched.
  static const std::regex kXmlns("\\s+xmlns(:[A-Za-z]+)?=([\"'])[^\"']*\\2");
  body = std::regex_replace(body, kXmlns, "");
  {
    // gnuplot repeats some ids within one file (gnuplot_plot_<n> of key entries); an HTML
    // document needs them unique, so repeats get a suffix (references name the first).
    std::string out;
    std::map<std::string, int> seen;
    std::size_t last = 0;
    for (auto it = std::sregex_iterator(body.begin(), body.end(), kId);
         it != std::sregex_iterator(); ++it) {
      const std::smatch& m = *it;
      out.append(body, last, static_cast<std::size_t>(m.position(0)) - last);
      const std::string q = m[1].str(), id = m[2].str();
      const int n = ++seen[id];
      out += "id=" + q + prefix + "-" + id + (n > 1 ? "-" + std::to_string(n) : "") + q;
      last = static_cast<std::size_t>(m.position(0) + m.length(0));
    }
    out.append(body, last, std::string::npos);
    body = std::move(out);
  }
  body = std::regex_replace(body, kHref, "href=$1#" + prefix + "-$2$1");
  body = std::regex_replace(body, kUrl, "url(#" + prefix + "-$1)");
  // Accessible name for the picture.
  body.insert(4, " role=\"img\" aria-label=\"" + HtmlEscape(label) + "\"");
  return body;
}

std::string RenderHtml(const ReportDocument& doc, const std::map<std::string, FigureImage>& images,
                       bool pdf) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << HtmlEscape(doc.title) << "</title>\n<style>" << kCss << "</style>\n"
    << "</head>\n<body>\n<header>\n<h1>" << HtmlEscape(doc.title) << "</h1>\n<p class=\"meta\">"
    << HtmlEscape(doc.generated) << "</p>\n</header>\n";
  // Contents: the level-2 headings.
  s << "<nav>\n<ul>\n";
  for (const ReportBlock& b : doc.blocks) {
    if (b.kind == ReportBlock::Kind::kHeading && b.level == 2)
      s << "<li><a href=\"#" << HtmlId(b.text) << "\">" << HtmlEscape(b.text) << "</a></li>\n";
  }
  s << "</ul>\n</nav>\n<main>\n";
  int figure = 0, table = 0;
  std::map<std::string, int> ids;
  for (const ReportBlock& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::kHeading: {
        const int level = b.level == 3 ? 3 : 2;
        std::string id = HtmlId(b.text);
        const int seen = ids[id]++;
        if (seen) id += "-" + std::to_string(seen + 1);
        s << "<h" << level << " id=\"" << id << "\">" << HtmlEscape(b.text) << "</h" << level
          << ">\n";
        break;
      }
      case ReportBlock::Kind::kParagraph:
        s << "<p>" << HtmlEscape(b.text) << "</p>\n";
        break;
      case ReportBlock::Kind::kList:
        s << "<ul>\n";
        for (const std::string& item : b.items) s << "<li>" << HtmlEscape(item) << "</li>\n";
        s << "</ul>\n";
        break;
      case ReportBlock::Kind::kCode:
        s << "<pre><code>" << HtmlEscape(b.text) << "</code></pre>\n";
        break;
      case ReportBlock::Kind::kFigure: {
        ++figure;
        s << "<figure id=\"figure-" << b.figure_name << "\">\n";
        auto it = images.find(b.figure_name);
        if (it != images.end()) {
          // Linked, not inlined: the page stays light and the browser loads figures as it
          // needs them; width and height reserve the space before the file arrives.
          s << "<img src=\"figures/" << b.figure_name << ".svg\" width=\"" << it->second.width_px
            << "\" height=\"" << it->second.height_px << "\" alt=\"" << HtmlEscape(b.figure_caption)
            << "\">\n";
        }
        s << "<figcaption><strong>Figure " << figure << ".</strong> "
          << HtmlEscape(b.figure_caption) << " <span class=\"files\">(<a href=\"figures/"
          << b.figure_name << ".svg\">SVG</a>";
        if (pdf) s << ", <a href=\"figures/" << b.figure_name << ".pdf\">PDF</a>";
        s << ")</span></figcaption>\n</figure>\n";
        break;
      }
      case ReportBlock::Kind::kTable:
        HtmlTable(b.table, ++table, s);
        break;
    }
  }
  s << "</main>\n</body>\n</html>\n";
  return s.str();
}

std::string RenderMarkdown(const ReportDocument& doc, bool svg, bool pdf) {
  std::ostringstream s;
  s << "# " << MarkdownEscape(doc.title) << "\n\n" << MarkdownEscape(doc.generated) << "\n\n";
  int figure = 0, table = 0;
  for (const ReportBlock& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::kHeading:
        s << (b.level == 3 ? "### " : "## ") << MarkdownEscape(b.text) << "\n\n";
        break;
      case ReportBlock::Kind::kParagraph:
        s << MarkdownEscape(b.text) << "\n\n";
        break;
      case ReportBlock::Kind::kList:
        for (const std::string& item : b.items) s << "- " << MarkdownEscape(item) << "\n";
        s << "\n";
        break;
      case ReportBlock::Kind::kCode: {
        // A fence longer than any run of backticks in the text.
        std::string fence = "```";
        while (b.text.find(fence) != std::string::npos) fence += '`';
        s << fence << "\n" << b.text << "\n" << fence << "\n\n";
        break;
      }
      case ReportBlock::Kind::kFigure:
        ++figure;
        if (svg) s << "![Figure " << figure << "](figures/" << b.figure_name << ".svg)\n\n";
        s << "*Figure " << figure << ".* " << MarkdownEscape(b.figure_caption);
        if (pdf) s << " ([PDF](figures/" << b.figure_name << ".pdf))";
        s << "\n\n";
        break;
      case ReportBlock::Kind::kTable: {
        const Table& t = b.table;
        const std::vector<std::size_t> cols = ShownColumns(t);
        s << "*Table " << ++table << ".* " << MarkdownEscape(t.caption) << " ([CSV](tables/"
          << t.name << ".csv), [TeX](tables/" << t.name << ".tex))\n\n|";
        for (std::size_t c : cols) s << " " << MarkdownCell(ColumnTitle(t.columns[c])) << " |";
        s << "\n|";
        for (std::size_t c : cols) {
          const bool number = !t.rows.empty() && t.rows.front()[c].is_number;
          s << (number ? " ---: |" : " --- |");
        }
        s << "\n";
        for (const auto& row : t.rows) {
          s << "|";
          for (std::size_t c : cols) {
            s << " "
              << (row[c].is_number ? HumanNumber(row[c].number, t.columns[c].digits)
                                   : MarkdownCell(row[c].text))
              << " |";
          }
          s << "\n";
        }
        s << "\n";
        for (const std::string& n : t.notes) s << MarkdownEscape(n) << "\n\n";
        break;
      }
    }
  }
  return s.str();
}

}  // namespace vibiso
