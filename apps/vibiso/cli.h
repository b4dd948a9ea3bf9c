// Shared pieces of the vibiso command line: global flags and the subcommand registry.
// No numerics here: each cmd_<name>.cc binds its flags to a library options struct and calls
// one library entry point.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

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

// A list option: each occurrence takes exactly one value, so a positional after it is never
// taken for a list entry; repeat the flag for more values, or (List::kCommas) give them
// comma-separated (--frequencies 120,240 or --frequencies 120 --frequencies 240).
enum class List { kRepeated, kCommas };
template <typename T>
CLI::Option* AddList(CLI::App* sub, const std::string& name, std::vector<T>& values,
                     const std::string& help, List form) {
  CLI::Option* o = sub->add_option(name, values, help);
  if (form == List::kCommas) o->delimiter(',');
  return o->expected(1)->allow_extra_args(false)->take_all();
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

// A number as help shows a default: the shortest form that reads back to it ("0.001", "50",
// "1e-06").
inline std::string DefaultNumber(double v) {
  char text[32];
  const auto r = std::to_chars(text, text + sizeof(text), v);
  return std::string(text, r.ptr);
}

// --compression's check, the same in every command writing a log: a deflate level 0..9.
inline CLI::Validator DeflateLevel() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          size_t used = 0;
          const int level = std::stoi(text, &used);
          if (used == text.size() && level >= 0 && level <= 9) return "";
        } catch (const std::exception&) {
        }
        return "expected a deflate level 0 (off) .. 9, got '" + text + "'";
      },
      "");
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

// Help, errors and "did you mean" (cli_help.cc).

// Help is wrapped to this width when stdout is not a terminal (a pipe, a file, a test).
constexpr size_t kHelpWidthNotTerminal = 100;
// The width help is wrapped to: the terminal's (within 60..120 columns), else
// kHelpWidthNotTerminal.
size_t HelpWidth();
// vibiso's help layout: descriptions wrapped to `width` beside a fixed option column, the type
// and "(required)" after each option's name, and the default, when there is one, once at the
// end of the description as "[default: X]" (from CLI11's default_str: capture_default_str,
// default_val or default_str; descriptions do not spell defaults out themselves).
std::shared_ptr<CLI::FormatterBase> MakeHelpFormatter(size_t width);
// The help footer of `sub`: its example command lines.
void SetExamples(CLI::App* sub, const std::vector<std::string>& examples);
// The name in `names` closest to `word` by edit distance when it is close enough to be a
// likely typo ("" otherwise).
std::string ClosestName(const std::string& word, const std::vector<std::string>& names);
// Throws UsageError unless `word` names a subcommand of `app`, with the closest name as a
// suggestion ("unknown command 'simulat'; did you mean 'simulate'? (commands: ...)").
void CheckSubcommandName(const CLI::App& app, const std::string& word);
// CLI11's parse error as vibiso's one line (the text after "vibiso: usage error: "): the
// subcommand, and for an unknown option the closest known one.
std::string UsageErrorMessage(const CLI::ParseError& e, const CLI::App& app);

// A flag's old name, accepted for one release: `old_name` is hidden from help, completion and
// the man page, and when given prints one warning line on stderr (also under --quiet: it is about
// the command line, which a script running quietly is the one to fix) and calls `set` with the
// value, as `new_name` would.
template <typename T, typename Set>
CLI::Option* AddDeprecatedName(CLI::App* sub, const std::string& old_name,
                               const std::string& new_name, Set set) {
  const std::string command = sub->get_name();
  return sub
      ->add_option_function<T>(
          old_name,
          [command, old_name, new_name, set](const T& v) {
            std::fprintf(stderr,
                         "vibiso: warning: %s %s is deprecated and will be removed in the next "
                         "release; use %s\n",
                         command.c_str(), old_name.c_str(), new_name.c_str());
            set(v);
          },
          "Deprecated name of " + new_name)
      ->group("");
}

// Hidden generators (cli_generate.cc): `vibiso completion bash|zsh` prints a completion script and
// `vibiso man` a man page (roff), both from the option lists registered on `app`.
void RegisterGenerators(CLI::App& app);
std::string BashCompletion(const CLI::App& app);
std::string ZshCompletion(const CLI::App& app);
std::string ManPage(const CLI::App& app);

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
