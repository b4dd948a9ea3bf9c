// vibiso ingest (placeholder until implemented).
#include "cli.h"

namespace vibiso::cli {

void RegisterIngest(CLI::App& app, GlobalFlags& /*flags*/) {
  app.add_subcommand("ingest", "(not yet implemented)");
}

}  // namespace vibiso::cli
