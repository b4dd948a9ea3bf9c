// vibiso info (placeholder until implemented).
#include "cli.h"

namespace vibiso::cli {

void RegisterInfo(CLI::App& app, GlobalFlags& /*flags*/) {
  app.add_subcommand("info", "(not yet implemented)");
}

}  // namespace vibiso::cli
