// Ingest: recorded data (CSV / whitespace .dat, MATLAB .mat, WAV) into a vibiso log.
//
// The user says which columns are actuator commands u, sensor outputs y and (optionally) the
// disturbance-correlated reference x; ingest streams the rows into a LogWriter (log_file.h) in
// blocks of LogWriteOptions::chunk_rows rows, so a text file of any size is converted in
// bounded memory (one read buffer plus one block of rows). The log records the command line,
// these options as TOML and the input's SHA-256 as provenance. Reference: docs/cli.md (vibiso
// ingest).
//
// Format, decided from the first bytes (the extension only sharpens the error message):
//   "MATLAB ... MAT-file" header     MAT-file v5/v7 or v7.3 via matio (mat_reader.h)
//   RIFF/RF64 WAVE, AIFF, FLAC, OGG  sound file via libsndfile (wav_reader.h)
//   anything else                    delimited text (table_reader.h)
//
// Column selection (IngestOptions::inputs/outputs/reference), a comma-separated list of:
//   text/WAV  a header name ("de_accel"), a 1-based index ("3") or a range ("3-4");
//             a header name wins over the index reading of the same text
//   .mat      a variable name ("y", all its columns) or VAR:COLS ("data:2", "data:1-2")
//   "none"    no channels (output-only records have --inputs none)
// A column may appear in only one place. Channel names are the header names or .mat variable
// names (VAR_COL for one column of a multi-column variable), else u1.., y1.., x1...
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/files/ingest/table_reader.h"
#include "vibiso/files/log_file.h"

namespace vibiso {

struct IngestOptions {
  std::string input;   // recorded file; never modified
  std::string output;  // log file to write (.h5); must not be the input, also via links
  // Sample rate in Hz, > 0, as text: a number ("12000", "2.048e3"), or for a .mat input the
  // name of a numeric scalar variable holding it ("Fs"). Required for text and .mat (they do
  // not record one); optional for WAV, which has its own rate and must agree with it.
  std::string fs;
  std::string inputs;     // u columns, see the header comment; "none" for output-only records
  std::string outputs;    // y columns, at least one
  std::string reference;  // x columns; "" or "none" = no reference
  // Units ("" = unknown, the default; SI where the quantity has one: "V", "m/s^2", "N").
  // `units` applies to every channel; a group list overrides it for its group and holds either
  // one unit (for the whole group) or one per channel of the group, in column order.
  std::string units;
  std::vector<std::string> input_units;
  std::vector<std::string> output_units;
  std::vector<std::string> reference_units;
  TableReadOptions table;    // delimiter and header handling for text input
  LogWriteOptions write;     // chunk_rows is also the streaming block size
  std::string command_line;  // for provenance
  bool progress = true;      // draw a progress line on stderr (only if it is a terminal)
  bool IsValid(std::string* why) const;
};

struct IngestResult {
  std::string input;
  std::string output;
  std::string format;         // "text", "mat", "wav"
  std::string format_detail;  // e.g. "comma-separated, header", "MAT v7.3", "WAV (Microsoft), ..."
  std::string input_sha256;
  int64_t rows = 0;
  double fs = 0.0;          // Hz
  double duration_s = 0.0;  // rows / fs
  int64_t bytes_read = 0;   // size of the input file
  ChannelSet u, y;
  std::optional<ChannelSet> x;
  // Offsets, drift, clipping and constant channels in the record (dsp/channel_stats.h), one line
  // each, "<channel>: ...".
  std::vector<std::string> notes;
  // "log.h5: 2048 rows x (2 u, 2 y) at 1 Hz (2048 s) from CD_player_arm.dat", then the notes.
  std::string BriefReport() const;
};

// Converts options.input into the log options.output (written atomically: nothing is left
// behind on any error, even one found on the last line). Throws UsageError for bad options
// (missing --fs, unknown or duplicated column, units count mismatch, --fs disagreeing with a
// WAV file), InputError for a bad input file (missing, empty, header only, ragged row,
// non-numeric field, NaN/Inf, unreadable .mat/WAV), OutputError when the output is the input
// or cannot be written.
IngestResult Ingest(const IngestOptions& options);

// Parses a column list against a table with `columns` columns and (possibly empty) header
// `names`; returns 0-based indices in the order given. `option` names the flag in messages.
// "none" and "" give an empty list. Throws UsageError listing the available columns.
std::vector<int> ParseColumnList(const std::string& spec, const std::vector<std::string>& names,
                                 int columns, const std::string& option, const std::string& file);

// "V, m/s^2,g" -> {"V", "m/s^2", "g"} (trimmed); "" -> {}. For the --*-units flags.
std::vector<std::string> SplitUnitList(const std::string& text);

// The options as a TOML table ([ingest] ...), written into the log's provenance.
std::string IngestOptionsToml(const IngestOptions& options);

}  // namespace vibiso
