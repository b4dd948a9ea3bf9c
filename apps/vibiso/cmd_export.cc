// vibiso export: write vibiso results in formats for other tools. Subcommands: controller
// (cmd_export_controller.cc).
#include "cli.h"

namespace vibiso::cli {

void RegisterExport(CLI::App& app, GlobalFlags& flags) {
  CLI::App* export_app =
      app.add_subcommand("export", "Write vibiso results in formats for other tools");
  export_app->require_subcommand(1);
  RegisterExportController(*export_app, flags);
}

}  // namespace vibiso::cli
