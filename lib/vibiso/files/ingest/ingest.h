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
// A header "geo1 [mV]" or "geo1 (mV)" is the channel geo1 in mV (SplitHeaderUnit); such a
// column is selected by its bare name ("geo1") or its full header text ("geo1 [mV]"). A unit
// given on the command line overrides the header's (with a note when they differ).
//
// Time column (text only, IngestOptions::time_column): a column of increasing sample times in
// s (or ms, us, ns by its header unit) that gives the rate instead of --fs:
//   fs = 1 / median step. The median is exact for up to 65537 rows; beyond that it is the
//   median of an evenly spread sample of 65536 steps (every 2^j-th step), so memory stays
//   bounded. When every step is within 1e-6 of the median (a uniform grid, up to the rounding
//   of decimal time stamps), fs is (N - 1) / (t_last - t_first) instead, free of that
//   rounding, to 12 significant digits. The file is read twice: once for the times, once for
//   the data.
//   jitter = max |step - median| / median, and its RMS, over the steps that are not gaps.
//   gap    = a step > max_gap x median: an InputError (naming file, column, line and times)
//            unless allow_gaps. Non-increasing time is always an InputError.
//   Without `resample` the rows are taken as uniform samples at fs (the jitter is reported);
//   with it they are put on the grid t0 + k / fs (k = 0.., up to the last time) by linear
//   interpolation between the two rows around each grid time.
// The time column is not a channel: it is not written and gets no data-quality notes.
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
  // Text only: the time column ("" = none; a name, full header text or 1-based index). With it
  // --fs is optional, and if given must agree with 1 / median step within kFsAgreementRelTol.
  std::string time_column;
  double max_gap = 1.5;      // a step above max_gap x the median step is a gap; > 1
  bool allow_gaps = false;   // gaps are reported instead of refused
  bool resample = false;     // linear interpolation onto a uniform grid at fs
  TableReadOptions table;    // delimiter, header, skipped lines, comments, decimal comma (text)
  LogWriteOptions write;     // chunk_rows is also the streaming block size
  std::string command_line;  // for provenance
  bool progress = true;      // draw a progress line on stderr (only if it is a terminal)
  bool IsValid(std::string* why) const;
};

// --fs and the rate of a time column must agree this closely (relative): time stamps printed
// with 6 significant digits round the median step by up to 5e-6 relative, well inside it; a
// different rate (1000 vs 1024 Hz) is far outside.
constexpr double kFsAgreementRelTol = 1e-3;

// What a time column showed (IngestOptions::time_column).
struct TimeColumnReport {
  std::string column;    // label for messages: "1 ('time [s]')"
  std::string unit;      // "s", "ms", "us" or "ns" (from the header; "s" when it has none)
  int64_t rows_in = 0;   // rows of the file (before resampling)
  double start_s = 0.0;  // first and last time, s
  double end_s = 0.0;
  double median_step_s = 0.0;
  double fs_hz = 0.0;             // 1 / median_step_s (see the header comment)
  int64_t median_sample = 0;      // steps the median was taken over (all of them up to 65536)
  double jitter_max_rel = 0.0;    // max |step - median| / median, over steps that are no gaps
  double jitter_rms_rel = 0.0;    // RMS of (step - median) / median, over the same steps
  double max_gap = 1.5;           // the tolerance used, x median
  int64_t gaps = 0;               // steps > max_gap x median
  double largest_gap_s = 0.0;     // the largest step among them, s (0 without gaps)
  double first_gap_time_s = 0.0;  // time before the first gap, s
  int64_t first_gap_line = 0;     // line of the row after the first gap (0 without gaps)
  bool resampled = false;
  // "time: column 1 ('time [s]'), median step 1 ms (1000 Hz); jitter max 0.1 %, rms 0.02 %;
  // no gaps above 1.5 x the median step; taken as uniform samples (no --resample)".
  std::string Summary() const;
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
  std::optional<TimeColumnReport> time;  // when a time column was given
  // Units on the command line that override a different header unit, then offsets, drift, clipping
  // and constant channels in the record (dsp/channel_stats.h), one line each, "<channel>: ...".
  std::vector<std::string> notes;
  // "log.h5: 2048 rows x (2 u, 2 y) at 1 Hz (2048 s) from CD_player_arm.dat", then the time
  // column's line (TimeColumnReport::Summary) if any, then the notes.
  std::string BriefReport() const;
};

// Converts options.input into the log options.output (written atomically: nothing is left
// behind on any error, even one found on the last line). Throws UsageError for bad options
// (missing --fs, unknown or duplicated column, units count mismatch, --fs disagreeing with a
// WAV file or with the time column, a time column whose unit is not a time, --time-column on
// .mat/WAV), InputError for a bad input file (missing, empty, header only, ragged row,
// non-numeric field, NaN/Inf, unreadable .mat/WAV, non-increasing time, a gap without
// allow_gaps), OutputError when the output is the input or cannot be written.
IngestResult Ingest(const IngestOptions& options);

// Parses a column list against a table with `columns` columns and (possibly empty) header
// `names`; returns 0-based indices in the order given. `option` names the flag in messages.
// "none" and "" give an empty list. A name matches a full header text first, else the bare
// name of a "name [unit]" header (two such columns of the same bare name: UsageError, give the
// full text). Throws UsageError listing the available columns.
std::vector<int> ParseColumnList(const std::string& spec, const std::vector<std::string>& names,
                                 int columns, const std::string& option, const std::string& file);

// "V, m/s^2,g" -> {"V", "m/s^2", "g"} (trimmed); "" -> {}. For the --*-units flags.
std::vector<std::string> SplitUnitList(const std::string& text);

// The options as a TOML table ([ingest] ...), written into the log's provenance.
std::string IngestOptionsToml(const IngestOptions& options);

}  // namespace vibiso
