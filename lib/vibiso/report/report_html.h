// Assembly of the report's two documents from one list of blocks: DIR/index.html (HTML5: CSS
// inline, figures linked as <img src="figures/<name>.svg"> with their size and the caption as
// alt text, no script, no network) and DIR/report.md (Markdown beside it, linking
// figures/<name>.svg and tables/<name>.csv). Linking keeps the page light (inlined, the demo's
// figures made 98 % of a 2 MB page) and lets a browser cache and load each figure on its own.
//
// PrepareInlineSvg remains for a caller that wants one figure inside an HTML document: the XML
// declaration and DOCTYPE are dropped (not allowed inside HTML) and every id (and every
// reference to one: href="#id", url(#id)) is prefixed with the figure's name, because gnuplot
// uses the same ids (gnuplot_canvas, gpPt0, ...) in every file and a document needs them unique.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "vibiso/report/figure.h"
#include "vibiso/report/report_tables.h"

namespace vibiso {

struct ReportBlock {
  enum class Kind {
    kHeading,    // text, level 2 (section) or 3 (subsection)
    kParagraph,  // text
    kList,       // items
    kCode,       // text, preformatted (command lines)
    kFigure,     // figure: name and caption (numbered in order)
    kTable,      // table (numbered in order), shown inline with links to its CSV and TeX
  };
  Kind kind = Kind::kParagraph;
  int level = 2;
  std::string text;
  std::vector<std::string> items;
  std::string figure_name, figure_caption;
  Table table;
};

struct ReportDocument {
  std::string title;
  std::string generated;  // one line: when, by which vibiso
  std::vector<ReportBlock> blocks;
};

// &, <, >, " and ' as character references.
std::string HtmlEscape(const std::string& text);
// Markdown inline text: the characters Markdown would interpret (\ ` * _ [ ] < > | #) escaped
// with a backslash; line breaks become spaces.
std::string MarkdownEscape(const std::string& text);
// An id usable in HTML (anchors of the section headings): lowercase, [a-z0-9-].
std::string HtmlId(const std::string& text);

// gnuplot's SVG file text made fit to inline (see above); `label` becomes the svg's aria-label.
// Throws OutputError naming the figure when the text has no <svg element.
std::string PrepareInlineSvg(const std::string& svg, const std::string& id_prefix,
                             const std::string& label);

// The size a figure is shown at in the page, in CSS pixels (the stage gives its SVG's size,
// report/gnuplot.h FigureSize, times 1.25); the stylesheet scales it down on narrow screens.
struct FigureImage {
  int width_px = 0, height_px = 0;
};

// The HTML document. `images` maps figure names to the size of figures/<name>.svg; a figure
// without one is shown by its caption and links only.
std::string RenderHtml(const ReportDocument& doc, const std::map<std::string, FigureImage>& images,
                       bool pdf);
// The Markdown document; `svg` and `pdf` say which figure files exist.
std::string RenderMarkdown(const ReportDocument& doc, bool svg, bool pdf);

}  // namespace vibiso
