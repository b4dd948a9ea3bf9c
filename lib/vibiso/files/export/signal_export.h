// `vibiso export signals`: time series of a replay file (schema vibiso.replay) or a log
// (vibiso.log) out of vibiso, with their calibration, as CSV, WAV or MATLAB .mat
// (docs/cli.md (vibiso export signals)).
//
// Signals (SignalsOptions::signals) and the datasets they are read from:
//   signal        replay file      log     meaning
//   drive         /u               /u      actuator drive as applied (replay: after saturation
//                                          and rate limits; log: as recorded)
//   sensors       /y               /y      controlled (replay) or recorded (log) sensors
//   uncontrolled  /uncontrolled    -       the sensors without control
//   command       /u_command       -       the drive as the controller commanded it
//   reference     /x (melms only)  /x      the disturbance-correlated reference
// Channel names and units come from the datasets' series attributes; the sample rate from the
// root attribute sample_rate_hz.
//
// Rows: the whole record, or --range T0:T1 (seconds, samples k with T0 <= k / fs < T1) and/or
// --samples K0:K1 (0-based, half-open [K0, K1), as h5py slicing); both given, the rows in both.
// A side may be left empty ("2:" = from 2 s to the end). --period (batch methods fdcb and
// adjoint only) exports the last complete repetition of the record instead: samples
// [P R, (P + 1) R) with R = /repetitions attribute repetition_samples and P = floor(N / R) - 1,
// and states its phase reference (PhaseReference).
//
// Formats:
//   csv  header "time [s],name [unit],..." (with several signals "signal:name [unit]"), one
//        row per sample, every value printed with %.17g so that it reads back as the same
//        double; time is k / fs of the record. With --period the header is preceded by "# "
//        comment lines stating the phase reference.
//   wav  libsndfile, one signal, one WAV channel per selected channel; sample = value /
//        full_scale. Subtypes: float (32-bit IEEE, default), pcm24, pcm16. PCM codes are
//        round(value / full_scale * 2^(b-1)), clamped to 2^(b-1) - 1 at +full scale, so they read
//        back (libsndfile, vibiso ingest) as code / 2^(b-1) within one code of the value; a value
//        beyond full scale is a UsageError for PCM (never clipped). The scale and channels are
//        written into the WAV's string fields (title, comment, software, date) and into the
//        sidecar OUT.wav.json (SidecarJson); the WAV and its sidecar are written both or neither.
//   mat  matio, v7.3 (HDF5-based) when matio can write it, else v5: one N x c double per signal
//        named after it (drive, sensors, ...), fs (Hz), t0 (s, time of row 1), first_sample
//        (0-based index of row 1 in the record), signals, channel_names, units (1 x C cell
//        arrays of char over the columns of all signals, in the order of `signals`), source,
//        source_sha256; with --period also period_start_s, period_start_sample,
//        period_samples, period_s and phase_reference (the statement).
// Outputs are written atomically (atomic_output.h); nothing is left on an error.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace vibiso {

enum class SignalFormat { kCsv, kWav, kMat };
enum class WavSubtype { kFloat, kPcm24, kPcm16 };

// "csv", "wav", "mat" (case-insensitive). Throws UsageError naming `option` otherwise.
SignalFormat SignalFormatFromString(const std::string& text, const std::string& option);
// From the output's extension (.csv, .wav, .mat, case-insensitive); UsageError naming the
// extension and --format otherwise.
SignalFormat SignalFormatFromPath(const std::string& path);
const char* ToString(SignalFormat f);
// "float", "pcm24", "pcm16"; UsageError naming --wav-subtype otherwise.
WavSubtype WavSubtypeFromString(const std::string& text);
const char* ToString(WavSubtype s);

// The smallest 1-2-5 value (..., 0.1, 0.2, 0.5, 1, 2, 5, 10, ...) >= x; 1 for x <= 0 (an
// all-zero channel still gets a usable, non-zero scale). x must be finite.
double CeilTo125(double x);

// WAV samples without --wav-subtype.
inline constexpr WavSubtype kDefaultWavSubtype = WavSubtype::kFloat;

