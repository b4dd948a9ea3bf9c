#include "vibiso/report/gnuplot.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "report_test_util.h"
#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using testing::Ax;
using testing::Count;
using testing::ExpectErrorNaming;
using testing::HaveGnuplot;
using testing::ScratchDir;

Figure Psd(const std::string& name) {
  Figure f;
  f.name = name;
  f.title = "strut's PSD";  // a quote that must be escaped for gnuplot
  f.caption = "test";
  f.x = Ax("Frequency", "Hz");
  f.y = Ax("PSD", "V^2/Hz", true);
  f.series.push_back({{0, 1, 2}, {0.0, 1e-3, 2e-3}, "before", SeriesStyle::kLine, 1});
  f.series.push_back({{0, 1, 2}, {1e-4, 2e-4, 1e-4}, "after", SeriesStyle::kPoints, -1});
  f.markers.push_back({MarkerLine::Orientation::kVertical, 1.0, "120 Hz"});
  f.markers.push_back({MarkerLine::Orientation::kHorizontal, 1e-4, "threshold"});
  return f;
}

std::string WriteFakeGnuplot(const ScratchDir& dir, const std::string& body) {
  const std::string path = dir.File("fake-gnuplot");
  std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
  ::chmod(path.c_str(), 0755);
  return path;
}

TEST(GnuplotScript, HasOneDataBlockPerSeriesAndBothTerminals) {
  const std::string s = GnuplotScript({Psd("a"), Psd("b")}, "out", {});
  EXPECT_EQ(Count(s, " << EOD\n"), 4);
  EXPECT_EQ(Count(s, "set terminal svg"), 2);
  EXPECT_EQ(Count(s, "set terminal pdfcairo"), 2);
  EXPECT_NE(s.find("set output 'out/a.svg'"), std::string::npos);
  EXPECT_NE(s.find("set output 'out/b.pdf'"), std::string::npos);
  // Each terminal draws the figure from its own plot command (a grid cannot be replotted).
  EXPECT_EQ(Count(s, "\nplot $d0_0_0"), 2);
}

TEST(GnuplotScript, WritesNonPositiveValuesOnLogAxisAsGaps) {
  const std::string s = GnuplotScript({Psd("a")}, "out", {});
  EXPECT_NE(s.find("0 NaN\n"), std::string::npos);  // y = 0 on the log axis
  EXPECT_NE(s.find("set logscale y 10"), std::string::npos);
  EXPECT_EQ(s.find("set logscale x"), std::string::npos);
}

TEST(GnuplotScript, QuotesTextForGnuplot) {
  const std::string s = GnuplotScript({Psd("a")}, "out", {});
  EXPECT_NE(s.find("set title 'strut''s PSD'"), std::string::npos);
  EXPECT_NE(s.find("set ylabel 'PSD [V^2/Hz]'"), std::string::npos);
}

TEST(GnuplotScript, DrawsMarkerLines) {
  const std::string s = GnuplotScript({Psd("a")}, "out", {});
  EXPECT_NE(s.find("from first 1, graph 0 to first 1, graph 1 nohead"), std::string::npos);
  EXPECT_NE(s.find("from graph 0, first 0.0001 to graph 1, first 0.0001 nohead"),
            std::string::npos);
  EXPECT_NE(s.find(" '120 Hz' at first 1,"), std::string::npos);
}

TEST(GnuplotScript, MapsLinesToFigures) {
  std::vector<ScriptFigureLines> lines;
  const std::string s = GnuplotScript({Psd("a"), Psd("b")}, "out", {}, &lines);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1].first_line, lines[0].last_line + 1);
  // The line gnuplot would report for b's first data block lies in b's range.
  int line = 1, found = 0;
  std::size_t pos = 0;
  while (true) {
    const std::size_t nl = s.find('\n', pos);
    if (nl == std::string::npos) break;
    if (s.compare(pos, 7, "$d1_0_0") == 0) found = line;
    pos = nl + 1;
    ++line;
  }
  EXPECT_GE(found, lines[1].first_line);
  EXPECT_LE(found, lines[1].last_line);
}

TEST(GnuplotScript, PlacesTheLegend) {
  Figure f = Psd("a");
  f.legend_position = "bottom left";
  EXPECT_NE(GnuplotScript({f}, "out", {}).find("set key bottom left"), std::string::npos);
  f.legend_position = "below";
  EXPECT_NE(GnuplotScript({f}, "out", {}).find("set key below"), std::string::npos);
  f.legend = false;
  EXPECT_NE(GnuplotScript({f}, "out", {}).find("unset key"), std::string::npos);
}

