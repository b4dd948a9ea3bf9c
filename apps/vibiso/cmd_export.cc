// vibiso export: signals and controllers out of vibiso (docs/cli.md (vibiso export signals)).
//   vibiso export signals FILE.h5 -o OUT.{csv,wav,mat} [--signals ...] [--channels ...]
//                         [--range T0:T1] [--samples K0:K1] [--period] [WAV options]
// Binds flags to SignalsOptions and calls ExportSignals (lib/vibiso/files/export/signal_export.h);
// the controller export is registered by RegisterExportController (cmd_export_controller.cc).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli.h"
#include "vibiso/files/export/signal_export.h"

namespace vibiso::cli {
namespace {

struct ExportSignalsFlags {
  SignalsOptions options;
  std::string format, wav_subtype, signals = "drive", full_scale;
};

std::vector<std::string> SplitExportList(const std::string& text) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i <= text.size()) {
    size_t j = text.find(',', i);
    if (j == std::string::npos) j = text.size();
    std::string item = text.substr(i, j - i);
    const size_t a = item.find_first_not_of(" \t");
    const size_t b = item.find_last_not_of(" \t");
    out.push_back(a == std::string::npos ? "" : item.substr(a, b - a + 1));
    i = j + 1;
  }
  return out;
}

void Run(ExportSignalsFlags& f, const GlobalFlags& g) {
  SignalsOptions o = f.options;
  o.command_line = g.command_line;
  if (!f.format.empty()) o.format = SignalFormatFromString(f.format, "--format");
  if (!f.wav_subtype.empty()) o.wav_subtype = WavSubtypeFromString(f.wav_subtype);
  o.signals.clear();
  for (const std::string& s : SplitExportList(f.signals)) {
    if (s.empty()) throw UsageError("--signals '" + f.signals + "': an empty entry");
    o.signals.push_back(s);
  }
  if (!f.full_scale.empty()) {
    for (const std::string& s : SplitExportList(f.full_scale)) {
      size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (s.empty() || used != s.size())
        throw UsageError("--full-scale '" + f.full_scale +
                         "': expected a number, or one per channel, comma-separated");
      o.full_scale.push_back(v);
    }
  }
  const SignalsResult r = ExportSignals(o);
  if (g.json) {
    std::printf("%s\n",
                r.ToJson().dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else if (!g.quiet) {
    std::fputs(r.BriefReport().c_str(), stderr);
  }
}

}  // namespace

void RegisterExport(CLI::App& app, GlobalFlags& flags) {
  CLI::App* export_app = app.add_subcommand(
      "export", "Export signals or controllers out of vibiso (CSV, WAV, .mat, ...)");
  export_app->require_subcommand(1);
  SetExamples(export_app, {"vibiso export signals replay.h5 -o drive.wav",
                           "vibiso export controller ff.h5 --format c -o controller"});

  const auto [sub, f] = AddSubcommand<ExportSignalsFlags>(
      *export_app, flags, "signals",
      "Write the drive (or sensors, uncontrolled, command, reference) of a replay file or log "
      "as CSV, WAV or MATLAB .mat, with channel names, units and scale; --period exports one "
      "period of a batch method's converged drive with its phase reference.",
      &Run);
  SignalsOptions& o = f->options;
  sub->add_option("file", o.input, "Replay file (vibiso replay) or log (never modified)")
      ->required()
      ->type_name("FILE");
  sub->add_option("-o,--output", o.output, "File to write: OUT.csv, OUT.wav or OUT.mat")
      ->required()
      ->type_name("FILE");
  sub->add_option("--format", f->format, "The file format")
      ->type_name("{csv,wav,mat}")
      ->default_str("from the extension of -o");
  sub->add_option("--signals", f->signals,
                  "drive, sensors, uncontrolled, command, reference; a comma list for csv and "
                  "mat")
      ->type_name("SIGNAL,...")
      ->capture_default_str();
  sub->add_option("--channels", o.channels,
                  "Channels by name, 1-based index or range (1,3 / strut1_piezo / 2-4), applied "
                  "to each signal")
      ->type_name("CHANNELS")
      ->default_str("all");
  sub->add_option("--range", o.range, "Time span T0:T1 in s (k / fs in [T0, T1); '2:' to the end)")
      ->type_name("T0:T1");
  sub->add_option("--samples", o.samples, "Sample span K0:K1, 0-based, K1 excluded")
      ->type_name("K0:K1");
  sub->add_flag("--period", o.period,
                "fdcb, adjoint: only the last complete repetition, with its phase reference");
  sub->add_option("--wav-subtype", f->wav_subtype, "WAV samples")
      ->type_name("{float,pcm24,pcm16}")
      ->default_str(ToString(kDefaultWavSubtype));
  sub->add_option("--full-scale", f->full_scale,
                  "WAV: the signal's unit per full scale 1.0, one value or one per channel, "
                  "comma-separated")
      ->type_name("V[,V...]")
      ->default_str("peak |value| rounded up to 1-2-5");
  sub->add_flag("--allow-diverged", o.allow_diverged, "Export a diverged replay too");
  AddQuietAndJson(sub, flags, "No summary on stderr",
                  "Print a JSON summary (files written, rows, channels, scale) on stdout");
  SetExamples(sub, {"vibiso export signals replay.h5 -o drive.wav",
                    "vibiso export signals replay.h5 --signals drive,sensors --range 10:20 "
                    "-o run.csv",
                    "vibiso export signals replay.h5 --period -o period.mat"});

  RegisterExportController(*export_app, flags);
}

}  // namespace vibiso::cli
