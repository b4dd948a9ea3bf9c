// The section of a model file (docs/report.md, "Identified model"): the evidence a user judges
// the model by (FRF with coherence, free run, fit vs order, residual whiteness) and the modes
// table's pole radius, built from a model file written by identify.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "report/report_test_util.h"
#include "test_util.h"
#include "vibiso/core/format.h"
#include "vibiso/files/model_file.h"
#include "vibiso/files/scenario_file.h"
#include "vibiso/ident/identify.h"
#include "vibiso/report/report_inputs.h"
#include "vibiso/report/report_sections.h"
#include "vibiso/scenario/simulate_scenario.h"

namespace vibiso {
namespace {

using testing::HaveGnuplot;
using testing::ScratchDir;

// The table keeps |z| and the residue as doubles; they come from the same float64 values.
constexpr double kSameValueTol = 0.0;
constexpr double kNaNForTest = std::numeric_limits<double>::quiet_NaN();

// A clear box (order chosen by --order auto) of the random-mimo-small log (2 x 2, white
// excitation, a 50 Hz tone), written and read back as the
// report reads it.
struct WrittenModel {
  ScratchDir dir;
  std::string path;
  ModelFile file;
  ModelInput input;
};

const WrittenModel& ClearBoxModel() {
  static WrittenModel model;
  static const bool written = [] {
    WrittenModel* m = &model;
    const Log log =
        SimulateScenario(ResolveBuiltinScenario("uqp-120hz", {{"duration_s=3", "test duration"}}));
    IdentifyOptions o;
    o.automatic_order = true;
    o.max_order = 10;
    const IdentifyResult r = Identify(log, o);
    m->path = m->dir.File("uqp.h5");
    WriteModelFile(r, m->path, Provenance{});
    m->file = ReadModelFile(m->path);
    m->input = ReadModelInput(m->path);
    return true;
  }();
  (void)written;
  return model;
}

ReportContent ContentOf(const ModelInput& in, FigureSet set = FigureSet::kAll) {
  ReportInputs inputs;
  inputs.models.push_back({"uqp", in});
  inputs.provenance.push_back(in.file);
  ReportContentOptions o;
  o.figure_set = set;
  return BuildReportContent(inputs, o);
}

const Figure* FindFigure(const ReportContent& c, const std::string& name) {
  for (const Figure& f : c.figures)
    if (f.name == name) return &f;
  return nullptr;
}

const Table* FindTable(const ReportContent& c, const std::string& name) {
  for (const Table& t : c.tables)
    if (t.name == name) return &t;
  return nullptr;
}

std::size_t Column(const Table& t, const std::string& header) {
  for (std::size_t i = 0; i < t.columns.size(); ++i)
    if (t.columns[i].header == header) return i;
  ADD_FAILURE() << t.name << " has no column " << header;
  return 0;
}

TEST(ModelSection, ModesTableGivesThePoleRadiusAndTheResidueApart) {
  const WrittenModel& w = ClearBoxModel();
  const ReportContent c = ContentOf(w.input);
  const Table* t = FindTable(c, "uqp-modes");
  ASSERT_NE(t, nullptr);
  const std::size_t z = Column(*t, "|z|"), res = Column(*t, "mode magnitude |Omega||Gamma|"),
                    fr = Column(*t, "frequency");
  // Every mode of the file with Im z >= 0, in the table's frequency order.
  std::vector<const Mode*> modes;
  for (const Mode& m : w.file.modes)
    if (m.z.imag() >= 0) modes.push_back(&m);
  std::stable_sort(modes.begin(), modes.end(),
                   [](const Mode* a, const Mode* b) { return a->frequency_hz < b->frequency_hz; });
  ASSERT_EQ(t->rows.size(), modes.size());
  bool differ = false;
  for (std::size_t i = 0; i < modes.size(); ++i) {
    EXPECT_EQ(t->rows[i][fr].number, modes[i]->frequency_hz);
    EXPECT_NEAR(t->rows[i][z].number, std::hypot(modes[i]->z.real(), modes[i]->z.imag()),
                kSameValueTol);
    EXPECT_EQ(t->rows[i][res].number, modes[i]->magnitude);
    EXPECT_LE(t->rows[i][z].number, 1.0);  // a stable identified model: every pole inside
    differ = differ || t->rows[i][z].number != t->rows[i][res].number;
  }
  EXPECT_TRUE(differ) << "the residue column repeats |z|";
}

TEST(ModelSection, ShowsFrfCoherenceFreeRunOrdersAndWhiteness) {
  const WrittenModel& w = ClearBoxModel();
  ASSERT_TRUE(w.input.evidence.has_value());
  ASSERT_TRUE(w.input.order_selection.has_value());
  const ReportContent c = ContentOf(w.input);
  const std::string pair = Slug(w.input.output_names[0] + "<-" + w.input.input_names[0]);
  const Figure* frf = FindFigure(c, "uqp-frf-" + pair);
  ASSERT_NE(frf, nullptr);
  ASSERT_EQ(frf->series.size(), 3u);  // measured H1 behind the corrupted and disturbance-free ARX
  EXPECT_EQ(frf->series[0].label, "measured H1");
  EXPECT_EQ(frf->series[0].y.size(),
            static_cast<std::size_t>(w.file.evidence->frf->frequency_hz.size()));
  EXPECT_DOUBLE_EQ(frf->series[0].y[5], std::abs(w.file.evidence->frf->measured(5, 0)));
  ASSERT_NE(FindFigure(c, "uqp-coherence"), nullptr);

  const Figure* run = FindFigure(c, "uqp-free-run-" + Slug(w.input.output_names[0]));
  ASSERT_NE(run, nullptr);
  const FreeRunEvidence& fr = w.file.evidence->free_run;
  EXPECT_NE(run->caption.find("fit " + ShortNumber(fr.fit_pct(0), 4) + " %"), std::string::npos)
      << run->caption;
  // The whole part as its min/max envelope: at most 1000 points, the extremes kept.
  EXPECT_LE(run->series[1].y.size(), 1000u);
  EXPECT_EQ(*std::max_element(run->series[1].y.begin(), run->series[1].y.end()),
            fr.predicted.col(0).maxCoeff());

  const Table* orders = FindTable(c, "uqp-orders");
  ASSERT_NE(orders, nullptr);
  EXPECT_EQ(orders->rows.size(), w.file.order_selection->candidates.size());
  const Figure* of = FindFigure(c, "uqp-order-fit");
  ASSERT_NE(of, nullptr);
  ASSERT_EQ(of->markers.size(), 1u);
  EXPECT_EQ(of->markers[0].value, w.file.order_selection->chosen);

  const Figure* white = FindFigure(c, "uqp-whiteness");
  ASSERT_NE(white, nullptr);
  EXPECT_EQ(white->series.size(),
            w.input.output_names.size() < 6 ? w.input.output_names.size() : 6u);
  EXPECT_EQ(white->markers[0].value, w.file.evidence->whiteness.band);
  for (const Figure& f : c.figures) EXPECT_NO_THROW(f.Check()) << f.name;
}

TEST(ModelSection, SummaryDrawsFrfAndFreeRunAsOnePanelPerChannel) {
  const WrittenModel& w = ClearBoxModel();
  const ReportContent c = ContentOf(w.input, FigureSet::kSummary);
  const Figure* frf = FindFigure(c, "uqp-frf");
  ASSERT_NE(frf, nullptr);
  const std::size_t pairs =
      std::min<std::size_t>(4, w.input.output_names.size() * w.input.input_names.size());
  ASSERT_EQ(frf->panels.size(), pairs);
  EXPECT_EQ(frf->panels[0].title, w.input.output_names[0] + "<-" + w.input.input_names[0]);
  EXPECT_TRUE(frf->series.empty());
  // Thinned for a log axis: fewer points than bins, the first bin above 0 Hz kept.
  EXPECT_LT(frf->panels[0].series[0].x.size(),
            static_cast<std::size_t>(w.file.evidence->frf->frequency_hz.size()));
  EXPECT_GT(frf->panels[0].series[0].x.front(), 0.0);
  const Figure* run = FindFigure(c, "uqp-free-run");
  ASSERT_NE(run, nullptr);
  EXPECT_EQ(run->panels.size(), std::min<std::size_t>(4, w.input.output_names.size()));
  for (const Figure& f : c.figures) {
    EXPECT_EQ(f.name.find("uqp-frf-"), std::string::npos) << f.name;
    EXPECT_NO_THROW(f.Check()) << f.name;
  }
}

TEST(ModelSection, AFileWithoutEvidenceKeepsTheModesAlone) {
  ModelInput in = ClearBoxModel().input;
  in.evidence.reset();
  in.order_selection.reset();
  const ReportContent c = ContentOf(in);
  EXPECT_NE(FindTable(c, "uqp-modes"), nullptr);
  EXPECT_EQ(FindFigure(c, "uqp-coherence"), nullptr);
  EXPECT_EQ(FindFigure(c, "uqp-whiteness"), nullptr);
  EXPECT_EQ(FindTable(c, "uqp-orders"), nullptr);
}

TEST(ModelSection, SaysWhyWhenTheMeasuredFrfIsUndefined) {
  // Inputs that are shifted copies of one PRBS make S_uu singular: H1 is NaN above 0 Hz.
  ModelInput in = ClearBoxModel().input;
  FrfEvidence& e = *in.evidence->frf;
  e.measured.bottomRows(e.measured.rows() - 1).setConstant({kNaNForTest, kNaNForTest});
  const ReportContent c = ContentOf(in);
  for (const Figure& f : c.figures) EXPECT_EQ(f.name.find("uqp-frf-"), std::string::npos);
  EXPECT_EQ(FindFigure(c, "uqp-coherence"), nullptr);
  bool said = false;
  for (const ReportBlock& b : c.doc.blocks)
    said = said || b.text.find("H1 estimate (evidence/frf) is undefined") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_NE(FindFigure(c, "uqp-whiteness"), nullptr);
}

TEST(ModelSection, GnuplotDrawsEveryModelFigure) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox)";
  const ReportContent c = ContentOf(ClearBoxModel().input, FigureSet::kSummary);
  ScratchDir dir;
  RenderFigures(c.figures, dir.path().string(), dir.path().string(), {});
  for (const Figure& f : c.figures)
    EXPECT_GT(std::filesystem::file_size(dir.File(f.name + ".svg")), 100u) << f.name;
}

}  // namespace
}  // namespace vibiso