// A grid of three PSD panels sharing their axes, as the report draws one per sensor.
Figure Grid() {
  Figure g;
  g.name = "grid";
  g.title = "study: PSD per sensor";
  g.caption = "PSD of three sensors & their tones";
  g.columns = 2;
  g.shared_axes = true;
  for (int i = 0; i < 3; ++i) {
    FigurePanel p = Psd("p");
    p.title = "sensor " + std::to_string(i + 1);
    p.x.log = true;
    p.series[0].x = {1, 10, 1000};
    p.series[0].y = {1e-6, 1e-5 * (i + 1), 1e-4};
    p.series[1].x = {1, 10, 1000};
    p.series[1].y = {1e-7, 1e-6, 1e-5};
    p.markers = {{MarkerLine::Orientation::kVertical, 120.0, "120 Hz"}};
    g.panels.push_back(p);
  }
  return g;
}

TEST(GnuplotScript, DrawsAGridWithOnePanelPerEntry) {
  const std::string s = GnuplotScript({Grid()}, "out", {});
  // Once per terminal: a 2 x 2 layout (3 panels), the grid's title above.
  EXPECT_EQ(Count(s, "set multiplot layout 2,2 margins"), 2);
  EXPECT_NE(s.find("title 'study: PSD per sensor'"), std::string::npos);
  EXPECT_EQ(Count(s, "unset multiplot"), 2);
  // Each panel's data block and plot; each panel titled with its sensor.
  EXPECT_EQ(Count(s, " << EOD\n"), 6);
  EXPECT_EQ(Count(s, "\nplot $d0_2_0"), 2);
  for (int i = 1; i <= 3; ++i)
    EXPECT_EQ(Count(s, "'sensor " + std::to_string(i) + "' at graph"), 2) << i;
  // One legend for the grid (the first panel's), and one axis label each for all panels.
  EXPECT_EQ(Count(s, "'before' at screen"), 2);
  EXPECT_EQ(Count(s, "'after' at screen"), 2);
  EXPECT_EQ(Count(s, "'Frequency [Hz]' at screen"), 2);
  EXPECT_EQ(s.find("set xlabel"), std::string::npos);
}

TEST(GnuplotScript, SharedGridPanelsHaveOneRangeSpanningEveryPanel) {
  const std::string s = GnuplotScript({Grid()}, "out", {});
  // y data 1e-7 .. 3e-5 (panel 3 has 1e-4): every panel gets the decades 1e-7 .. 1e-4.
  EXPECT_EQ(Count(s, "set yrange [1e-07:0.0001]"), 6);
  // Frequencies 1 .. 1000 Hz span the 120 Hz tone line, drawn in every panel.
  EXPECT_EQ(Count(s, "set xrange [1:1000]"), 6);
  EXPECT_EQ(Count(s, "from first 120, graph 0"), 6);
}

TEST(GnuplotScript, LabelsTicksInEngineeringNotation) {
  const std::string s = GnuplotScript({Grid(), Psd("lin")}, "out", {});
  EXPECT_NE(s.find("'100 n' 1e-07"), std::string::npos);
  EXPECT_NE(s.find("'10 \u00b5' 1e-05"), std::string::npos);
  // No tick label in exponent notation anywhere.
  static const std::regex kExponentLabel("'[-0-9.]+e[-+]?[0-9]+'");
  EXPECT_FALSE(std::regex_search(s, kExponentLabel));
}

TEST(GnuplotScript, StartsBarChartsAtZero) {
  Figure f;
  f.name = "bars";
  f.x = Ax("Run", "1");
  f.y = Ax("Reduction", "dB");
  f.series.push_back({{1, 2, 3}, {45.0, 48.0, 52.0}, "attenuation", SeriesStyle::kBars, 0});
  const std::string s = GnuplotScript({f}, "out", {});
  EXPECT_NE(s.find("set yrange [0:"), std::string::npos) << s;
  EXPECT_NE(s.find("'0' 0"), std::string::npos);
  // The same values as points keep an axis around the data.
  f.series[0].style = SeriesStyle::kPoints;
  EXPECT_EQ(GnuplotScript({f}, "out", {}).find("set yrange [0:"), std::string::npos);
}

TEST(GnuplotScript, SizesFiguresFromWidthAndFont) {
  GnuplotOptions o;  // defaults: one paper column, 8 pt
  const std::string s = GnuplotScript({Psd("a")}, "out", o);
  EXPECT_NE(s.find("set terminal pdfcairo size 3.5in,2.17in noenhanced font 'Helvetica,8'"),
            std::string::npos)
      << s;
  // The SVG at 96 px per inch with text of the same physical size (8 pt = 10.67 px).
  EXPECT_NE(s.find("set terminal svg size 336,208 dynamic noenhanced font 'Helvetica,10.67'"),
            std::string::npos);
  o.width_in = 7.16;
  o.font_pt = 9;
  EXPECT_NE(GnuplotScript({Psd("a")}, "out", o).find("size 7.16in,"), std::string::npos);
  // A grid grows with its rows.
  EXPECT_GT(FigureSizeOf(Grid(), {}).height_in, FigureSizeOf(Psd("a"), {}).height_in);
  o.font_pt = 2;
  EXPECT_THROW(GnuplotScript({Psd("a")}, "out", o), Error);
}