struct SignalsOptions {
  std::string input;                   // replay file or log (.h5); never modified
  std::string output;                  // OUT.csv / OUT.wav / OUT.mat
  std::optional<SignalFormat> format;  // --format; default from the output's extension
  // --signals, in export order: drive, sensors, uncontrolled, command, reference (no
  // duplicates); WAV takes exactly one.
  std::vector<std::string> signals = {"drive"};
  // --channels: names, 1-based indices or ranges ("1,3", "strut1_piezo", "2-4") as in ingest,
  // applied to every selected signal (each must have them); "" = all channels.
  std::string channels;
  std::string range;                      // --range T0:T1, seconds; "" = not given
  std::string samples;                    // --samples K0:K1, 0-based half-open; "" = not given
  bool period = false;                    // --period: the last complete repetition (fdcb, adjoint)
  std::optional<WavSubtype> wav_subtype;  // --wav-subtype (WAV only; default float)
  // --full-scale: unit of the signal per WAV full scale 1.0, one value for every channel or one
  // per channel, > 0 (WAV only); empty = per channel CeilTo125(peak |value| over the rows).
  std::vector<double> full_scale;
  bool allow_diverged = false;  // --allow-diverged: export a diverged replay too
  std::string command_line;     // for the WAV software field and the sidecar
  // Rows per block read and written, >= 1: CSV and WAV stream in blocks, so memory stays at
  // about block_rows x channels doubles however long the record (.mat holds the rows whole:
  // matio writes a variable at once). Tests use small blocks.
  int64_t block_rows = 65536;
};

// Where a --period export sits in the record, and what playing it back means.
struct PhaseReference {
  int64_t period_samples = 0;  // R, the controller's repetition length
  double period_s = 0.0;       // R / fs
  int64_t start_sample = 0;    // first sample of the exported period in the record (0-based)
  double start_s = 0.0;        // start_sample / fs
  int64_t repetition = 0;      // its index P (0-based): start_sample = P R
  // RMS over the drive channels of (last repetition - the one before) / RMS of the last; NaN
  // when the record has one repetition only. How far the drive still moved: a measure of
  // "converged".
  double change_from_previous = 0.0;
  // The one-paragraph statement written into every output.
  std::string Statement(const std::string& method) const;
};

struct ExportedSignal {
  std::string name;     // "drive", ...
  std::string dataset;  // "/u", ...
  std::vector<std::string> channel_names, units;
  std::vector<int> columns;        // 0-based columns of the dataset, in export order
  std::vector<double> full_scale;  // WAV only: per channel, unit per full scale 1.0
  std::vector<double> peak;        // per channel, max |value| over the exported rows
};

struct SignalsResult {
  std::string input, input_sha256, schema, method, status;
  double diverged_at_s = -1.0;
  SignalFormat format = SignalFormat::kCsv;
  std::optional<WavSubtype> wav_subtype;
  std::string mat_version;             // "7.3" or "5" for .mat
  std::vector<std::string> outputs;    // files written (the WAV's sidecar second)
  double fs = 0.0;                     // Hz
  int64_t record_samples = 0;          // N of the input
  int64_t first_sample = 0, rows = 0;  // exported rows [first_sample, first_sample + rows)
  std::vector<ExportedSignal> signals;
  std::optional<PhaseReference> period;
  std::vector<std::string> notes;
  // "drive.wav: 12000 rows x 2 channels (drive /u) of replay.h5, t = 0 .. 12 s, float", the
  // full scales, the phase reference and notes, one line each.
  std::string BriefReport() const;
  // {"command", "input", "input_sha256", "schema", "method", "status", "format", "outputs",
  //  "sample_rate_hz", "n_samples" (the input's), "first_sample", "rows", "start_s", "end_s",
  //  "signals": [{"name", "dataset", "channels": [{"name", "unit", "column", "peak",
  //  "full_scale"}]}], "wav": {"subtype"} | null, "mat_version", "period": {...} | null,
  //  "notes"}; docs/cli.md.
  nlohmann::json ToJson() const;
};

// The WAV sidecar (OUT.wav.json): {"format": "vibiso.export.wav", "version": 1, "wav",
// "sample_rate_hz", "subtype", "sample_meaning", "signal", "dataset", "channels": [{"wav_channel"
// (1-based), "name", "unit", "full_scale", "peak"}], "source": {"path", "sha256", "schema",
// "method", "status"}, "range": {"first_sample", "samples", "start_s", "end_s"}, "phase_reference":
// {...} | null, "command_line", "vibiso_version"}.
nlohmann::json SidecarJson(const SignalsResult& r, const std::string& command_line);

// Reads, selects and writes. Throws UsageError (format, signal, channel, range, --period on a
// per-sample method or a log, --full-scale too small for PCM, an option for another format),
// InputError (unreadable or non-vibiso input, a diverged replay without allow_diverged, a
// missing dataset), OutputError (output is the input, cannot be written). Nothing is written
// on an error.
SignalsResult ExportSignals(const SignalsOptions& options);

}  // namespace vibiso
