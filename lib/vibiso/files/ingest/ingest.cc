#include "vibiso/files/ingest/ingest.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string_view>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/progress.h"
#include "vibiso/core/resources.h"
#include "vibiso/core/toml_text.h"
#include "vibiso/dsp/channel_stats.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/ingest/mat_reader.h"
#include "vibiso/files/ingest/wav_reader.h"

namespace vibiso {
namespace {

enum class Format { kText, kMat, kWav };

std::string IngestTrim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

std::string IngestLower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return IngestLower(path.substr(dot + 1));
}

bool IsNone(const std::string& spec) {
  const std::string t = IngestLower(IngestTrim(spec));
  return t.empty() || t == "none";
}

// Splits "a, b,c" into trimmed tokens; an empty token is a usage error.
std::vector<std::string> SplitList(const std::string& spec, const std::string& option) {
  std::vector<std::string> out;
  size_t i = 0;
  while (true) {
    const size_t j = spec.find(',', i);
    std::string tok =
        IngestTrim(std::string_view(spec).substr(i, j == std::string::npos ? j : j - i));
    if (tok.empty()) {
      throw UsageError(option + ": empty entry in '" + spec +
                       "' (expected a comma-separated list)");
    }
    out.push_back(std::move(tok));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return out;
}

bool ParsePositive(std::string_view s, int* out) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  long long v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || v > 1000000000) return false;
  *out = static_cast<int>(v);
  return true;
}

// "3" or "3-5" -> [first, last] (1-based). False if the text is neither.
bool ParseIndexOrRange(const std::string& tok, int* first, int* last) {
  const size_t dash = tok.find('-');
  if (dash == std::string::npos) {
    if (!ParsePositive(tok, first)) return false;
    *last = *first;
    return true;
  }
  return ParsePositive(IngestTrim(std::string_view(tok).substr(0, dash)), first) &&
         ParsePositive(IngestTrim(std::string_view(tok).substr(dash + 1)), last);
}

std::string AvailableColumns(const std::vector<std::string>& names, int columns) {
  if (names.empty()) {
    return "the file has " + std::to_string(columns) + (columns == 1 ? " column" : " columns") +
           " and no header, so use indices 1.." + std::to_string(columns);
  }
  std::string s = "available: ";
  const int shown = std::min(columns, 24);
  for (int c = 0; c < shown; ++c) {
    if (c) s += ", ";
    s += std::to_string(c + 1) + " '" + names[c] + "'";
  }
  if (shown < columns) s += ", ... (" + std::to_string(columns) + " columns)";
  return s;
}

std::string TomlList(const std::vector<std::string>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + TomlQuote(v[i]);
  return s + "]";
}

// One selected channel: where it comes from in the file, and what it is called in the log.
struct Channel {
  int column = -1;       // text / WAV: 0-based column of the file
  std::string variable;  // .mat: variable name
  int var_col = 0;       // .mat: 0-based column of the variable
  std::string name;
  std::string header_unit;  // text: the unit of a "name [unit]" header, else ""
  std::string label;        // for messages
};

struct Selection {
  std::vector<Channel> u, y, x;
  bool has_x = false;
};

// Rejects a column used twice (within a group or across groups).
class DuplicateCheck {
 public:
  explicit DuplicateCheck(std::string file) : file_(std::move(file)) {}
  void Add(const std::string& key, const std::string& label, const std::string& option) {
    auto [it, fresh] = seen_.emplace(key, option);
    if (!fresh) {
      throw UsageError(file_ + ": " + label + " is selected twice (" +
                       (it->second == option ? "in " + option : it->second + " and " + option) +
                       "); each column can be only one channel");
    }
  }

 private:
  std::string file_;
  std::map<std::string, std::string> seen_;
};

std::vector<Channel> TableChannels(const std::string& spec, const std::string& option,
                                   const std::string& prefix, const std::string& file,
                                   const std::vector<std::string>& names, int columns,
                                   DuplicateCheck* dup) {
  std::vector<Channel> out;
  const std::vector<int> cols = ParseColumnList(spec, names, columns, option, file);
  for (size_t i = 0; i < cols.size(); ++i) {
    Channel ch;
    ch.column = cols[i];
    const bool named = !names.empty() && !names[cols[i]].empty();
    if (named) {
      HeaderField h = SplitHeaderUnit(names[cols[i]]);
      ch.name = std::move(h.name);
      ch.header_unit = std::move(h.unit);
    } else {
      ch.name = prefix + std::to_string(i + 1);
    }
    ch.label =
        "column " + std::to_string(cols[i] + 1) + (named ? " ('" + names[cols[i]] + "')" : "");
    dup->Add("c" + std::to_string(cols[i]), ch.label, option);
    out.push_back(std::move(ch));
  }
  return out;
}

