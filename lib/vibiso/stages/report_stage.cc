#include "vibiso/stages/report_stage.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/progress.h"
#include "vibiso/core/version.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/report/report_html.h"
#include "vibiso/report/report_inputs.h"
#include "vibiso/report/report_sections.h"
#include "vibiso/report/report_tables.h"

namespace vibiso {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw OutputError(path.string() + ": cannot write");
}

// Unique file stems for the inputs and the things made from them.
class NameSet {
 public:
  std::string Unique(const std::string& base) {
    std::string name = Slug(base);
    for (int k = 2; used_.count(name); ++k) name = Slug(base) + "-" + std::to_string(k);
    used_.insert(name);
    return name;
  }

 private:
  std::set<std::string> used_;
};

// ---------------------------------------------------------------------------------------------
// The output folder.

std::string StripSlashes(std::string s) {
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

void CheckOutputDir(const std::string& out, const std::vector<std::string>& inputs) {
  if (out.empty()) throw UsageError("-o DIR: the report folder to write is required");
  const fs::path p(out);
  const std::string leaf = p.filename().string();
  if (leaf.empty() || leaf == "." || leaf == ".." || out == "/")
    throw OutputError(out + ": give the report folder by name (e.g. reports/study), not . or ..");
  fs::path parent = p.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::exists(parent, ec))
    throw OutputError(out + ": output directory " + parent.string() + " does not exist");
  if (!fs::is_directory(parent, ec))
    throw OutputError(out + ": " + parent.string() + " is not a directory");
  if (::access(parent.c_str(), W_OK) != 0)
    throw OutputError(out + ": output directory " + parent.string() + " is not writable");
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec))
      throw OutputError(out + ": exists and is not a directory (the report is a folder)");
    const bool empty = fs::is_empty(p, ec);
    if (!empty && !fs::exists(p / "index.html", ec))
      throw OutputError(out +
                        ": exists and is neither empty nor an earlier report (no "
                        "index.html); refusing to replace it");
    const std::string root = fs::weakly_canonical(p, ec).string() + "/";
    for (const std::string& in : inputs) {
      const std::string c = fs::weakly_canonical(in, ec).string();
      if (c.compare(0, root.size(), root) == 0)
        throw OutputError(out + ": holds the input " + in +
                          ", which replacing the folder would delete");
    }
  }
}

// The temporary folder beside the target; removed unless committed.
class TempFolder {
 public:
  explicit TempFolder(const std::string& target) : target_(target) {
    static std::atomic<int> counter{0};
    for (int tries = 0; tries < 100; ++tries) {
      path_ = target + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
      std::error_code ec;
      if (fs::create_directory(path_, ec)) return;
      if (ec && ec != std::errc::file_exists)
        throw OutputError(target + ": cannot create the temporary folder " + path_ + ": " +
                          ec.message());
    }
    throw OutputError(target + ": cannot find a free temporary folder name beside it");
  }
  ~TempFolder() {
    if (!committed_) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::string& path() const { return path_; }

  // Moves an existing target aside, renames the temporary onto it, then removes the old one.
  void Commit() {
    std::error_code ec;
    if (fs::exists(target_, ec)) {
      const std::string old = target_ + ".old." + std::to_string(::getpid());
      fs::remove_all(old, ec);
      fs::rename(target_, old, ec);
      if (ec)
        throw OutputError(target_ + ": cannot move the earlier report aside: " + ec.message());
      fs::rename(path_, target_, ec);
      if (ec) {
        std::error_code back;
        fs::rename(old, target_, back);
        throw OutputError(target_ + ": cannot rename the new report into place: " + ec.message());
      }
      committed_ = true;
      fs::remove_all(old, ec);
      return;
    }
    fs::rename(path_, target_, ec);
    if (ec)
      throw OutputError(target_ + ": cannot rename the new report into place: " + ec.message());
    committed_ = true;
  }

 private:
  std::string target_, path_;
  bool committed_ = false;
};

// Phase lines, like core/progress.h: only for a person at a terminal, so batch logs stay clean
// and a failure is one line.
void Say(const ReportRequest& q, const std::string& line) {
  if (q.progress && Progress::StderrIsTerminal())
    std::fprintf(stderr, "report: %s\n", line.c_str());
}

}  // namespace

