// Placeholder for `vibiso export controller` (written on another branch, which replaces this
// file): registers nothing, so that `vibiso export` builds on its own.
#include "cli.h"

namespace vibiso::cli {

void RegisterExportController(CLI::App& /*export_app*/, GlobalFlags& /*flags*/) {}

}  // namespace vibiso::cli