std::vector<Channel> MatChannels(const std::string& spec, const std::string& option,
                                 const MatReader& mat, DuplicateCheck* dup) {
  std::vector<Channel> out;
  if (IsNone(spec)) return out;
  for (const std::string& tok : SplitList(spec, option)) {
    const size_t colon = tok.find(':');
    const std::string var = IngestTrim(std::string_view(tok).substr(0, colon));
    const MatVariable* v = mat.Find(var);
    if (v == nullptr) {
      throw UsageError(mat.path() + ": " + option + ": no variable '" + var +
                       "'; the file has: " + mat.ListVariables());
    }
    if (!v->IsSignal() || v->rows * v->cols == 0) {
      throw UsageError(mat.path() + ": " + option + ": variable " + v->Describe() +
                       " is not a non-empty real numeric N x 1 or N x k array");
    }
    const int k = static_cast<int>(v->channels());
    int first = 1, last = k;
    if (colon != std::string::npos) {
      const std::string cols = IngestTrim(std::string_view(tok).substr(colon + 1));
      if (!ParseIndexOrRange(cols, &first, &last) || first < 1 || last > k || first > last) {
        throw UsageError(mat.path() + ": " + option + ": '" + tok + "': expected " + var +
                         ":COL or " + var + ":A-B with columns in 1.." + std::to_string(k) +
                         " (the variable is " + std::to_string(v->rows) + "x" +
                         std::to_string(v->cols) + "; rows are samples)");
      }
    }
    for (int c = first; c <= last; ++c) {
      Channel ch;
      ch.variable = var;
      ch.var_col = c - 1;
      ch.name = k == 1 ? var : var + "_" + std::to_string(c);
      ch.label = k == 1 ? "variable '" + var + "'" : "'" + var + ":" + std::to_string(c) + "'";
      dup->Add(var + ":" + std::to_string(c - 1), ch.label, option);
      out.push_back(std::move(ch));
    }
  }
  return out;
}

std::vector<std::string> GroupUnits(const std::vector<std::string>& list, const std::string& all,
                                    size_t n, const std::string& option) {
  if (list.empty()) return std::vector<std::string>(n, all);
  if (list.size() == 1) return std::vector<std::string>(n, list[0]);
  if (list.size() == n) return list;
  throw UsageError(option + ": " + std::to_string(list.size()) + " units given for " +
                   std::to_string(n) + (n == 1 ? " channel" : " channels") +
                   "; give one unit for the whole group or one per channel");
}

// The group's names and units: a unit from the command line (`list` for the group, else `all`)
// wins over the header's; where both are given and differ, a note says so.
ChannelSet MakeSet(const std::vector<Channel>& ch, const std::vector<std::string>& list,
                   const std::string& all, const std::string& option,
                   std::vector<std::string>* notes) {
  const std::vector<std::string> given = GroupUnits(list, all, ch.size(), option);
  const std::string source = list.empty() ? "--units" : option;
  ChannelSet s;
  for (size_t i = 0; i < ch.size(); ++i) {
    s.names.push_back(ch[i].name);
    const std::string& header = ch[i].header_unit;
    if (given[i].empty()) {
      s.units.push_back(header);
      continue;
    }
    s.units.push_back(given[i]);
    if (!header.empty() && header != given[i]) {
      notes->push_back(ch[i].name + ": unit '" + given[i] + "' from " + source +
                       " overrides the header's '" + header + "'");
    }
  }
  return s;
}

// Seconds per unit of a time column's header unit ("" = s), or nothing for a non-time unit.
std::optional<double> TimeUnitSeconds(const std::string& unit) {
  if (unit.empty() || unit == "s" || unit == "sec") return 1.0;
  if (unit == "ms") return 1e-3;
  if (unit == "us" || unit == "\u00b5s" || unit == "\u03bcs") return 1e-6;
  if (unit == "ns") return 1e-9;
  return std::nullopt;
}

// Steps kept for the median of a long record: a sample of every stride-th step, the stride
// doubling (and every other kept step dropped) whenever the sample is full. Memory is
// kMedianSampleSteps doubles however long the file is; the median is exact up to that many
// steps and otherwise that of steps spread evenly over the whole record.
constexpr size_t kMedianSampleSteps = size_t{1} << 16;

class StepSample {
 public:
  void Add(double step) {
    if (seen_++ % stride_ != 0) return;
    if (kept_.size() == kMedianSampleSteps) {
      size_t w = 0;
      for (size_t i = 0; i < kept_.size(); i += 2) kept_[w++] = kept_[i];
      kept_.resize(w);
      stride_ *= 2;
      if ((seen_ - 1) % stride_ != 0) return;
    }
    kept_.push_back(step);
  }
  size_t size() const { return kept_.size(); }
  double Median() {
    const size_t n = kept_.size();
    const auto mid = kept_.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(kept_.begin(), mid, kept_.end());
    const double upper = *mid;
    if (n % 2 == 1) return upper;
    const double lower = *std::max_element(kept_.begin(), mid);
    return lower + 0.5 * (upper - lower);
  }

 private:
  std::vector<double> kept_;
  uint64_t seen_ = 0;
  uint64_t stride_ = 1;
};

// First pass over a text file: the times of column `col` (scaled to s), which must increase.
struct TimeScan {
  int64_t rows = 0;
  double first_s = 0.0;
  double last_s = 0.0;
  double median_step_s = 0.0;
  double fs_hz = 0.0;
  int64_t median_sample = 0;
};

