// vibiso: offline studies of active vibration isolation. Subcommands in cmd_<name>.cc.
// Exit codes (docs/cli.md): 0 ok, 1 internal error, 2 usage, 3 bad input, 4 numerical failure,
// 5 output could not be written.
#include <cstdio>
#include <exception>
#include <string>

#include "cli.h"
#include "vibiso/core/allocator.h"
#include "vibiso/core/error.h"
#include "vibiso/core/version.h"
#include "vibiso/files/atomic_output.h"

namespace {

// A message as one line: a newline or other control character in it (a damaged file's text
// quoted in an error, say) is written as an escape, so every error stays one line on stderr.
std::string OneLine(const char* message) {
  std::string out;
  for (const char* p = message; *p != '\0'; ++p) {
    const auto c = static_cast<unsigned char>(*p);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  vibiso::TuneAllocatorForLargeBlocks();
  // Ctrl-C, SIGTERM, SIGHUP: unlink the temporaries of unfinished outputs, then die of the signal.
  vibiso::InstallInterruptCleanup();
  using vibiso::cli::GlobalFlags;
  GlobalFlags flags;
  for (int i = 0; i < argc; ++i) {
    if (i) flags.command_line += ' ';
    flags.command_line += argv[i];
  }

  CLI::App app{
      "vibiso: identify plants and periodic disturbances, synthesise cancellation, "
      "replay and report, for active vibration isolation studies.",
      "vibiso"};
  // Set before the subcommands are added: each copies its parent's formatter.
  app.formatter(vibiso::cli::MakeHelpFormatter(vibiso::cli::HelpWidth()));
  app.set_version_flag("--version", std::string("vibiso ") + vibiso::kVersion);
  app.add_flag("-q,--quiet", flags.quiet, "No progress or informational messages on stderr");
  app.add_flag("--json", flags.json, "Print a machine-readable summary on stdout");
  app.require_subcommand(1);
  app.fallthrough();
  vibiso::cli::SetExamples(
      &app, {"vibiso simulate --scenario uqp-120hz -o log.h5",
             "vibiso identify log.h5 --method clearbox -o model.h5",
             "vibiso synthesize model.h5 --method sincos -o ff.h5",
             "vibiso replay --model model.h5 --ff ff.h5 --log log.h5 -o replay.h5",
             "vibiso report replay.h5 model.h5 ff.h5 -o report",
             "vibiso COMMAND --help    (the options of one command; `man vibiso` for all)"});

  vibiso::cli::RegisterSimulate(app, flags);
  vibiso::cli::RegisterIngest(app, flags);
  vibiso::cli::RegisterIdentify(app, flags);
  vibiso::cli::RegisterSynthesize(app, flags);
  vibiso::cli::RegisterReplay(app, flags);
  vibiso::cli::RegisterLqff(app, flags);
  vibiso::cli::RegisterReport(app, flags);
  vibiso::cli::RegisterInfo(app, flags);
  vibiso::cli::RegisterLines(app, flags);
  vibiso::cli::RegisterExport(app, flags);
  vibiso::cli::RegisterGenerators(app);

  try {
    // An unknown first word is named, with the closest command (CLI11 would only say that a
    // subcommand is required); so is an unknown second word of a command with subcommands.
    const CLI::App* at = &app;
    for (int i = 1; i < argc; ++i) {
      const std::string word = argv[i];
      if (!word.empty() && word[0] == '-') {
        if (at == &app) continue;  // a global flag
        break;                     // the command's own options
      }
      vibiso::cli::CheckSubcommandName(*at, word);
      at = at->get_subcommand(word);
      if (at->get_subcommands({}).empty()) break;
    }
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // The same format as vibiso's own usage errors below.
    std::fprintf(stderr, "vibiso: %s error: %s\n", vibiso::ToString(vibiso::ErrorKind::kUsage),
                 OneLine(vibiso::cli::UsageErrorMessage(e, app).c_str()).c_str());
    return vibiso::ExitCode(vibiso::ErrorKind::kUsage);
  } catch (const vibiso::Error& e) {
    std::fprintf(stderr, "vibiso: %s error: %s\n", vibiso::ToString(e.kind()),
                 OneLine(e.what()).c_str());
    return vibiso::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vibiso: internal error: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
  return 0;
}
