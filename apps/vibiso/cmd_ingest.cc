// vibiso ingest: recorded CSV / .dat / .mat / WAV into a vibiso log (docs/cli.md (vibiso ingest)).
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.h"
#include "vibiso/files/ingest/ingest.h"

namespace vibiso::cli {
namespace {

struct IngestFlags {
  IngestOptions options;
  std::string delimiter = "auto";
  std::string header = "auto";
  std::string comment = "#";
  std::string input_units, output_units, reference_units;
};

nlohmann::json ChannelsJson(const ChannelSet& c) {
  nlohmann::json j = nlohmann::json::array();
  for (size_t i = 0; i < c.size(); ++i) j.push_back({{"name", c.names[i]}, {"unit", c.units[i]}});
  return j;
}

nlohmann::json TimeJson(const std::optional<TimeColumnReport>& t) {
  if (!t) return nullptr;
  return {
      {"column", t->column},
      {"unit", t->unit},
      {"rows_in", t->rows_in},
      {"start_s", t->start_s},
      {"end_s", t->end_s},
      {"median_step_s", t->median_step_s},
      {"median_sample_steps", t->median_sample},
      {"sample_rate_hz", t->fs_hz},
      {"jitter_max_rel", t->jitter_max_rel},
      {"jitter_rms_rel", t->jitter_rms_rel},
      {"max_gap", t->max_gap},
      {"gaps",
       {{"count", t->gaps},
        {"largest_s", t->largest_gap_s},
        {"first_time_s", t->gaps > 0 ? nlohmann::json(t->first_gap_time_s) : nullptr},
        {"first_line", t->gaps > 0 ? nlohmann::json(t->first_gap_line) : nullptr}}},
      {"resampled", t->resampled},
  };
}

void Run(IngestFlags& f, const GlobalFlags& g) {
  IngestOptions o = f.options;
  o.table.delimiter = DelimiterFromString(f.delimiter);
  o.table.header = HeaderModeFromString(f.header);
  o.table.comment = CommentFromString(f.comment);
  o.command_line = g.command_line;
  o.progress = !g.quiet;
  o.input_units = SplitUnitList(f.input_units);
  o.output_units = SplitUnitList(f.output_units);
  o.reference_units = SplitUnitList(f.reference_units);

  const auto t0 = std::chrono::steady_clock::now();
  const IngestResult r = Ingest(o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (g.json) {
    nlohmann::json j = {
        {"command", "ingest"},
        {"input", r.input},
        {"input_sha256", r.input_sha256},
        {"format", r.format},
        {"format_detail", r.format_detail},
        {"output", r.output},
        {"n_samples", r.rows},
        {"sample_rate_hz", r.fs},
        {"duration_s", r.duration_s},
        {"channels", {{"u", ChannelsJson(r.u)}, {"y", ChannelsJson(r.y)}}},
        {"bytes_read", r.bytes_read},
        {"notes", r.notes},
        {"time", TimeJson(r.time)},
        {"seconds", seconds},
        {"mb_per_s", seconds > 0 ? r.bytes_read / 1e6 / seconds : 0.0},
    };
    j["channels"]["x"] = r.x ? ChannelsJson(*r.x) : nlohmann::json::array();
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  } else if (!g.quiet) {
    // Like every writing stage: the text summary is informational (stderr), so stdout carries
    // only what a script asked for (--json).
    std::fprintf(stderr, "%s\n", r.BriefReport().c_str());
  }
}

}  // namespace

void RegisterIngest(CLI::App& app, GlobalFlags& flags) {
  const auto [sub, f] = AddSubcommand<IngestFlags>(
      app, flags, "ingest",
      "Convert a recording (CSV/.dat text, MATLAB .mat v5/v7.3, WAV) into a vibiso log. "
      "Columns are header names, 1-based indices or ranges (1,2 / u1,u2 / 3-4); for .mat, "
      "variable names or VAR:COL.",
      &Run);
  IngestOptions& o = f->options;
  sub->add_option("input", o.input, "Recorded file (never modified)")
      ->required()
      ->type_name("FILE");
  sub->add_option("-o,--output", o.output, "Log file to write (HDF5, schema vibiso.log)")
      ->required()
      ->type_name("FILE");
  sub->add_option("--fs", o.fs,
                  "Sample rate in Hz (required for text without --time-column and for .mat; for "
                  ".mat also the name of a scalar variable; WAV: taken from the file, must agree "
                  "if given)")
      ->type_name("HZ|VAR");
  sub->add_option("--time-column", o.time_column,
                  "Text: column of sample times (s, or ms/us/ns from a 'time [ms]' header); "
                  "fs = 1 / median step, jitter and gaps reported")
      ->type_name("COLUMN");
  sub->add_option("--max-gap", o.max_gap,
                  "A time step above this many median steps is a gap (an error without "
                  "--allow-gaps); > 1")
      ->capture_default_str();
  sub->add_flag("--allow-gaps", o.allow_gaps, "Ingest a time column with gaps (they are reported)");
  sub->add_flag(
      "--resample", o.resample,
      "Put the record on a uniform grid at fs by linear interpolation of the time column");
  sub->add_option("--inputs", o.inputs,
                  "Actuator-command columns u, or 'none' for an output-only record")
      ->required()
      ->type_name("COLUMNS");
  sub->add_option("--outputs", o.outputs, "Sensor-output columns y (at least one)")
      ->required()
      ->type_name("COLUMNS");
  sub->add_option("--reference", o.reference,
                  "Disturbance-correlated reference columns x (e.g. shaker drive, tachometer)")
      ->type_name("COLUMNS");
  sub->add_option("--units", o.units, "Unit of every channel, e.g. V or m/s^2 (empty = unknown)")
      ->type_name("UNIT");
  sub->add_option("--input-units", f->input_units,
                  "Units of the u channels: one for all, or one per channel, comma-separated")
      ->type_name("UNIT,...");
  sub->add_option("--output-units", f->output_units, "Units of the y channels (as --input-units)")
      ->type_name("UNIT,...");
  sub->add_option("--reference-units", f->reference_units,
                  "Units of the x channels (as --input-units)")
      ->type_name("UNIT,...");
  sub->add_option("--delimiter", f->delimiter,
                  "Text field separator: auto, comma, semicolon, tab, whitespace")
      ->type_name("{auto,comma,semicolon,tab,whitespace}")
      ->capture_default_str();
  sub->add_option("--header", f->header,
                  "Text header line: auto (if the first row is not numeric), yes, no")
      ->type_name("{auto,yes,no}")
      ->capture_default_str();
  sub->add_option("--skip-rows", o.table.skip_rows,
                  "Text: lines skipped before anything else is read (a preamble)")
      ->capture_default_str();
  sub->add_option("--comment", f->comment,
                  "Text: lines whose first non-blank character is this are skipped; 'none' "
                  "disables")
      ->type_name("CHAR|none")
      ->capture_default_str();
  sub->add_flag("--decimal-comma", o.table.decimal_comma,
                "Text: numbers use ',' as the decimal mark (0,125); needs a delimiter other "
                "than comma (auto picks ';', tab or whitespace)");
  sub->add_option("--compression", o.write.compression, "Deflate level of the log, 0 (off) .. 9")
      ->check(DeflateLevel())
      ->capture_default_str();
  sub->add_option("--chunk-rows", o.write.chunk_rows, "Rows per HDF5 chunk and per streaming block")
      ->capture_default_str();
  AddQuietAndJson(sub, flags, "No progress or summary on stderr", "Print a JSON summary on stdout");
  SetExamples(sub,
              {"vibiso ingest daq.csv --time-column 1 --inputs 2,3 --outputs 4-9 -o log.h5",
               "vibiso ingest run.mat --fs fs --inputs u --outputs y -o log.h5",
               "vibiso ingest shaker.wav --inputs none --outputs 1,2 --units m/s^2 -o log.h5"});
}

}  // namespace vibiso::cli
