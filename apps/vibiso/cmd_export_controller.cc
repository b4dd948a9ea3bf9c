// vibiso export controller: a synthesised design as JSON or as portable C99.
//   vibiso export controller DESIGN.h5 --format json|c -o OUT [--precision double|float]
//                            [--name PREFIX] [--json] [--quiet]
// Binds flags to ExportControllerRequest and calls RunExportController
// (lib/vibiso/stages/export_controller_stage.h).
#include <string>

#include "cli.h"
#include "vibiso/stages/export_controller_stage.h"

namespace vibiso::cli {
namespace {

struct ExportControllerFlags {
  ExportControllerRequest request;
};

void Run(ExportControllerFlags& f, const GlobalFlags& g) {
  f.request.progress = !g.quiet;
  const ExportControllerSummary s = RunExportController(f.request);
  std::string written;
  for (const std::string& file : s.files) written += (written.empty() ? "" : " and ") + file;
  PrintSummary(s, g, written);
}

}  // namespace

void RegisterExportController(CLI::App& export_app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<ExportControllerFlags>(
      export_app, flags, "controller",
      "Write a synthesised design (vibiso.ff) as a JSON document or as portable C99 "
      "(PREFIX.h, PREFIX.c: math.h only, no allocation)",
      &Run);
  sub->add_option("design", f->request.design, "The design file (vibiso synthesize output)")
      ->required()
      ->type_name("FILE");
  sub->add_option("--format", f->request.format, "The document to write")
      ->type_name("{json,c}")
      ->capture_default_str();
  sub->add_option("-o,--output", f->request.output,
                  "json: the .json file; c: the prefix path OUT, writing OUT.h and OUT.c")
      ->required()
      ->type_name("FILE");
  sub->add_option("--precision", f->request.precision, "c: the generated code's floating type")
      ->type_name("{double,float}")
      ->capture_default_str();
  AddOptional(sub, "--name", f->request.name, "c: the C identifier prefixing every generated name")
      ->type_name("PREFIX")
      ->default_str("OUT's base name");
  AddQuietAndJson(sub, flags);
  SetExamples(sub, {"vibiso export controller ff.h5 -o controller.json",
                    "vibiso export controller ff.h5 --format c --precision float -o ctrl"});
}

}  // namespace vibiso::cli
