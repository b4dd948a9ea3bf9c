// vibiso lines: periodic lines, resonances and harmonic families of each sensor of a log.
//   vibiso lines LOG.h5 [--channels A,B] [--envelope LO:HI] [--max-lines K] [--threshold-db DB]
//                [--segment-length L] [--json] [--quiet]
// Binds flags to LinesRequest and calls RunLines (lib/vibiso/stages/lines_stage.h).
#include <optional>
#include <string>
#include <vector>

#include "cli.h"
#include "vibiso/core/option_values.h"
#include "vibiso/ident/lines.h"
#include "vibiso/stages/lines_stage.h"

namespace vibiso::cli {
namespace {

struct LinesFlags {
  LinesRequest request;
  std::string envelope;
  CLI::Option* o_envelope = nullptr;
};

void Run(LinesFlags& f, const GlobalFlags& g) {
  LinesRequest& q = f.request;
  if (f.o_envelope->count() > 0) {
    const auto [lo, hi] = ParseRange(f.envelope, "--envelope", "LO:HI in Hz", false);
    q.envelope = std::make_pair(*lo, *hi);
  }
  q.progress = !g.quiet;
  PrintSummary(RunLines(q), g, "");
}

}  // namespace

void RegisterLines(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<LinesFlags>(
      app, flags, "lines",
      "List the periodic lines (with harmonic families) and resonances of each sensor of a log",
      &Run);
  const LineSearchOptions defaults;
  sub->add_option("log", f->request.log, "The log to search (vibiso.log HDF5)")
      ->required()
      ->type_name("FILE");
  AddList(sub, "--channels", f->request.channels,
          "Sensors to search: y channel names or 1-based numbers, comma-separated or "
          "repeated",
          List::kCommas)
      ->type_name("CHANNEL,...")
      ->default_str("all");
  f->o_envelope = sub->add_option("--envelope", f->envelope,
                                  "Search the Hilbert envelope of the band LO:HI Hz instead "
                                  "(0 < LO < HI < fs/2): the repetition rate of impacts")
                      ->type_name("LO:HI");
  AddOptional(sub, "--max-lines", f->request.max_lines,
              "Most peaks per sensor, the highest above the floor")
      ->default_str(std::to_string(defaults.max_peaks));
  AddOptional(sub, "--threshold-db", f->request.threshold_db,
              "Peak height above the running-median noise floor, dB")
      ->default_str(DefaultNumber(defaults.threshold_db));
  AddOptional(sub, "--segment-length", f->request.segment_length, "Welch segment length in samples")
      ->default_str("N/8 rounded down to a power of two");
  AddQuietAndJson(sub, flags, "No progress on stderr, no table",
                  "Print the lines as JSON on stdout");
  SetExamples(sub,
              {"vibiso lines log.h5", "vibiso lines log.h5 --channels 1,3 --max-lines 5 --json",
               "vibiso lines log.h5 --envelope 2000:4000"});
}

}  // namespace vibiso::cli