// Steps that all lie within this of their median (relative) are one uniform grid whose
// differences only carry the rounding of decimal time stamps parsed to doubles (ulp(t) / step:
// 2e-8 for t = 1e4 s at 10 kHz). The rate is then (N - 1) / (t_last - t_first), which has no
// such rounding, and is rounded to kUniformRateDigits significant digits: the division still
// leaves ~1e-16 relative, far below any DAQ clock's accuracy (ppm), and 2000 Hz reads better
// than 1999.9999999999995 Hz.
constexpr double kUniformStepRelTol = 1e-6;
constexpr int kUniformRateDigits = 12;

[[noreturn]] void NonIncreasingTime(const std::string& file, const std::string& label, int64_t line,
                                    double t, double prev) {
  throw InputError(file + ": line " + std::to_string(line) + ", time column " + label + ": " +
                   RoundTripNumber(t) + " s is not after the previous row's " +
                   RoundTripNumber(prev) + " s; the time column must increase");
}

TimeScan ScanTimes(TableReader* reader, int col, double scale, const std::string& label,
                   Eigen::Index block_rows, bool progress_on) {
  std::vector<int> dest(static_cast<size_t>(reader->columns()), -1);
  dest[col] = 0;
  Eigen::MatrixXd block(block_rows, 1);
  std::vector<int64_t> lines(static_cast<size_t>(block_rows));
  StepSample sample;
  TimeScan scan;
  double prev = 0.0;
  double min_step = 0.0, max_step = 0.0;
  Progress progress("ingest " + reader->path() + " (time column)", reader->file_size(),
                    progress_on);
  while (const Eigen::Index n = reader->ReadBlock(block, dest, lines.data())) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double t = block(i, 0) * scale;
      if (scan.rows == 0) {
        scan.first_s = t;
      } else {
        if (!(t > prev)) NonIncreasingTime(reader->path(), label, lines[i], t, prev);
        const double step = t - prev;
        min_step = scan.rows == 1 ? step : std::min(min_step, step);
        max_step = std::max(max_step, step);
        sample.Add(step);
      }
      prev = t;
      ++scan.rows;
    }
    progress.Update(reader->bytes_consumed());
  }
  progress.Finish();
  scan.last_s = prev;
  if (scan.rows < 2) {
    throw InputError(reader->path() + ": time column " + label + ": " + std::to_string(scan.rows) +
                     (scan.rows == 1 ? " row" : " rows") + "; a rate needs at least 2 time stamps");
  }
  scan.median_sample = static_cast<int64_t>(sample.size());
  scan.median_step_s = sample.Median();
  scan.fs_hz = 1.0 / scan.median_step_s;
  if (max_step - min_step <= kUniformStepRelTol * scan.median_step_s) {
    const double fs = static_cast<double>(scan.rows - 1) / (scan.last_s - scan.first_s);
    char text[40];
    std::snprintf(text, sizeof(text), "%.*g", kUniformRateDigits, fs);
    scan.fs_hz = std::strtod(text, nullptr);
    scan.median_step_s = 1.0 / scan.fs_hz;
  }
  return scan;
}

// Second pass: steps against the median, for the jitter and the gaps.
class StepChecker {
 public:
  StepChecker(const IngestOptions& o, TimeColumnReport* report) : o_(o), r_(report) {}
  void Add(double t, int64_t line) {
    if (n_ == 0) {
      prev_ = t;
      ++n_;
      return;
    }
    if (!(t > prev_)) NonIncreasingTime(o_.input, r_->column, line, t, prev_);
    const double step = t - prev_;
    const double median = r_->median_step_s;
    if (step <= o_.max_gap * median) {
      // Jitter is over the steps that are not gaps (a gap has its own figures).
      const double rel = (step - median) / median;
      r_->jitter_max_rel = std::max(r_->jitter_max_rel, std::abs(rel));
      sum_sq_ += rel * rel;
      ++jitter_steps_;
    } else {
      if (r_->gaps == 0) {
        r_->first_gap_time_s = prev_;
        r_->first_gap_line = line;
      }
      ++r_->gaps;
      r_->largest_gap_s = std::max(r_->largest_gap_s, step);
      if (!o_.allow_gaps) {
        throw InputError(
            o_.input + ": time column " + r_->column + ": gap of " + ShortNumber(step) + " s (" +
            ShortNumber(step / median) + " x the median step " + ShortNumber(median) +
            " s) after t = " + RoundTripNumber(prev_) + " s, at line " + std::to_string(line) +
            "; steps above --max-gap " + ShortNumber(o_.max_gap) +
            " x the median are gaps; pass --allow-gaps to ingest it anyway");
      }
    }
    prev_ = t;
    ++n_;
  }
  int64_t rows() const { return n_; }
  void Finish() {
    r_->jitter_rms_rel =
        jitter_steps_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(jitter_steps_)) : 0.0;
  }

 private:
  const IngestOptions& o_;
  TimeColumnReport* r_;
  int64_t n_ = 0;
  int64_t jitter_steps_ = 0;
  double prev_ = 0.0;
  double sum_sq_ = 0.0;
};