ReportSummary RunReport(const ReportRequest& q) {
  if (q.inputs.empty() && !q.table1 && !q.hatonen2007)
    throw UsageError(
        "report: no input files (give replay, model or ff files, --table1 or --hatonen2007)");
  if (q.max_run_figures < 0) throw UsageError("--max-run-figures: expected a count >= 0");
  if (q.max_points < 16) throw UsageError("--max-points: expected at least 16 points per curve");
  if (q.max_psd_sensors < 0) throw UsageError("--max-psd-sensors: expected a count >= 0");
  if (!(q.gnuplot.width_in >= 1.0 && q.gnuplot.width_in <= 20.0))
    throw UsageError("--figure-width " + ShortNumber(q.gnuplot.width_in, 4) +
                     ": expected 1 to 20 inches (3.5 = one paper column, 7.16 = two)");
  if (!(q.gnuplot.font_pt >= 5.0 && q.gnuplot.font_pt <= 24.0))
    throw UsageError("--font-size " + ShortNumber(q.gnuplot.font_pt, 4) +
                     ": expected 5 to 24 points");
  const std::string out = StripSlashes(q.output);
  // What a killed earlier report to the same folder left: its earlier report moved aside
  // (restored when the folder itself is missing, so it is never lost) and its temporary folder.
  // First, so the checks below see the restored folder.
  if (!out.empty()) {
    RecoverStaleEarlierOutputs(out);
    RemoveStaleTemporaries(out);
  }
  CheckOutputDir(out, q.inputs);

  // Dispatch by schema first, so a bad input fails before any work.
  std::vector<ReportInputKind> kinds;
  for (const std::string& path : q.inputs) kinds.push_back(ClassifyReportInput(path));
  int replays = 0;
  for (ReportInputKind k : kinds) replays += k == ReportInputKind::kReplay;
  const int detailed = std::min(replays, q.max_run_figures);
  Say(q, "reading " + std::to_string(q.inputs.size()) + " input(s)");

  NameSet names;
  ReportInputs in;
  for (const char* reserved :
       {"attenuation", "attenuation-per-run", "inputs", "table1", "hatonen-eq20", "hatonen-table1"})
    names.Unique(reserved);
  for (std::size_t i = 0; i < q.inputs.size(); ++i) {
    const std::string& path = q.inputs[i];
    const std::string name = names.Unique(fs::path(path).stem().string());
    switch (kinds[i]) {
      case ReportInputKind::kReplay: {
        const bool series = static_cast<int>(in.runs.size()) < detailed;
        in.runs.push_back({name, ReadReplayInput(path, series)});
        in.provenance.push_back(in.runs.back().in.file);
        break;
      }
      case ReportInputKind::kModel:
        in.models.push_back({name, ReadModelInput(path)});
        in.provenance.push_back(in.models.back().in.file);
        break;
      case ReportInputKind::kFeedforward:
        in.designs.push_back({name, ReadFeedforwardInput(path)});
        in.provenance.push_back(in.designs.back().in.file);
        break;
    }
  }

  ReportContentOptions co;
  co.title = q.title;
  co.command_line = q.command_line;
  co.created_utc = h5::NowUtc();
  co.table1 = q.table1;
  co.hatonen2007 = q.hatonen2007;
  co.max_run_figures = q.max_run_figures;
  co.max_points = q.max_points;
  co.max_psd_sensors = q.max_psd_sensors;
  co.report_dir = out;
  co.figure_set = q.figures;
  const ReportContent b = BuildReportContent(in, co);

  // Write everything into the temporary folder, then swap it into place.
  TempFolder tmp(out);
  const fs::path root = fs::absolute(tmp.path());
  fs::create_directory(root / "figures");
  fs::create_directory(root / "tables");
  for (const Table& t : b.tables) {
    WriteText(root / "tables" / (t.name + ".csv"), ToCsv(t));
    WriteText(root / "tables" / (t.name + ".tex"), ToBooktabs(t));
  }
  GnuplotOptions go = q.gnuplot;
  go.svg = true;
  go.pdf = q.pdf;
  Say(q, "drawing " + std::to_string(b.figures.size()) + " figure(s) with gnuplot");
  RenderFigures(b.figures, (root / "figures").string(), root.string(), go);
  // On screen a figure is shown 1.25 times its paper size: its 8 pt text then reads at 0.8 of
  // the page's body text, as it does beside a paper's 10 pt; narrower screens scale it down.
  constexpr double kScreenScale = 1.25;
  std::map<std::string, FigureImage> images;
  for (const Figure& f : b.figures) {
    const FigureSize z = FigureSizeOf(f, go);
    images[f.name] = {static_cast<int>(std::lround(kScreenScale * z.WidthPx())),
                      static_cast<int>(std::lround(kScreenScale * z.HeightPx()))};
  }
  WriteText(root / "index.html", RenderHtml(b.doc, images, q.pdf));
  WriteText(root / "report.md", RenderMarkdown(b.doc, true, q.pdf));

  ReportSummary s;
  s.output = out;
  s.title = b.doc.title;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) s.files.push_back(fs::relative(e.path(), root).string());
  }
  std::sort(s.files.begin(), s.files.end());
  tmp.Commit();
  for (const Figure& f : b.figures) s.figures.push_back(f.name);
  for (const Table& t : b.tables) s.tables.push_back(t.name);
  for (const InputProvenance& p : in.provenance)
    s.inputs.push_back({p.path, p.sha256, p.schema, p.method});
  s.runs = replays;
  s.runs_with_figures = detailed;
  if (replays > detailed)
    s.notes.push_back("per-run figures for the first " + std::to_string(detailed) + " of " +
                      std::to_string(replays) + " runs (--max-run-figures)");
  return s;
}

std::string ReportSummary::BriefReport() const {
  std::ostringstream o;
  o << "report '" << title << "': " << inputs.size() << " input(s), " << runs << " run(s) ("
    << runs_with_figures << " with per-run figures), " << figures.size() << " figure(s), "
    << tables.size() << " table(s), " << files.size() << " file(s)\n";
  for (const auto& n : notes) o << "note: " << n << "\n";
  return o.str();
}

json ReportSummary::ToJson() const {
  json j;
  j["output"] = output;
  j["title"] = title;
  j["files"] = files;
  j["figures"] = figures;
  j["tables"] = tables;
  json in = json::array();
  for (const Input& i : inputs)
    in.push_back(
        {{"path", i.path}, {"sha256", i.sha256}, {"schema", i.schema}, {"method", i.method}});
  j["inputs"] = in;
  j["runs"] = runs;
  j["runs_with_figures"] = runs_with_figures;
  j["vibiso_version"] = kVersion;
  j["notes"] = notes;
  return j;
}

}  // namespace vibiso
