// Shared pieces of the vibiso command line: global flags and the subcommand registry.
// No numerics here: each cmd_<name>.cc binds its flags to a library options struct and calls
// one library entry point.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace vibiso::cli {

struct GlobalFlags {
  bool quiet = false;        // --quiet: no progress, no informational stderr lines
  bool json = false;         // --json: machine-readable summary on stdout
  std::string command_line;  // argv joined, for provenance
};

// Each registers one subcommand on `app`; its callback does the work and may throw vibiso::Error.
void RegisterSimulate(CLI::App& app, GlobalFlags& flags);
void RegisterIngest(CLI::App& app, GlobalFlags& flags);
void RegisterInfo(CLI::App& app, GlobalFlags& flags);
void RegisterIdentify(CLI::App& app, GlobalFlags& flags);
void RegisterSynthesize(CLI::App& app, GlobalFlags& flags);
void RegisterReplay(CLI::App& app, GlobalFlags& flags);

}  // namespace vibiso::cli