// A number of Hz, or nothing when the text is not a number.
std::optional<double> ParseHz(const std::string& text) {
  const std::string t = IngestTrim(text);
  double v = 0;
  const char* b = t.data();
  const char* e = b + t.size();
  if (b < e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  if (t.empty() || r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

std::string Percent(double rel) { return ShortNumber(100.0 * rel, 3) + " %"; }

void CheckHz(double fs, const std::string& text) {
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw UsageError("--fs: expected a positive sample rate in Hz, got '" + text + "'");
  }
}

std::string ResolvedToml(const IngestOptions& o, const IngestResult& r) {
  std::string s = IngestOptionsToml(o);
  s += "\n[ingest.resolved]\n";
  s += "format = " + TomlQuote(r.format) + "\n";
  s += "format_detail = " + TomlQuote(r.format_detail) + "\n";
  s += "fs_hz = " + FormatNumber(r.fs) + "\n";
  s += "input_names = " + TomlList(r.u.names) + "\n";
  s += "output_names = " + TomlList(r.y.names) + "\n";
  if (r.x) s += "reference_names = " + TomlList(r.x->names) + "\n";
  if (r.time) {
    s += "time_column = " + TomlQuote(r.time->column) + "\n";
    s += "time_unit = " + TomlQuote(r.time->unit) + "\n";
    s += "time_rows = " + std::to_string(r.time->rows_in) + "\n";
    s += "time_median_step_s = " + FormatNumber(r.time->median_step_s) + "\n";
    s += "time_fs_hz = " + FormatNumber(r.time->fs_hz) + "\n";
    s += std::string("resampled = ") + (r.time->resampled ? "true" : "false") + "\n";
  }
  return s;
}

}  // namespace

std::string TimeColumnReport::Summary() const {
  std::string s = "time: column " + column + ", median step " + ShortNumber(median_step_s) +
                  " s (" + ShortNumber(fs_hz) + " Hz); jitter max " + Percent(jitter_max_rel) +
                  ", rms " + Percent(jitter_rms_rel) + " of the step; ";
  if (gaps == 0) {
    s += "no gaps above " + ShortNumber(max_gap) + " x the median step";
  } else {
    s += std::to_string(gaps) + (gaps == 1 ? " gap" : " gaps") + " above " + ShortNumber(max_gap) +
         " x the median step (largest " + ShortNumber(largest_gap_s) +
         " s, first after t = " + RoundTripNumber(first_gap_time_s) + " s, line " +
         std::to_string(first_gap_line) + ")";
  }
  s += resampled ? "; resampled from " + std::to_string(rows_in) +
                       " rows onto a uniform grid by linear interpolation"
                 : "; rows taken as uniform samples (no --resample)";
  return s;
}

bool IngestOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (input.empty()) return fail("ingest: no input file given");
  if (output.empty()) return fail("-o: no output file given");
  if (IngestTrim(outputs).empty() || IsNone(outputs)) {
    return fail("--outputs: at least one sensor column is required");
  }
  if (IngestTrim(inputs).empty()) {
    return fail("--inputs: give the actuator columns, or 'none' for an output-only record");
  }
  if (!(max_gap > 1.0) || !std::isfinite(max_gap)) {
    return fail("--max-gap: expected a multiple of the median step > 1, got " +
                RoundTripNumber(max_gap));
  }
  const bool has_time = !IsNone(time_column);
  if (resample && !has_time) return fail("--resample: needs --time-column");
  if (allow_gaps && !has_time) return fail("--allow-gaps: needs --time-column");
  std::string w;
  if (!table.IsValid(&w)) return fail(w);
  if (!write.IsValid(&w)) return fail(w);
  return true;
}

std::vector<int> ParseColumnList(const std::string& spec, const std::vector<std::string>& names,
                                 int columns, const std::string& option, const std::string& file) {
  std::vector<int> out;
  if (IsNone(spec)) return out;
  for (const std::string& tok : SplitList(spec, option)) {
    bool found = false;
    for (size_t c = 0; c < names.size(); ++c) {
      if (names[c] == tok) {
        out.push_back(static_cast<int>(c));
        found = true;
        break;
      }
    }
    if (found) continue;
    // The bare name of a "name [unit]" header.
    int bare = -1;
    for (size_t c = 0; c < names.size(); ++c) {
      if (SplitHeaderUnit(names[c]).name != tok) continue;
      if (bare >= 0) {
        throw UsageError(file + ": " + option + ": '" + tok + "' names column " +
                         std::to_string(bare + 1) + " ('" + names[bare] + "') and column " +
                         std::to_string(c + 1) + " ('" + names[c] +
                         "'); give the full header text");
      }
      bare = static_cast<int>(c);
    }
    if (bare >= 0) {
      out.push_back(bare);
      continue;
    }
    int first = 0, last = 0;
    if (!ParseIndexOrRange(tok, &first, &last)) {
      throw UsageError(file + ": " + option + ": no column '" + tok + "'; " +
                       AvailableColumns(names, columns));
    }
    if (first < 1 || last > columns || first > last) {
      throw UsageError(file + ": " + option + ": column " + tok + " is out of range; " +
                       AvailableColumns(names, columns));
    }
    for (int c = first; c <= last; ++c) out.push_back(c - 1);
  }
  return out;
}