TEST(LightenSvg, PutsTheCaptionInTheTitleAndShortensCoordinates) {
  const std::string svg =
      "<svg viewBox='0 0 10 10'>\n<title>Gnuplot</title>\n<g id=\"c\">\n"
      "<path d='M122.58,26.24 L160.52,26.24'/>\n<text x=\"1.25\">0.25</text></g></svg>\n";
  const std::string out = LightenSvg(svg, "PSD of y_1 & y_2 <before>");
  EXPECT_NE(out.find("<title>PSD of y_1 &amp; y_2 &lt;before&gt;</title>"), std::string::npos);
  EXPECT_EQ(out.find("Gnuplot"), std::string::npos);
  EXPECT_NE(out.find("d='M122.5,26.2 L160.5,26.2'"), std::string::npos) << out;
  // Outside path data nothing changes.
  EXPECT_NE(out.find("<text x=\"1.25\">0.25</text>"), std::string::npos);
}

TEST(GnuplotScript, RejectsInvalidFigure) {
  Figure f = Psd("a");
  f.x.unit.clear();
  EXPECT_THROW(GnuplotScript({f}, "out", {}), Error);
}

TEST(FindGnuplot, NamesThePackageWhenMissing) {
  GnuplotOptions o;
  o.executable = "vibiso-no-such-gnuplot";
  ExpectErrorNaming([&] { FindGnuplot(o); }, ErrorKind::kOutput, "gnuplot-nox");
}

TEST(RenderFigures, NamesTheFigureGnuplotFailedOn) {
  ScratchDir dir;
  std::vector<ScriptFigureLines> lines;
  GnuplotScript({Psd("first"), Psd("second")}, dir.path().string(), {}, &lines);
  GnuplotOptions o;
  o.executable =
      WriteFakeGnuplot(dir, "echo '\"figures.gp\" line " + std::to_string(lines[1].first_line + 2) +
                                ": invalid command' >&2; exit 1");
  ExpectErrorNaming(
      [&] {
        RenderFigures({Psd("first"), Psd("second")}, dir.path().string(), dir.path().string(), o);
      },
      ErrorKind::kOutput, "figure 'second'", "invalid command");
}

TEST(RenderFigures, ReportsAFigureGnuplotDidNotWrite) {
  ScratchDir dir;
  GnuplotOptions o;
  o.executable = WriteFakeGnuplot(dir, "exit 0");
  EXPECT_THROW(RenderFigures({Psd("a")}, dir.path().string(), dir.path().string(), o), Error);
}

TEST(RenderFigures, DrawsAGridWithRealGnuplot) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox)";
  ScratchDir dir;
  RenderFigures({Grid()}, dir.path().string(), dir.path().string(), {});
  std::ifstream svg(dir.File("grid.svg"));
  std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  for (int i = 1; i <= 3; ++i) EXPECT_GE(Count(text, ">sensor " + std::to_string(i) + "<"), 1) << i;
  EXPECT_NE(text.find("<title>PSD of three sensors &amp; their tones</title>"), std::string::npos);
  EXPECT_EQ(text.find("e-0"), std::string::npos);  // no exponent tick labels (nor coordinates)
  EXPECT_NE(text.find(">10 \u00b5<"), std::string::npos);
}

TEST(RenderFigures, WritesSvgAndPdfWithRealGnuplot) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox)";
  ScratchDir dir;
  RenderFigures({Psd("a"), Psd("b")}, dir.path().string(), dir.path().string(), {});
  for (const char* f : {"a.svg", "a.pdf", "b.svg", "b.pdf"})
    EXPECT_GT(std::filesystem::file_size(dir.File(f)), 100u) << f;
  std::ifstream svg(dir.File("a.svg"));
  std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("120 Hz"), std::string::npos);
  // The browser's tooltip is the caption, not "Gnuplot".
  EXPECT_NE(text.find("<title>test</title>"), std::string::npos);
  EXPECT_EQ(text.find("<title>Gnuplot</title>"), std::string::npos);
  // The script and its log are removed after a successful run.
  EXPECT_FALSE(std::filesystem::exists(dir.File("figures.gp")));
}

}  // namespace
}  // namespace vibiso
