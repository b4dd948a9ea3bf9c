#include "vibiso/report/report_sections.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "vibiso/control/lq/lq_table1.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/version.h"
#include "vibiso/dsp/welch.h"
#include "vibiso/report/section_builder.h"

namespace vibiso {
namespace {

using report_internal::Builder;
using report_internal::Comparison;
using report_internal::FeedforwardSection;
using report_internal::Get;
using report_internal::Hz;
using report_internal::ModelSection;
using report_internal::Or;
using report_internal::Run;
using report_internal::RunFigures;
using report_internal::RunTables;
using report_internal::Table1Section;

// ---------------------------------------------------------------------------------------------
// Provenance.

void ProvenanceSection(const std::vector<InputProvenance>& inputs, const ReportContentOptions& q,
                       Builder& b) {
  b.Heading("Provenance");
  Table t;
  t.name = "inputs";
  t.caption =
      "The report's inputs: schema, method, SHA-256 of the file's bytes (sha256sum), and "
      "the vibiso that wrote each one.";
  t.columns = {{"file", "", 0},    {"schema", "", 0},         {"method", "", 0},
               {"SHA-256", "", 0}, {"vibiso version", "", 0}, {"created (UTC)", "", 0}};
  // The hash is 64 characters: a paper column takes it in CSV only.
  t.columns[3].tex = false;
  t.tex_key_columns = 1;
  if (!q.report_dir.empty()) t.notes.push_back("Paths are relative to the report's folder.");
  for (const InputProvenance& p : inputs) {
    t.rows.push_back({TableCell::Text(b.Path(p.path)),
                      TableCell::Text(p.schema + " v" + std::to_string(p.schema_version)),
                      TableCell::Text(p.method), TableCell::Text(p.sha256),
                      TableCell::Text(Or(p.provenance.vibiso_version, "unknown")),
                      TableCell::Text(Or(p.provenance.created_utc, "unknown"))});
  }
  if (!t.rows.empty()) b.Add(std::move(t));
  for (const InputProvenance& p : inputs) {
    b.Heading(b.Path(p.path), 3);
    b.Code(Or(p.provenance.command_line, "(no command line recorded)"));
    std::vector<std::string> items;
    for (const auto& i : p.provenance.inputs)
      items.push_back("input " +
                      (std::filesystem::path(i.path).is_absolute() ? b.Path(i.path) : i.path) +
                      "  sha256 " + i.sha256);
    if (items.empty()) items.push_back("no inputs recorded");
    b.List(items);
  }
  b.Heading("This report", 3);
  b.Para("Written by vibiso " + std::string(kVersion) + " at " + q.created_utc + " with:");
  b.Code(Or(q.command_line, "(library call)"));
}

}  // namespace

std::string ShownPath(const std::string& path, const std::string& report_dir) {
  namespace fs = std::filesystem;
  if (report_dir.empty() || path.empty()) return path;
  std::error_code ec;
  const fs::path file = fs::absolute(path, ec).lexically_normal();
  if (ec) return path;
  const fs::path dir = fs::absolute(report_dir, ec).lexically_normal();
  if (ec) return path;
  const fs::path rel = file.lexically_relative(dir);
  return rel.empty() ? path : rel.generic_string();
}

std::string ToString(FigureSet set) { return set == FigureSet::kAll ? "all" : "summary"; }

FigureSet FigureSetFromString(const std::string& text) {
  if (text == "summary") return FigureSet::kSummary;
  if (text == "all") return FigureSet::kAll;
  throw UsageError("--figures '" + text + "': expected summary or all");
}

ReportContent BuildReportContent(const ReportInputs& in, const ReportContentOptions& q) {
  const int replays = static_cast<int>(in.runs.size());
  int detailed = 0;
  for (const Run& r : in.runs) detailed += r.in.series.has_value();
  Builder b;
  b.report_dir = q.report_dir;
  b.doc.title = q.title.empty() ? "vibiso report" : q.title;
  b.doc.generated = "Generated " + q.created_utc + " by vibiso " + kVersion + " from " +
                    std::to_string(in.provenance.size()) + " input file(s).";
  {
    b.Heading("Overview");
    std::vector<std::string> items;
    for (const Run& r : in.runs)
      items.push_back("run " + r.name + ": " + b.Path(r.in.file.path) + " (replay, method " +
                      r.in.file.method + ", status " + r.in.status + ", attenuation " +
                      ShortNumber(Get(r.in.metrics, "attenuation_db"), 4) + " dB)");
    for (const auto& [name, m] : in.models)
      items.push_back("model " + name + ": " + b.Path(m.file.path) + " (method " + m.file.method +
                      ")");
    for (const auto& [name, f] : in.designs)
      items.push_back("design " + name + ": " + b.Path(f.file.path) + " (method " + f.file.method +
                      ")");
    if (q.table1) items.push_back("Table I of Hampton et al. 1992 (--table1)");
    if (q.hatonen2007)
      items.push_back("Hatonen et al. 2007: eq. 20's poles and Table 1 (--hatonen2007)");
    b.List(items);
    if (replays > detailed) {
      b.Para("Per-run figures and tables are shown for the first " + std::to_string(detailed) +
             " of the " + std::to_string(replays) + " runs (--max-run-figures " +
             std::to_string(q.max_run_figures) +
             "); the attenuation table and the summary plot "
             "cover every run.");
    }
  }
  if (!in.runs.empty()) {
    b.Heading(in.runs.size() == 1 ? "Attenuation" : "Comparison of runs");
    Comparison(in.runs, q.title, b);
  }
  for (const Run& r : in.runs) {
    if (!r.in.series) continue;
    b.Heading("Run " + r.name);
    // The plant string says what it is ("true plant (log.h5 /truth/plant)", "identified
    // (okid, model.h5)"): it follows a colon, not the word "plant" again.
    b.Para("File " + b.Path(r.in.file.path) + ": method " + r.in.file.method + ", status " +
           r.in.status + ", " + std::to_string(r.in.samples) + " samples at " +
           ShortNumber(r.in.fs, 6) + " Hz (" +
           ShortNumber(static_cast<double>(r.in.samples) / r.in.fs, 4) +
           " s); plant in the loop: " + b.Paths(Or(r.in.plant, "not recorded")) + ".");
    if (!r.in.controller.empty()) b.Code(r.in.controller);
    std::vector<std::string> notes;
    for (const std::string& n : r.in.notes) notes.push_back("note: " + n);
    b.List(notes);
    RunTables(r, b);
    RunFigures(r, q, b);
  }
  for (const auto& [name, m] : in.models) ModelSection(name, m, q.figure_set == FigureSet::kAll, b);
  for (const auto& [name, f] : in.designs) FeedforwardSection(name, f, b);
  if (q.table1) Table1Section(b);
  if (q.hatonen2007) HatonenSection(in.designs, in.runs, b);
  ProvenanceSection(in.provenance, q, b);
  return {std::move(b.doc), std::move(b.figures), std::move(b.tables)};
}

}  // namespace vibiso
