// vibiso report: a report folder (HTML, Markdown, SVG/PDF figures, CSV/TeX tables) from replay,
// model and feedforward files.
//   vibiso report FILE.h5 [FILE.h5 ...] [--title T] [--figures summary|all] [--figure-width IN]
//                 [--font-size PT] [--no-pdf] [--table1] [--hatonen2007] -o DIR
// Binds flags to ReportRequest and calls RunReport (lib/vibiso/stages/report_stage.h).
#include <memory>
#include <string>

#include "cli.h"
#include "vibiso/stages/report_stage.h"

namespace vibiso::cli {
namespace {

struct ReportFlags {
  ReportRequest request;
  bool no_pdf = false;
  std::string figures = "summary";
};

void Run(ReportFlags& f, const GlobalFlags& g) {
  ReportRequest& q = f.request;
  q.pdf = !f.no_pdf;
  q.figures = FigureSetFromString(f.figures);
  q.command_line = g.command_line;
  q.progress = !g.quiet && !g.json;
  PrintSummary(RunReport(q), g, q.output);
}

}  // namespace

void RegisterReport(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<ReportFlags>(
      app, flags, "report",
      "Write a report folder (HTML, Markdown, figures, tables) from replay, model and "
      "feedforward files",
      &Run);
  sub->add_option("inputs", f->request.inputs,
                  "Replay, model and ff files (vibiso replay / identify / synthesize / lqff "
                  "outputs), shown in this order")
      ->type_name("FILE");
  sub->add_option("--title", f->request.title, "Report title")->capture_default_str();
  sub->add_flag("--no-pdf", f->no_pdf, "Write SVG figures only (no PDF)");
  sub->add_flag("--table1", f->request.table1,
                "Add Table I of Hampton et al. 1992 reproduced beside the paper's values");
  sub->add_flag("--hatonen2007", f->request.hatonen2007,
                "Add Hatonen et al. 2007's printed numbers (eq. 20's z_1, z_5 at b = 0.2963, "
                "Table 1) beside vibiso's");
  sub->add_option("--figures", f->figures,
                  "Which figures: summary (PSD panels and time history per run, model "
                  "evidence, comparison; about a dozen for four runs) or all (adds RMS "
                  "envelopes, actuator signals, one figure per model channel pair)")
      ->type_name("{summary,all}")
      ->capture_default_str();
  sub->add_option("--figure-width", f->request.gnuplot.width_in,
                  "Figure width in inches, 1 to 20 (3.5 = one paper column; 7.16 spans two)")
      ->type_name("IN")
      ->capture_default_str();
  sub->add_option("--font-size", f->request.gnuplot.font_pt,
                  "Figure text size in points at that width, 5 to 24")
      ->type_name("PT")
      ->capture_default_str();
  sub->add_option("--max-run-figures", f->request.max_run_figures,
                  "Per-run figures and tables for at most this many replay files; the "
                  "comparison table always has every run")
      ->capture_default_str();
  sub->add_option("--max-points", f->request.max_points,
                  "Points per plotted time-history curve after min/max decimation")
      ->capture_default_str();
  sub->add_option("--max-psd-sensors", f->request.max_psd_sensors,
                  "PSD panels per run, for the first N sensors")
      ->capture_default_str();
  sub->add_option("-o,--output", f->request.output,
                  "Report folder to write (replaced atomically if it holds an earlier report)")
      ->required()
      ->type_name("DIR");
  AddQuietAndJson(sub, flags);
  SetExamples(sub,
              {"vibiso report replay.h5 model.h5 ff.h5 -o report",
               "vibiso report run1.h5 run2.h5 --title 'Payload isolation' --no-pdf -o report"});
}

}  // namespace vibiso::cli
