// vibiso simulate (placeholder until implemented).
#include "cli.h"

namespace vibiso::cli {

void RegisterSimulate(CLI::App& app, GlobalFlags& /*flags*/) {
  app.add_subcommand("simulate", "(not yet implemented)");
}

}  // namespace vibiso::cli
