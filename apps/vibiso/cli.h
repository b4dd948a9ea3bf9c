// Shared pieces of the vibiso command line: global flags and the subcommand registry.
// No numerics here: each cmd_<name>.cc binds its flags to a library options struct and calls
// one library entry point.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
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

// A subcommand whose flags live in one F, shared with the callback, which calls run(*f, global)
// after CLI11 has parsed the command line. The caller binds the options to `f` on `sub`.
template <typename F>
struct Subcommand {
  CLI::App* sub;
  std::shared_ptr<F> f;
};

template <typename F>
Subcommand<F> AddSubcommand(CLI::App& app, const GlobalFlags& global, const std::string& name,
                            const std::string& description, void (*run)(F&, const GlobalFlags&)) {
  auto f = std::make_shared<F>();
  CLI::App* sub = app.add_subcommand(name, description);
  sub->callback([f, &global, run] { run(*f, global); });
  return {sub, f};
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

// A stage's summary: with --json its ToJson() (with "output" added when `json_output`) on
// stdout; otherwise, unless --quiet, its BriefReport() and, when `output` is not empty,
// "wrote OUTPUT" on stderr.
template <typename Summary>
void PrintSummary(const Summary& summary, const GlobalFlags& flags, const std::string& output,
                  bool json_output = false) {
  if (flags.json) {
    auto j = summary.ToJson();
    if (json_output) j["output"] = output;
    std::cout << j.dump(2, ' ', false, decltype(j)::error_handler_t::replace) << "\n";
  } else if (!flags.quiet) {
    std::fputs(summary.BriefReport().c_str(), stderr);
    if (!output.empty()) std::fprintf(stderr, "wrote %s\n", output.c_str());
  }
}

// Fills a stage request's provenance from the global flags: the command line, and progress on
// stderr unless --quiet.
template <typename Request>
void SetProvenance(Request& q, const GlobalFlags& flags) {
  q.command_line = flags.command_line;
  q.progress = !flags.quiet;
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
void RegisterLines(CLI::App& app, GlobalFlags& flags);
// `export` with its `signals` subcommand (cmd_export.cc), which calls RegisterExportController
// on the `export` app to add `export controller` (cmd_export_controller.cc).
void RegisterExport(CLI::App& app, GlobalFlags& flags);
void RegisterExportController(CLI::App& export_app, GlobalFlags& flags);

}  // namespace vibiso::cli