std::vector<std::string> SplitUnitList(const std::string& text) {
  std::vector<std::string> out;
  if (IngestTrim(text).empty()) return out;
  size_t i = 0;
  while (true) {
    const size_t j = text.find(',', i);
    out.push_back(IngestTrim(std::string_view(text).substr(i, j == std::string::npos ? j : j - i)));
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return out;
}

std::string IngestOptionsToml(const IngestOptions& o) {
  std::string s = "[ingest]\n";
  s += "input = " + TomlQuote(o.input) + "\n";
  s += "output = " + TomlQuote(o.output) + "\n";
  s += "fs = " + TomlQuote(o.fs) + "\n";
  s += "inputs = " + TomlQuote(o.inputs) + "\n";
  s += "outputs = " + TomlQuote(o.outputs) + "\n";
  s += "reference = " + TomlQuote(o.reference) + "\n";
  s += "units = " + TomlQuote(o.units) + "\n";
  s += "input_units = " + TomlList(o.input_units) + "\n";
  s += "output_units = " + TomlList(o.output_units) + "\n";
  s += "reference_units = " + TomlList(o.reference_units) + "\n";
  s += "delimiter = " + TomlQuote(ToString(o.table.delimiter)) + "\n";
  s += "header = " + TomlQuote(ToString(o.table.header)) + "\n";
  s += "skip_rows = " + std::to_string(o.table.skip_rows) + "\n";
  s += "comment = " + TomlQuote(CommentToString(o.table.comment)) + "\n";
  s += std::string("decimal_comma = ") + (o.table.decimal_comma ? "true" : "false") + "\n";
  s += "time_column = " + TomlQuote(o.time_column) + "\n";
  s += "max_gap = " + FormatNumber(o.max_gap) + "\n";
  s += std::string("allow_gaps = ") + (o.allow_gaps ? "true" : "false") + "\n";
  s += std::string("resample = ") + (o.resample ? "true" : "false") + "\n";
  s += "chunk_rows = " + std::to_string(o.write.chunk_rows) + "\n";
  s += "compression = " + std::to_string(o.write.compression) + "\n";
  return s;
}

std::string IngestResult::BriefReport() const {
  std::string s = output + ": " + std::to_string(rows) + " rows x (" + std::to_string(u.size()) +
                  " u, " + std::to_string(y.size()) + " y";
  if (x) s += ", " + std::to_string(x->size()) + " x";
  s += ") at " + RoundTripNumber(fs) + " Hz (" + RoundTripNumber(duration_s) + " s) from " + input +
       " (" + format_detail + ")";
  if (time) s += "\n" + time->Summary();
  for (const auto& n : notes) s += "\nnote: " + n;
  return s;
}

IngestResult Ingest(const IngestOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw UsageError(why);
  const std::string& in = o.input;

  struct stat st {};
  if (stat(in.c_str(), &st) != 0) throw InputError(in + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(in + ": is a directory, expected a data file");
  if (o.output == in || SameFile(in, o.output)) {
    throw OutputError(o.output + ": output path is the same file as input " + in +
                      "; choose another -o so the input is not overwritten");
  }

  IngestResult r;
  r.input = in;
  r.output = o.output;
  r.bytes_read = static_cast<int64_t>(st.st_size);

  const std::string ext = Extension(in);
  Format format = Format::kText;
  if (LooksLikeMatFile(in)) {
    format = Format::kMat;
  } else if (LooksLikeSoundFile(in)) {
    format = Format::kWav;
  } else if (ext == "mat") {
    throw InputError(in +
                     ": not a MATLAB v5/v7.3 MAT-file (no 'MATLAB ... MAT-file' header; v4 "
                     "files are not supported, re-save with save -v7 or -v7.3)");
  } else if (ext == "wav" || ext == "flac" || ext == "aif" || ext == "aiff") {
    throw InputError(in + ": not a sound file (no RIFF/WAVE, AIFF or FLAC signature)");
  } else if (st.st_size >= 8) {
    std::FILE* f = std::fopen(in.c_str(), "rb");
    unsigned char sig[8] = {};
    if (f) {
      (void)std::fread(sig, 1, sizeof(sig), f);
      std::fclose(f);
    }
    if (std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0) {
      throw InputError(in +
                       ": is an HDF5 file (a vibiso log already?), expected CSV, .dat, "
                       ".mat or WAV");
    }
  }

  // Open the source and resolve the columns against it.
  std::unique_ptr<TableReader> table;
  std::unique_ptr<MatReader> mat;
  std::unique_ptr<WavReader> wav;
  Selection sel;
  DuplicateCheck dup(in);
  double fs = 0;
  const std::optional<double> fs_number = ParseHz(o.fs);
  const bool has_x = !IsNone(o.reference);
  const bool has_time = !IsNone(o.time_column);
  int time_col = -1;
  double time_scale = 1.0;  // s per unit of the time column
  const Eigen::Index block_rows = static_cast<Eigen::Index>(o.write.chunk_rows);

  if (has_time && format != Format::kText) {
    throw UsageError(
        "--time-column: only for text input; " + in + " is a " +
        (format == Format::kMat ? "MAT-file (give --fs)" : "sound file with its own rate"));
  }
  if (format == Format::kText) {
    table = std::make_unique<TableReader>(in, o.table);
    const auto& names = table->column_names();
    const int cols = table->columns();
    if (has_time) {
      const std::vector<int> tc = ParseColumnList(o.time_column, names, cols, "--time-column", in);
      if (tc.size() != 1) {
        throw UsageError(in + ": --time-column: '" + o.time_column + "' selects " +
                         std::to_string(tc.size()) + " columns; give one");
      }
      time_col = tc[0];
      r.time.emplace();
      r.time->column = table->ColumnLabel(time_col);
      const std::string unit =
          table->has_header() ? SplitHeaderUnit(table->column_names()[time_col]).unit : "";
      const std::optional<double> scale = TimeUnitSeconds(unit);
      if (!scale) {
        throw UsageError(in + ": --time-column: column " + r.time->column + " has the unit '" +
                         unit + "', not a time (s, ms, us or ns)");
      }
      time_scale = *scale;
      r.time->unit = unit.empty() || unit == "sec" ? "s" : unit;
      r.time->max_gap = o.max_gap;
      r.time->resampled = o.resample;
      dup.Add("c" + std::to_string(time_col), "column " + r.time->column, "--time-column");
    }
    sel.u = TableChannels(o.inputs, "--inputs", "u", in, names, cols, &dup);
    sel.y = TableChannels(o.outputs, "--outputs", "y", in, names, cols, &dup);
    if (has_x) sel.x = TableChannels(o.reference, "--reference", "x", in, names, cols, &dup);
    r.format = "text";
    r.format_detail = std::string(table->delimiter() == Delimiter::kComma       ? "comma"
                                  : table->delimiter() == Delimiter::kSemicolon ? "semicolon"
                                  : table->delimiter() == Delimiter::kTab       ? "tab"
                                                                                : "whitespace") +
                      "-separated text, " + (table->has_header() ? "header" : "no header") + ", " +
                      std::to_string(cols) + (cols == 1 ? " column" : " columns");
    if (IngestTrim(o.fs).empty() && !has_time) {
      throw UsageError("--fs: required for text input (" + in +
                       " does not record its sample rate); give it in Hz, or a --time-column");
    }
    if (!IngestTrim(o.fs).empty()) {
      if (!fs_number) {
        throw UsageError("--fs: expected a positive sample rate in Hz, got '" + o.fs + "'");
      }
      fs = *fs_number;
      CheckHz(fs, o.fs);
    }
    if (has_time) {
      // First pass: the times alone; the second pass (a fresh reader) streams the data.
      const TimeScan scan =
          ScanTimes(table.get(), time_col, time_scale, r.time->column, block_rows, o.progress);
      TimeColumnReport& t = *r.time;
      t.rows_in = scan.rows;
      t.start_s = scan.first_s;
      t.end_s = scan.last_s;
      t.median_step_s = scan.median_step_s;
      t.median_sample = scan.median_sample;
      t.fs_hz = scan.fs_hz;
      if (!(t.fs_hz > 0.0) || !std::isfinite(t.fs_hz)) {
        throw InputError(in + ": time column " + t.column + ": median step " +
                         RoundTripNumber(t.median_step_s) + " s gives no finite rate");
      }
      if (fs > 0) {
        if (std::abs(fs - t.fs_hz) > kFsAgreementRelTol * t.fs_hz) {
          throw UsageError("--fs " + IngestTrim(o.fs) + " disagrees with --time-column " +
                           IngestTrim(o.time_column) +
                           " (1 / median step = " + ShortNumber(t.fs_hz, 9) + " Hz) by more than " +
                           ShortNumber(kFsAgreementRelTol) +
                           " relative; leave --fs out to use "
                           "the time column's rate");
        }
      } else {
        fs = t.fs_hz;
      }
      table = std::make_unique<TableReader>(in, o.table);
    }
  } else if (format == Format::kMat) {
    mat = std::make_unique<MatReader>(in);
    sel.u = MatChannels(o.inputs, "--inputs", *mat, &dup);
    sel.y = MatChannels(o.outputs, "--outputs", *mat, &dup);
    if (has_x) sel.x = MatChannels(o.reference, "--reference", *mat, &dup);
    r.format = "mat";
    r.format_detail = "MAT-file v" + mat->version();
    if (IngestTrim(o.fs).empty()) {
      throw UsageError(
          "--fs: required for .mat input: a rate in Hz or the name of a scalar "
          "variable holding it (variables: " +
          mat->ListVariables() + ")");
    }
    if (fs_number) {
      fs = *fs_number;
    } else {
      const std::string var = IngestTrim(o.fs);
      const MatVariable* v = mat->Find(var);
      if (v == nullptr || !v->IsSignal() || v->rows != 1 || v->cols != 1) {
        throw UsageError("--fs: '" + o.fs + "' is neither a number of Hz nor a numeric scalar " +
                         "variable of " + in + " (variables: " + mat->ListVariables() + ")");
      }
      fs = mat->ReadScalar(var);
      if (!(fs > 0) || !std::isfinite(fs)) {
        throw InputError(in + ": variable '" + var + "' = " + RoundTripNumber(fs) +
                         " is not a positive sample rate in Hz");
      }
    }
    CheckHz(fs, o.fs);
  } else {
    wav = std::make_unique<WavReader>(in);
    std::vector<std::string> none;
    const int cols = wav->channels();
    sel.u = TableChannels(o.inputs, "--inputs", "u", in, none, cols, &dup);
    sel.y = TableChannels(o.outputs, "--outputs", "y", in, none, cols, &dup);
    if (has_x) sel.x = TableChannels(o.reference, "--reference", "x", in, none, cols, &dup);
    r.format = "wav";
    r.format_detail = wav->format_name() + ", " + wav->encoding_name() + ", " +
                      std::to_string(cols) + (cols == 1 ? " channel" : " channels");
    fs = wav->fs();
    if (!IngestTrim(o.fs).empty()) {
      if (!fs_number) {
        throw UsageError("--fs: expected a positive sample rate in Hz, got '" + o.fs + "'");
      }
      CheckHz(*fs_number, o.fs);
      if (std::abs(*fs_number - fs) > 1e-9 * fs) {
        throw UsageError("--fs " + IngestTrim(o.fs) + " disagrees with the sample rate of " + in +
                         " (" + RoundTripNumber(fs) +
                         " Hz); leave --fs out to use the file's rate");
      }
    }
  }
  sel.has_x = has_x;
  if (sel.y.empty()) throw UsageError("--outputs: at least one sensor column is required");

  r.fs = fs;
  std::vector<std::string> unit_notes;
  r.u = MakeSet(sel.u, o.input_units, o.units, "--input-units", &unit_notes);
  r.y = MakeSet(sel.y, o.output_units, o.units, "--output-units", &unit_notes);
  if (has_x) {
    r.x = MakeSet(sel.x, o.reference_units, o.units, "--reference-units", &unit_notes);
  } else if (!o.reference_units.empty()) {
    throw UsageError("--reference-units: given, but there is no --reference");
  }

  // Channel names within a group must be unique (two header columns may share a name).
  for (const auto* group : {&sel.u, &sel.y, &sel.x}) {
    std::map<std::string, const Channel*> names;
    for (const auto& c : *group) {
      auto [it, fresh] = names.emplace(c.name, &c);
      if (!fresh) {
        throw InputError(in + ": " + it->second->label + " and " + c.label +
                         " have the same name; a log needs unique channel names");
      }
    }
  }

  const int m = static_cast<int>(sel.u.size());
  const int q = static_cast<int>(sel.y.size());
  const int nx = static_cast<int>(sel.x.size());
  const int width = m + q + nx;

  Provenance prov;
  prov.command_line = o.command_line;
  prov.inputs.push_back({in, Sha256File(in)});
  r.input_sha256 = prov.inputs.back().sha256;
  prov.options = ResolvedToml(o, r);

  Eigen::MatrixXd block(block_rows, width);
  // The log's size is known before the second pass when a time column was read (resampling
  // can make far more rows than the file has): refuse it up front when the disk cannot hold it.
  // Deflate makes it smaller by an unknown factor: then it is not checked.
  if (r.time && o.write.compression == 0) {
    const double rows = o.resample ? std::floor((r.time->end_s - r.time->start_s) * fs + 1e-9) + 1.0
                                   : static_cast<double>(r.time->rows_in);
    const std::string what = o.resample ? "ingest: --resample at " + ShortNumber(fs) + " Hz over " +
                                              ShortNumber(r.time->end_s - r.time->start_s) +
                                              " s of " + in + " (" + ShortNumber(rows) + " rows)"
                                        : "ingest: " + ShortNumber(rows) + " rows of " + in;
    CheckDiskFor(rows * width * static_cast<double>(sizeof(double)), o.output,
                 what + " x " + std::to_string(width) + " channels",
                 o.resample ? "lower --fs, free some space or write elsewhere with -o"
                            : "free some space or write elsewhere with -o");
  }
  LogWriter writer(o.output, fs, r.u, r.y, r.x, prov, o.write, {in});
  ChannelStatsAccumulator stats(width);
  auto append_rows = [&](const Eigen::Ref<const Eigen::MatrixXd>& rows) {
    writer.Append(rows.leftCols(m), rows.middleCols(m, q), rows.rightCols(nx));
    stats.Add(rows);
  };
  auto append = [&](Eigen::Index n) { append_rows(block.topRows(n)); };
  std::vector<const Channel*> ordered;
  for (const auto* group : {&sel.u, &sel.y, &sel.x}) {
    for (const auto& c : *group) ordered.push_back(&c);
  }

  if (table && has_time) {
    // The channels go to columns 0..width-1 of `raw`, the time to column `width`.
    std::vector<int> dest(static_cast<size_t>(table->columns()), -1);
    for (int j = 0; j < width; ++j) dest[ordered[j]->column] = j;
    dest[time_col] = width;
    Eigen::MatrixXd raw(block_rows, width + 1);
    std::vector<int64_t> lines(static_cast<size_t>(block_rows));
    StepChecker steps(o, &*r.time);
    // Resampling: grid time t0 + k h for k < grid_rows, each between the carried-over previous
    // row (t_prev, prev) and the current one.
    const double t0 = r.time->start_s;
    const double h = 1.0 / fs;
    const double span = (r.time->end_s - t0) * fs;  // grid steps to the last time
    // A grid time within 1e-9 of a step of the last time is kept (rounding of the product).
    const double grid_last = std::floor(span + 1e-9);
    if (o.resample && !(grid_last < 1e12)) {
      throw InputError(in + ": time column " + r.time->column + ": resampling " +
                       ShortNumber(span) + " steps of 1 / " + ShortNumber(fs) +
                       " Hz is too many (more than 1e12)");
    }
    const int64_t grid_rows = o.resample ? static_cast<int64_t>(grid_last) + 1 : 0;
    int64_t k = 0;
    Eigen::Index out_n = 0;
    Eigen::RowVectorXd prev(width);
    double t_prev = 0.0;
    auto emit = [&](const Eigen::Ref<const Eigen::RowVectorXd>& row) {
      block.row(out_n) = row;
      ++k;
      if (++out_n == block_rows) {
        append(out_n);
        r.rows += out_n;
        out_n = 0;
      }
    };
    Progress progress("ingest " + in, table->file_size(), o.progress);
    while (const Eigen::Index n = table->ReadBlock(raw, dest, lines.data())) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double t = raw(i, width) * time_scale;
        const bool first = steps.rows() == 0;
        steps.Add(t, lines[i]);
        if (!o.resample) continue;
        const auto row = raw.row(i).head(width);
        if (first) {
          emit(row);  // grid time t0 is this row's time
        } else {
          while (k < grid_rows) {
            const double tg = t0 + static_cast<double>(k) * h;
            if (tg > t) break;
            const double w = std::clamp((tg - t_prev) / (t - t_prev), 0.0, 1.0);
            // (1 - w) a + w b: exactly a at w = 0 and exactly b at w = 1.
            emit((1.0 - w) * prev + w * row);
          }
        }
        prev = row;
        t_prev = t;
      }
      if (!o.resample) {
        append_rows(raw.topRows(n).leftCols(width));
        r.rows += n;
      }
      progress.Update(table->bytes_consumed());
    }
    if (steps.rows() != r.time->rows_in) {
      throw InputError(in + ": changed while being read (" + std::to_string(r.time->rows_in) +
                       " rows in the first pass, " + std::to_string(steps.rows()) +
                       " in the second)");
    }
    // Grid times past the last row only by rounding take the last row's values.
    while (o.resample && k < grid_rows) emit(prev);
    if (out_n > 0) {
      append(out_n);
      r.rows += out_n;
    }
    steps.Finish();
    progress.Finish();
  } else if (table || wav) {
    const int file_cols = table ? table->columns() : wav->channels();
    std::vector<int> dest(static_cast<size_t>(file_cols), -1);
    for (int j = 0; j < width; ++j) dest[ordered[j]->column] = j;
    Progress progress("ingest " + in, table ? table->file_size() : wav->frames(), o.progress);
    while (true) {
      const Eigen::Index n = table ? table->ReadBlock(block, dest) : wav->ReadBlock(block, dest);
      if (n == 0) break;
      append(n);
      r.rows += n;
      progress.Update(table ? table->bytes_consumed() : wav->frames_read());
    }
    progress.Finish();
    if (r.rows == 0) {
      if (table) {
        throw InputError(in + ": header only, no data rows after line " +
                         std::to_string(table->line_number()));
      }
      throw InputError(in + ": the sound file holds no samples");
    }
  } else {
    // matio reads a variable whole; each selected variable is loaded once and then streamed
    // into the log block by block.
    std::map<std::string, Eigen::MatrixXd> vars;
    Eigen::Index n_rows = -1;
    std::string first_var;
    for (const Channel* c : ordered) {
      if (vars.count(c->variable)) continue;
      Eigen::MatrixXd v = mat->ReadSignal(c->variable);
      if (n_rows >= 0 && v.rows() != n_rows) {
        throw InputError(in + ": variable '" + c->variable + "' has " + std::to_string(v.rows()) +
                         " samples but '" + first_var + "' has " + std::to_string(n_rows) +
                         "; all selected variables must have the same length");
      }
      if (n_rows < 0) {
        n_rows = v.rows();
        first_var = c->variable;
      }
      vars.emplace(c->variable, std::move(v));
    }
    std::vector<const Eigen::MatrixXd*> src;
    for (const Channel* c : ordered) src.push_back(&vars.at(c->variable));
    Progress progress("ingest " + in, n_rows, o.progress);
    for (Eigen::Index k = 0; k < n_rows; k += block_rows) {
      const Eigen::Index n = std::min(block_rows, n_rows - k);
      for (int j = 0; j < width; ++j) {
        block.col(j).head(n) = src[j]->col(ordered[j]->var_col).segment(k, n);
      }
      append(n);
      r.rows += n;
      progress.Update(r.rows);
    }
    progress.Finish();
  }

  r.duration_s = static_cast<double>(r.rows) / fs;
  writer.Close();
  r.notes = std::move(unit_notes);
  const std::vector<ChannelStats> all = stats.Finish();
  size_t first = 0;
  for (const ChannelSet* set : {&r.u, &r.y, r.x ? &*r.x : nullptr}) {
    if (set == nullptr) continue;
    const std::vector<ChannelStats> part(
        all.begin() + static_cast<std::ptrdiff_t>(first),
        all.begin() + static_cast<std::ptrdiff_t>(first + set->size()));
    for (const std::string& n :
         DataQualityNotes(set->names, set->units, part, "; identify --detrend removes it",
                          "; identify --detrend linear removes it")) {
      r.notes.push_back(n);
    }
    first += set->size();
  }
  return r;
}

}  // namespace vibiso
