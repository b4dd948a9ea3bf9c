#include "vibiso/report/report_html.h"

#include <gtest/gtest.h>

#include <string>

#include "report_test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::Count;

// A trimmed SVG as gnuplot 5.4 writes it (declaration, namespaces, ids in both quote styles).
constexpr const char* kSvg =
    "<?xml version=\"1.0\" encoding=\"utf-8\"  standalone=\"no\"?>\n"
    "<svg \n viewBox=\"0 0 400 300\"\n xmlns=\"http://www.w3.org/2000/svg\"\n"
    " xmlns:xlink=\"http://www.w3.org/1999/xlink\"\n>\n<title>Gnuplot</title>\n"
    "<g id=\"gnuplot_canvas\">\n<defs>\n<circle id='gpPt5' r='1'/>\n"
    "<use xlink:href='#gpPt5' id='gpPt6'/>\n<filter id='textbox'/></defs>\n"
    "<text style=\"filter:url(#textbox)\">x</text>\n<g id=\"gnuplot_plot_1\"></g>\n"
    "<g id=\"gnuplot_plot_1\"></g>\n</g>\n</svg>\n";

TEST(HtmlEscape, EscapesMarkup) {
  EXPECT_EQ(HtmlEscape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
}

TEST(MarkdownEscape, EscapesMarkdownSyntax) {
  EXPECT_EQ(MarkdownEscape("strut_1 | *x* [a]"), "strut\\_1 \\| \\*x\\* \\[a\\]");
}

TEST(PrepareInlineSvg, DropsDeclarationAndNamespaces) {
  const std::string s = PrepareInlineSvg(kSvg, "fig", "label");
  EXPECT_EQ(s.find("<?xml"), std::string::npos);
  EXPECT_EQ(s.rfind("<svg", 0), 0u);
  EXPECT_EQ(s.find("http"), std::string::npos);
  EXPECT_NE(s.find("aria-label=\"label\""), std::string::npos);
}

TEST(PrepareInlineSvg, PrefixesIdsAndReferences) {
  const std::string s = PrepareInlineSvg(kSvg, "fig", "label");
  EXPECT_NE(s.find("id=\"fig-gnuplot_canvas\""), std::string::npos);
  EXPECT_NE(s.find("id='fig-gpPt5'"), std::string::npos);
  EXPECT_NE(s.find("xlink:href='#fig-gpPt5'"), std::string::npos);
  EXPECT_NE(s.find("url(#fig-textbox)"), std::string::npos);
  EXPECT_EQ(Count(s, "id="), Count(s, "id=\"fig-") + Count(s, "id='fig-"));
}

TEST(PrepareInlineSvg, MakesRepeatedIdsUnique) {
  const std::string s = PrepareInlineSvg(kSvg, "fig", "label");
  EXPECT_EQ(Count(s, "id=\"fig-gnuplot_plot_1\""), 1);
  EXPECT_EQ(Count(s, "id=\"fig-gnuplot_plot_1-2\""), 1);
}

TEST(PrepareInlineSvg, RejectsTextWithoutSvg) {
  EXPECT_THROW(PrepareInlineSvg("<html/>", "fig", ""), Error);
}

ReportDocument Doc() {
  ReportDocument d;
  d.title = "A <study>";
  d.generated = "today";
  ReportBlock h;
  h.kind = ReportBlock::Kind::kHeading;
  h.text = "Runs & more";
  d.blocks.push_back(h);
  ReportBlock f;
  f.kind = ReportBlock::Kind::kFigure;
  f.figure_name = "psd";
  f.figure_caption = "PSD of y_1";
  d.blocks.push_back(f);
  ReportBlock t;
  t.kind = ReportBlock::Kind::kTable;
  t.table.name = "att";
  t.table.caption = "attenuation";
  t.table.columns = {{"run", "", 0}, {"attenuation", "dB", 3}};
  t.table.rows = {{TableCell::Text("r|1"), TableCell::Number(20.123)}};
  d.blocks.push_back(t);
  return d;
}

TEST(RenderHtml, LinksFiguresInsteadOfInliningThem) {
  const std::string html = RenderHtml(Doc(), {{"psd", {336, 208}}}, true);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>A &lt;study&gt;</title>"), std::string::npos);
  EXPECT_EQ(Count(html, "<svg"), 0);
  EXPECT_NE(html.find("<img src=\"figures/psd.svg\" width=\"336\" height=\"208\" "
                      "alt=\"PSD of y_1\">"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("href=\"figures/psd.svg\""), std::string::npos);
  EXPECT_NE(html.find("href=\"figures/psd.pdf\""), std::string::npos);
  EXPECT_NE(html.find("href=\"tables/att.csv\""), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">20.1</td>"), std::string::npos);
  EXPECT_NE(html.find("<h2 id=\"runs-more\">Runs &amp; more</h2>"), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
}

TEST(RenderHtml, LeavesOutPdfLinksWithoutPdf) {
  const std::string html = RenderHtml(Doc(), {{"psd", {336, 208}}}, false);
  EXPECT_EQ(html.find(".pdf"), std::string::npos);
}

TEST(RenderMarkdown, LinksFiguresAndTables) {
  const std::string md = RenderMarkdown(Doc(), true, true);
  EXPECT_EQ(md.rfind("# A \\<study\\>", 0), 0u);
  EXPECT_NE(md.find("![Figure 1](figures/psd.svg)"), std::string::npos);
  EXPECT_NE(md.find("([CSV](tables/att.csv), [TeX](tables/att.tex))"), std::string::npos);
  EXPECT_NE(md.find("| run | attenuation [dB] |\n| --- | ---: |\n| r\\|1 | 20.1 |"),
            std::string::npos)
      << md;
}

ReportDocument DocWithTable() {
  ReportDocument d;
  d.title = "t";
  ReportBlock b;
  b.kind = ReportBlock::Kind::kTable;
  b.table.name = "attenuation";
  b.table.caption = "c";
  b.table.columns = {{"run", "", 0}, {"file", "", 0}, {"attenuation", "dB", 3}};
  b.table.columns[1].csv_only = true;
  b.table.rows = {
      {TableCell::Text("run-a"), TableCell::Text("/tmp/abs/run-a.h5"), TableCell::Number(48.3)},
      {TableCell::Text("9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08"),
       TableCell::Text("x"), TableCell::Number(1.0)}};
  b.table.notes = {"Status: every run ok."};
  d.blocks.push_back(b);
  return d;
}

TEST(RenderHtml, TablesLeaveOutCsvOnlyColumnsAndShowTheirNotes) {
  const std::string html = RenderHtml(DocWithTable(), {}, false);
  EXPECT_EQ(html.find("/tmp/abs"), std::string::npos);
  EXPECT_EQ(html.find("<th>file</th>"), std::string::npos);
  EXPECT_NE(html.find("<th class=\"num\">attenuation [dB]</th>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p class=\"table-note\">Status: every run ok.</p>"), std::string::npos);
  // A 64-character hash may break anywhere; a short name keeps the default.
  EXPECT_NE(html.find("<td class=\"long\">9f86d081"), std::string::npos);
  EXPECT_NE(html.find("<td>run-a</td>"), std::string::npos);
  const std::string md = RenderMarkdown(DocWithTable(), true, false);
  EXPECT_EQ(md.find("/tmp/abs"), std::string::npos);
  EXPECT_NE(md.find("Status: every run ok."), std::string::npos);
}

// The stylesheet's rules the headless-browser test (tests/cli/browser_test.sh) relies on.
TEST(RenderHtml, StylesheetWrapsLongTokensAndHasAPrintStylesheet) {
  const std::string html = RenderHtml(DocWithTable(), {}, false);
  const std::size_t print = html.find("@media print");
  ASSERT_NE(print, std::string::npos);
  const std::string p = html.substr(print);
  EXPECT_NE(p.find("break-inside: avoid"), std::string::npos);
  EXPECT_NE(p.find("display: table-header-group"), std::string::npos);
  EXPECT_NE(p.find("nav"), std::string::npos);
  EXPECT_NE(p.find("pre { white-space: pre-wrap"), std::string::npos);
  EXPECT_NE(html.find("overflow-wrap: anywhere"), std::string::npos);
  EXPECT_NE(html.find("div.scroll { overflow-x: auto"), std::string::npos);
}

}  // namespace
}  // namespace vibiso
