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
  EXPECT_EQ(Count(s, "replot"), 2);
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
  EXPECT_NE(s.find("set label '120 Hz'"), std::string::npos);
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
    if (s.compare(pos, 5, "$d1_0") == 0) found = line;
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
  // The script and its log are removed after a successful run.
  EXPECT_FALSE(std::filesystem::exists(dir.File("figures.gp")));
}

}  // namespace
}  // namespace vibiso
