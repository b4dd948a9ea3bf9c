// Shared pieces of the vibiso command line: global flags and the subcommand registry.
// No numerics here: each cmd_<name>.cc binds its flags to a library options struct and calls
// one library entry point.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

namespace vibiso::cli {

struct GlobalFlags {
  bool quiet = false;        // --quiet: no progress, no informational stderr lines
  bool json = false;         // --json: machine-readable summary on stdout
  std::string command_line;  // argv joined, for provenance
};

// The value of an option when it was given on the command line (CLI11 binds plain values).
template <typename T>
std::optional<T> IfGiven(const CLI::Option* option, const T& value) {
  return option->count() > 0 ? std::optional<T>(value) : std::nullopt;
}

// The value-taking option a subcommand leaves unset unless it is given: CLI11 converts and checks
// it as a T, and `target` holds it only when it was on the command line.
template <typename T>
CLI::Option* AddOptional(CLI::App* sub, const std::string& name, std::optional<T>& target,
                         const std::string& help) {
  return sub->add_option_function<T>(
      name, [&target](const T& v) { target = v; }, help);
}

// The flags every subcommand ends with: -q/--quiet (`quiet_help` says what it silences) and
// --json.
inline void AddQuietAndJson(
    CLI::App* sub, GlobalFlags& flags,
    const std::string& quiet_help = "No progress or informational messages on stderr",
    const std::string& json_help = "Print a machine-readable summary on stdout") {
  sub->add_flag("-q,--quiet", flags.quiet, quiet_help);
  sub->add_flag("--json", flags.json, json_help);
}

// A stage's summary: with --json its ToJson() on stdout; otherwise, unless --quiet, its
// BriefReport() and "wrote OUTPUT" on stderr.
template <typename Summary>
void PrintSummary(const Summary& summary, const GlobalFlags& flags, const std::string& output) {
  if (flags.json) {
    std::cout << summary.ToJson().dump(2) << "\n";
  } else if (!flags.quiet) {
    std::fputs(summary.BriefReport().c_str(), stderr);
    std::fprintf(stderr, "wrote %s\n", output.c_str());
  }
}

// Each registers one subcommand on `app`; its callback does the work and may throw vibiso::Error.
void RegisterSimulate(CLI::App& app, GlobalFlags& flags);
void RegisterIngest(CLI::App& app, GlobalFlags& flags);
void RegisterInfo(CLI::App& app, GlobalFlags& flags);
void RegisterIdentify(CLI::App& app, GlobalFlags& flags);
void RegisterSynthesize(CLI::App& app, GlobalFlags& flags);
void RegisterReplay(CLI::App& app, GlobalFlags& flags);
void RegisterLqff(CLI::App& app, GlobalFlags& flags);
void RegisterReport(CLI::App& app, GlobalFlags& flags);

}  // namespace vibiso::cli
