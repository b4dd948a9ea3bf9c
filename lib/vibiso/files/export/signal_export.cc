#include "vibiso/files/export/signal_export.h"

#include <matio.h>
#include <sndfile.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/version.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/checksum.h"
#include "vibiso/files/file_info.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/ingest/ingest.h"
#include "vibiso/files/isolated_read.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
// Named rather than anonymous: in the unity build this file shares a translation unit with the
// other files/ sources, whose anonymous-namespace helpers (Lower, ...) would clash.
namespace signal_export_internal {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string TrimSpaces(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// One signal of the table in the header: its name, the dataset of a replay file and of a log
// ("" = not in that kind of file).
struct SignalKind {
  const char* name;
  const char* replay_dataset;
  const char* log_dataset;
};
constexpr SignalKind kSignalKinds[] = {
    {"drive", "u", "u"},          {"sensors", "y", "y"},   {"uncontrolled", "uncontrolled", ""},
    {"command", "u_command", ""}, {"reference", "x", "x"},
};

const SignalKind& FindSignalKind(const std::string& name) {
  for (const SignalKind& k : kSignalKinds) {
    if (name == k.name) return k;
  }
  throw UsageError("--signals: unknown signal '" + name +
                   "'; expected drive, sensors, uncontrolled, command or reference");
}

// "A:B" with either side possibly empty. Returns false when the text is not of that form.
bool SplitSpan(const std::string& text, std::string* a, std::string* b) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos) return false;
  *a = TrimSpaces(text.substr(0, colon));
  *b = TrimSpaces(text.substr(colon + 1));
  return true;
}

bool ParseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *v);
  return ec == std::errc() && p == end && std::isfinite(*v);
}

bool ParseInt(const std::string& s, int64_t* v) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *v);
  return ec == std::errc() && p == end;
}

// Rows [*first, *last) of a record of n samples at fs selected by --range and --samples.
void SelectRows(const SignalsOptions& o, const std::string& path, int64_t n, double fs,
                int64_t* first, int64_t* last) {
  *first = 0;
  *last = n;
  const double duration = static_cast<double>(n) / fs;
  if (!o.range.empty()) {
    std::string a, b;
    if (!SplitSpan(o.range, &a, &b))
      throw UsageError("--range '" + o.range + "': expected T0:T1 in seconds (e.g. 2:10, 2:)");
    double t0 = 0.0, t1 = duration;
    if ((!a.empty() && !ParseDouble(a, &t0)) || (!b.empty() && !ParseDouble(b, &t1)))
      throw UsageError("--range '" + o.range + "': expected T0:T1 in seconds (e.g. 2:10, 2:)");
    // Half a sample of slack at the end: "0:12" on a 12 s record is the whole record.
    if (t0 < 0 || t1 > duration + 0.5 / fs || !(t0 < t1)) {
      throw UsageError(path + ": --range " + o.range +
                       " is outside the record, which is 0:" + ShortNumber(duration) + " s (" +
                       std::to_string(n) + " samples at " + ShortNumber(fs) + " Hz), or empty");
    }
    // Samples k with t0 <= k / fs < t1; the 1e-9 keeps "2" meaning sample 2 fs when 2 fs is
    // an integer computed with rounding error.
    *first = std::max<int64_t>(*first, static_cast<int64_t>(std::ceil(t0 * fs - 1e-9)));
    *last = std::min<int64_t>(*last, static_cast<int64_t>(std::ceil(t1 * fs - 1e-9)));
  }
  if (!o.samples.empty()) {
    std::string a, b;
    int64_t k0 = 0, k1 = n;
    if (!SplitSpan(o.samples, &a, &b) || (!a.empty() && !ParseInt(a, &k0)) ||
        (!b.empty() && !ParseInt(b, &k1)))
      throw UsageError("--samples '" + o.samples +
                       "': expected K0:K1, 0-based sample indices, K1 excluded (e.g. 0:1000)");
    if (k0 < 0 || k1 > n || k0 >= k1) {
      throw UsageError(path + ": --samples " + o.samples +
                       " is outside the record, which has samples 0:" + std::to_string(n) +
                       " (K1 excluded), or empty");
    }
    *first = std::max(*first, k0);
    *last = std::min(*last, k1);
  }
  if (*first >= *last) {
    throw UsageError(path + ": --range " + o.range + " and --samples " + o.samples +
                     " select no sample in common");
  }
}

double Rms(const Eigen::MatrixXd& m) {
  return m.size() == 0 ? 0.0 : std::sqrt(m.squaredNorm() / static_cast<double>(m.size()));
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// A CSV header field: "name [unit]", quoted (RFC 4180, inner quotes doubled) when a name or
// unit holds a comma, quote or line break, so the header keeps one field per column.
std::string Label(const ExportedSignal& s, size_t c, bool qualified) {
  const std::string text =
      (qualified ? s.name + ":" : "") + s.channel_names[c] + " [" + s.units[c] + "]";
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string q = "\"";
  for (char ch : text) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// The exported rows of every selected signal, read block by block from the input datasets.
class ExportRows {
 public:
  ExportRows(std::vector<h5::Dataset> sets, std::vector<std::vector<int>> columns, int64_t first,
             int64_t rows, int64_t block)
      : sets_(std::move(sets)),
        columns_(std::move(columns)),
        first_(first),
        rows_(rows),
        block_rows_(block) {}
  int64_t rows() const { return rows_; }
  int64_t block_rows() const { return block_rows_; }
  // Rows [offset, offset + count) of the export (offset 0 = its first row), one matrix per
  // signal with its selected columns in export order.
  void Read(int64_t offset, int64_t count, std::vector<Eigen::MatrixXd>* out) {
    out->resize(sets_.size());
    for (size_t i = 0; i < sets_.size(); ++i) {
      sets_[i].ReadRows(first_ + offset, count, &block_, &buffer_);
      Eigen::MatrixXd& m = (*out)[i];
      m.resize(count, static_cast<Eigen::Index>(columns_[i].size()));
      for (size_t c = 0; c < columns_[i].size(); ++c)
        m.col(static_cast<Eigen::Index>(c)) = block_.col(columns_[i][c]);
      if (!m.allFinite())
        throw InputError(sets_[i].Where() + ": holds NaN or Inf in the exported rows");
    }
  }

 private:
  std::vector<h5::Dataset> sets_;
  std::vector<std::vector<int>> columns_;
  int64_t first_ = 0, rows_ = 0, block_rows_ = 1;
  Eigen::MatrixXd block_;
  std::vector<double> buffer_;
};

// ---------------------------------------------------------------------------------------------
// Writers. Each writes to a temporary path and throws OutputError naming `target`.

void WriteCsv(const std::string& temp, const std::string& target, const SignalsResult& r,
              ExportRows& rows) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(temp.c_str(), "wb"), &std::fclose);
  if (!f) throw OutputError(target + ": cannot create: " + std::strerror(errno));
  std::string text;
  if (r.period) {
    const PhaseReference& p = *r.period;
    std::vector<std::string> what;
    for (const auto& s : r.signals) what.push_back(s.name + " (" + s.dataset + ")");
    text += "# vibiso export signals: " + Join(what, ", ") + " of " + r.input + " (sha256 " +
            r.input_sha256 + ")\n";
    text += "# period_samples = " + std::to_string(p.period_samples) + "\n";
    text += "# period_s = " + RoundTripNumber(p.period_s) + "\n";
    text += "# period_start_sample = " + std::to_string(p.start_sample) + "\n";
    text += "# period_start_s = " + RoundTripNumber(p.start_s) + "\n";
    text += "# phase_reference: " + p.Statement(r.method) + "\n";
  }
  const bool qualified = r.signals.size() > 1;
  text += "time [s]";
  for (const auto& s : r.signals) {
    for (size_t c = 0; c < s.channel_names.size(); ++c) text += "," + Label(s, c, qualified);
  }
  text += "\n";
  // The shortest text that reads back as the same double (std::to_chars; %.17g would also
  // round-trip, with up to two more digits a value).
  char buf[32];
  auto put = [&](double v) {
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    text.append(buf, res.ptr);
  };
  std::vector<Eigen::MatrixXd> data;
  for (int64_t k0 = 0; k0 < rows.rows(); k0 += rows.block_rows()) {
    const int64_t n = std::min(rows.block_rows(), rows.rows() - k0);
    rows.Read(k0, n, &data);
    for (int64_t i = 0; i < n; ++i) {
      put(static_cast<double>(r.first_sample + k0 + i) / r.fs);
      for (const Eigen::MatrixXd& m : data) {
        for (Eigen::Index c = 0; c < m.cols(); ++c) {
          text += ',';
          put(m(i, c));
        }
      }
      text += '\n';
    }
    if (std::fwrite(text.data(), 1, text.size(), f.get()) != text.size())
      throw OutputError(target + ": write failed: " + std::strerror(errno));
    text.clear();
  }
  std::FILE* raw = f.release();
  if (std::fclose(raw) != 0) throw OutputError(target + ": write failed: " + std::strerror(errno));
}

int Bits(WavSubtype s) { return s == WavSubtype::kPcm16 ? 16 : s == WavSubtype::kPcm24 ? 24 : 0; }

std::string WavComment(const SignalsResult& r) {
  const ExportedSignal& s = r.signals[0];
  std::string c = "vibiso export signals: " + s.name + " (" + s.dataset + ") of " + r.input +
                  " (sha256 " + r.input_sha256 + "); sample value 1.0 = full scale:";
  for (size_t i = 0; i < s.channel_names.size(); ++i) {
    c += " ch" + std::to_string(i + 1) + " " + s.channel_names[i] + " = " +
         RoundTripNumber(s.full_scale[i]) + " " + s.units[i] + ";";
  }
  c += " fs " + RoundTripNumber(r.fs) + " Hz; record samples " + std::to_string(r.first_sample) +
       ":" + std::to_string(r.first_sample + r.rows) + " (t0 " +
       RoundTripNumber(static_cast<double>(r.first_sample) / r.fs) + " s)";
  if (r.period) c += "; phase reference: " + r.period->Statement(r.method);
  return c;
}

void WriteWav(const std::string& temp, const std::string& target, const SignalsResult& r,
              ExportRows& rows) {
  const ExportedSignal& s = r.signals[0];
  const WavSubtype sub = r.wav_subtype.value_or(kDefaultWavSubtype);
  const auto c = static_cast<Eigen::Index>(s.channel_names.size());
  // RIFF sizes are 32-bit: data of 4 GB or more goes into RF64 (EBU Tech 3306), which
  // libsndfile and vibiso ingest read the same way.
  const int bytes = sub == WavSubtype::kPcm16 ? 2 : sub == WavSubtype::kPcm24 ? 3 : 4;
  const bool rf64 =
      static_cast<double>(rows.rows()) * static_cast<double>(c) * bytes > 4294967295.0 - (1 << 20);
  SF_INFO info{};
  info.samplerate = static_cast<int>(std::lround(r.fs));
  info.channels = static_cast<int>(c);
  info.format =
      (rf64 ? SF_FORMAT_RF64 : SF_FORMAT_WAV) | (sub == WavSubtype::kFloat   ? SF_FORMAT_FLOAT
                                                 : sub == WavSubtype::kPcm24 ? SF_FORMAT_PCM_24
                                                                             : SF_FORMAT_PCM_16);
  SNDFILE* raw = sf_open(temp.c_str(), SFM_WRITE, &info);
  if (!raw) throw OutputError(target + ": libsndfile cannot create it: " + sf_strerror(nullptr));
  std::unique_ptr<SNDFILE, int (*)(SNDFILE*)> sf(raw, &sf_close);
  const std::string title = "vibiso " + s.name + " (" + s.dataset + ") of " + r.input;
  const std::string comment = WavComment(r);
  const std::string software = std::string("vibiso ") + kVersion;
  const std::string date = h5::NowUtc();
  for (auto [field, text] : {std::pair<int, const std::string*>{SF_STR_TITLE, &title},
                             {SF_STR_COMMENT, &comment},
                             {SF_STR_SOFTWARE, &software},
                             {SF_STR_DATE, &date}}) {
    if (sf_set_string(sf.get(), field, text->c_str()) != 0)
      throw OutputError(target +
                        ": libsndfile cannot store the metadata: " + sf_strerror(sf.get()));
  }
  const int bits = Bits(sub);
  if (bits > 0) sf_command(sf.get(), SFC_SET_NORM_DOUBLE, nullptr, SF_FALSE);
  const double codes = bits > 0 ? std::ldexp(1.0, bits - 1) : 1.0;
  std::vector<double> inter;
  std::vector<Eigen::MatrixXd> data;
  for (int64_t k0 = 0; k0 < rows.rows(); k0 += rows.block_rows()) {
    const int64_t n = std::min(rows.block_rows(), rows.rows() - k0);
    rows.Read(k0, n, &data);
    inter.resize(static_cast<size_t>(n * c));
    for (Eigen::Index k = 0; k < n; ++k) {
      for (Eigen::Index j = 0; j < c; ++j) {
        double v = data[0](k, j) / s.full_scale[static_cast<size_t>(j)];
        // PCM: the integer code, +full scale clamped to the largest code (the caller has
        // refused anything beyond full scale).
        if (bits > 0) v = std::clamp(std::nearbyint(v * codes), -codes, codes - 1.0);
        inter[static_cast<size_t>(k * c + j)] = v;
      }
    }
    if (sf_writef_double(sf.get(), inter.data(), n) != n)
      throw OutputError(target + ": write failed: " + sf_strerror(sf.get()));
  }
  SNDFILE* done = sf.release();
  if (sf_close(done) != 0) throw OutputError(target + ": libsndfile could not finish the file");
}

void WriteText(const std::string& temp, const std::string& target, const std::string& text) {
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) throw OutputError(target + ": cannot create: " + std::strerror(errno));
  out << text;
  out.close();
  if (!out) throw OutputError(target + ": write failed");
}

// matio variables written one by one; the data they point at lives in `keep`.
class MatWriter {
 public:
  // matio's own header text ("MATLAB 7.3 MAT-file, Platform: ..."): readers, vibiso ingest
  // among them, recognise a MAT-file by its first words.
  MatWriter(const std::string& temp, const std::string& target) : target_(target) {
    mat_ = Mat_CreateVer(temp.c_str(), nullptr, MAT_FT_MAT73);
    version_ = "7.3";
    if (!mat_) {
      // matio built without HDF5 cannot write v7.3; v5 holds the same variables (< 2 GB each).
      mat_ = Mat_CreateVer(temp.c_str(), nullptr, MAT_FT_MAT5);
      version_ = "5";
    }
    if (!mat_) throw OutputError(target + ": matio cannot create the MAT-file");
  }
  ~MatWriter() {
    if (mat_) Mat_Close(mat_);
  }
  MatWriter(const MatWriter&) = delete;
  MatWriter& operator=(const MatWriter&) = delete;
  const std::string& version() const { return version_; }

  void Matrix(const std::string& name, const Eigen::MatrixXd& m) {
    size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
    // Eigen's default storage is column-major, as MATLAB's.
    Write(name, Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                              const_cast<double*>(m.data()), MAT_F_DONT_COPY_DATA));
  }
  void Scalar(const std::string& name, double v) {
    Eigen::MatrixXd m(1, 1);
    m(0, 0) = v;
    Matrix(name, m);
  }
  void String(const std::string& name, const std::string& text) {
    Write(name, CharVar(name, text));
  }
  void Cell(const std::string& name, const std::vector<std::string>& items) {
    size_t dims[2] = {1, items.size()};
    matvar_t* cell = Mat_VarCreate(name.c_str(), MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    if (!cell) throw OutputError(target_ + ": matio cannot make the cell array " + name);
    for (size_t i = 0; i < items.size(); ++i) {
      matvar_t* e = CharVar("", items[i]);
      if (!e) {
        Mat_VarFree(cell);
        throw OutputError(target_ + ": matio cannot make " + name + "{" + std::to_string(i + 1) +
                          "}");
      }
      Mat_VarSetCell(cell, static_cast<int>(i), e);  // the cell owns it now
    }
    Write(name, cell);
  }
  void Close() {
    mat_t* m = mat_;
    mat_ = nullptr;
    if (Mat_Close(m) != 0) throw OutputError(target_ + ": matio could not finish the file");
  }

 private:
  matvar_t* CharVar(const std::string& name, const std::string& text) {
    keep_.push_back(std::make_unique<std::string>(text));
    size_t dims[2] = {1, text.size()};
    return Mat_VarCreate(name.empty() ? nullptr : name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims,
                         keep_.back()->data(), MAT_F_DONT_COPY_DATA);
  }
  void Write(const std::string& name, matvar_t* v) {
    if (!v) throw OutputError(target_ + ": matio cannot make variable " + name);
    const int rc = Mat_VarWrite(mat_, v, MAT_COMPRESSION_NONE);
    Mat_VarFree(v);
    if (rc != 0) throw OutputError(target_ + ": matio cannot write variable " + name);
  }

  std::string target_;
  mat_t* mat_ = nullptr;
  std::string version_;
  std::vector<std::unique_ptr<std::string>> keep_;
};

void WriteMat(const std::string& temp, const std::string& target, SignalsResult& r,
              ExportRows& rows) {
  // matio writes a variable whole: the rows are read at once (N x channels doubles).
  std::vector<Eigen::MatrixXd> data;
  rows.Read(0, rows.rows(), &data);
  MatWriter w(temp, target);
  r.mat_version = w.version();
  std::vector<std::string> names, channels, units;
  for (size_t i = 0; i < r.signals.size(); ++i) {
    w.Matrix(r.signals[i].name, data[i]);
    names.push_back(r.signals[i].name);
    channels.insert(channels.end(), r.signals[i].channel_names.begin(),
                    r.signals[i].channel_names.end());
    units.insert(units.end(), r.signals[i].units.begin(), r.signals[i].units.end());
  }
  w.Scalar("fs", r.fs);
  w.Scalar("t0", static_cast<double>(r.first_sample) / r.fs);
  w.Scalar("first_sample", static_cast<double>(r.first_sample));
  w.Cell("signals", names);
  w.Cell("channel_names", channels);
  w.Cell("units", units);
  w.String("source", r.input);
  w.String("source_sha256", r.input_sha256);
  if (r.period) {
    const PhaseReference& p = *r.period;
    w.Scalar("period_start_s", p.start_s);
    w.Scalar("period_start_sample", static_cast<double>(p.start_sample));
    w.Scalar("period_samples", static_cast<double>(p.period_samples));
    w.Scalar("period_s", p.period_s);
    w.String("phase_reference", p.Statement(r.method));
  }
  w.Close();
}

// --period: above this RMS change from the repetition before, the summary notes that the drive
// may not have converged. 1 %: the residual it leaves is 40 dB below the drive itself.
constexpr double kConvergedChange = 0.01;

bool IsBatchMethod(const std::string& m) { return m == "fdcb" || m == "adjoint"; }

SignalsResult Run(const SignalsOptions& o);

}  // namespace signal_export_internal

namespace sig_export = signal_export_internal;

SignalFormat SignalFormatFromString(const std::string& text, const std::string& option) {
  const std::string t = sig_export::Lower(text);
  if (t == "csv") return SignalFormat::kCsv;
  if (t == "wav") return SignalFormat::kWav;
  if (t == "mat") return SignalFormat::kMat;
  throw UsageError(option + " '" + text + "': unknown format; expected csv, wav or mat");
}

SignalFormat SignalFormatFromPath(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    throw UsageError("-o " + path +
                     ": no extension to tell the format from; name it .csv, .wav or .mat, or "
                     "give --format");
  }
  const std::string ext = path.substr(dot + 1);
  const std::string t = sig_export::Lower(ext);
  if (t == "csv" || t == "wav" || t == "mat") return SignalFormatFromString(t, "-o");
  throw UsageError("-o " + path + ": unknown extension '." + ext +
                   "'; expected .csv, .wav or .mat, or give --format");
}

const char* ToString(SignalFormat f) {
  switch (f) {
    case SignalFormat::kCsv:
      return "csv";
    case SignalFormat::kWav:
      return "wav";
    case SignalFormat::kMat:
      return "mat";
  }
  return "?";
}

WavSubtype WavSubtypeFromString(const std::string& text) {
  const std::string t = sig_export::Lower(text);
  if (t == "float") return WavSubtype::kFloat;
  if (t == "pcm24") return WavSubtype::kPcm24;
  if (t == "pcm16") return WavSubtype::kPcm16;
  throw UsageError("--wav-subtype '" + text + "': expected float, pcm24 or pcm16");
}

const char* ToString(WavSubtype s) {
  switch (s) {
    case WavSubtype::kFloat:
      return "float";
    case WavSubtype::kPcm24:
      return "pcm24";
    case WavSubtype::kPcm16:
      return "pcm16";
  }
  return "?";
}

double CeilTo125(double x) {
  if (!(x > 0)) return 1.0;
  double decade = std::pow(10.0, std::floor(std::log10(x)));
  // log10 may land one decade off near powers of ten; the loop below does not care as long
  // as it starts at or below x.
  if (decade > x) decade /= 10.0;
  for (;;) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (m * decade >= x) return m * decade;
    }
    decade *= 10.0;
  }
}

std::string PhaseReference::Statement(const std::string& method) const {
  std::string s = "this is one period of the periodic drive of the " + method +
                  " replay, its last complete repetition (repetition " +
                  std::to_string(repetition) + ", 0-based): R = " + std::to_string(period_samples) +
                  " samples = " + RoundTripNumber(period_s) + " s, starting at sample " +
                  std::to_string(start_sample) + " (t = " + RoundTripNumber(start_s) +
                  " s) of the record. The disturbance is periodic with this repetition, so "
                  "playing the period back repeatedly with its first sample at a time congruent "
                  "to " +
                  RoundTripNumber(start_s) + " s modulo " + RoundTripNumber(period_s) +
                  " s, the record's t = 0 being the disturbance phase the replay saw, applies "
                  "what the replay applied.";
  if (std::isfinite(change_from_previous)) {
    s += " It differs from the repetition before by " +
         ShortNumber(100.0 * change_from_previous, 3) + " % RMS.";
  }
  return s;
}

std::string SignalsResult::BriefReport() const {
  std::string s;
  size_t channels = 0;
  std::vector<std::string> names;
  for (const auto& x : signals) {
    channels += x.channel_names.size();
    names.push_back(x.name + " " + x.dataset);
  }
  const double t0 = static_cast<double>(first_sample) / fs;
  const double t1 = static_cast<double>(first_sample + rows) / fs;
  s += outputs.front() + ": " + std::to_string(rows) + " rows x " + std::to_string(channels) +
       " channels (" + sig_export::Join(names, ", ") + ") of " + input +
       ", t = " + ShortNumber(t0) + " .. " + ShortNumber(t1) + " s at " + ShortNumber(fs) +
       " Hz, " + ToString(format);
  if (wav_subtype) s += std::string(" ") + ToString(*wav_subtype);
  if (format == SignalFormat::kMat) s += " v" + mat_version;
  s += "\n";
  if (format == SignalFormat::kWav) {
    const ExportedSignal& x = signals[0];
    for (size_t c = 0; c < x.channel_names.size(); ++c) {
      s += "  channel " + std::to_string(c + 1) + " " + x.channel_names[c] + ": full scale " +
           ShortNumber(x.full_scale[c]) + " " + x.units[c] + " (peak " + ShortNumber(x.peak[c]) +
           ")\n";
    }
    if (outputs.size() > 1) s += "  sidecar " + outputs[1] + "\n";
  }
  if (period) s += "  phase reference: " + period->Statement(method) + "\n";
  for (const auto& n : notes) s += "  note: " + n + "\n";
  return s;
}

nlohmann::json SignalsResult::ToJson() const {
  nlohmann::json sig = nlohmann::json::array();
  for (const auto& x : signals) {
    nlohmann::json ch = nlohmann::json::array();
    for (size_t c = 0; c < x.channel_names.size(); ++c) {
      nlohmann::json e = {{"name", x.channel_names[c]},
                          {"unit", x.units[c]},
                          {"column", x.columns[c] + 1},
                          {"peak", x.peak[c]}};
      e["full_scale"] =
          x.full_scale.empty() ? nlohmann::json(nullptr) : nlohmann::json(x.full_scale[c]);
      ch.push_back(e);
    }
    sig.push_back({{"name", x.name}, {"dataset", x.dataset}, {"channels", ch}});
  }
  nlohmann::json j = {{"command", "export signals"},
                      {"input", input},
                      {"input_sha256", input_sha256},
                      {"schema", schema},
                      {"method", method},
                      {"status", status},
                      {"format", ToString(format)},
                      {"outputs", outputs},
                      {"sample_rate_hz", fs},
                      {"n_samples", record_samples},
                      {"first_sample", first_sample},
                      {"rows", rows},
                      {"start_s", static_cast<double>(first_sample) / fs},
                      {"end_s", static_cast<double>(first_sample + rows) / fs},
                      {"signals", sig},
                      {"notes", notes}};
  j["wav"] =
      wav_subtype ? nlohmann::json{{"subtype", ToString(*wav_subtype)}} : nlohmann::json(nullptr);
  j["mat_version"] = mat_version.empty() ? nlohmann::json(nullptr) : nlohmann::json(mat_version);
  if (period) {
    const PhaseReference& p = *period;
    j["period"] = {{"period_samples", p.period_samples}, {"period_s", p.period_s},
                   {"start_sample", p.start_sample},     {"start_s", p.start_s},
                   {"repetition", p.repetition},         {"statement", p.Statement(method)}};
    j["period"]["change_from_previous"] = std::isfinite(p.change_from_previous)
                                              ? nlohmann::json(p.change_from_previous)
                                              : nlohmann::json(nullptr);
  } else {
    j["period"] = nullptr;
  }
  return j;
}

nlohmann::json SidecarJson(const SignalsResult& r, const std::string& command_line) {
  const ExportedSignal& s = r.signals.at(0);
  nlohmann::json ch = nlohmann::json::array();
  for (size_t c = 0; c < s.channel_names.size(); ++c) {
    ch.push_back({{"wav_channel", c + 1},
                  {"name", s.channel_names[c]},
                  {"unit", s.units[c]},
                  {"full_scale", s.full_scale[c]},
                  {"peak", s.peak[c]}});
  }
  nlohmann::json j = {
      {"format", "vibiso.export.wav"},
      {"version", 1},
      {"wav", r.outputs.at(0)},
      {"sample_rate_hz", r.fs},
      {"subtype", ToString(r.wav_subtype.value_or(kDefaultWavSubtype))},
      {"sample_meaning",
       "value = sample x full_scale (in the channel's unit); a WAV sample of 1.0 is full scale"},
      {"signal", s.name},
      {"dataset", s.dataset},
      {"channels", ch},
      {"source",
       {{"path", r.input},
        {"sha256", r.input_sha256},
        {"schema", r.schema},
        {"method", r.method},
        {"status", r.status}}},
      {"range",
       {{"first_sample", r.first_sample},
        {"samples", r.rows},
        {"start_s", static_cast<double>(r.first_sample) / r.fs},
        {"end_s", static_cast<double>(r.first_sample + r.rows) / r.fs}}},
      {"command_line", command_line},
      {"vibiso_version", kVersion}};
  j["phase_reference"] = r.ToJson()["period"];
  return j;
}

namespace signal_export_internal {

SignalsResult Run(const SignalsOptions& o) {
  const std::string& path = o.input;
  SignalsResult r;
  r.input = path;
  r.format = o.format ? *o.format : SignalFormatFromPath(o.output);
  const bool wav = r.format == SignalFormat::kWav;
  if (!wav && o.wav_subtype)
    throw UsageError("--wav-subtype applies to WAV output only (the format is " +
                     std::string(ToString(r.format)) + ")");
  if (!wav && !o.full_scale.empty())
    throw UsageError("--full-scale applies to WAV output only (the format is " +
                     std::string(ToString(r.format)) + ")");
  if (wav) r.wav_subtype = o.wav_subtype.value_or(kDefaultWavSubtype);
  if (o.signals.empty()) throw UsageError("--signals: empty; name at least one signal");
  if (o.block_rows < 1) throw UsageError("block_rows must be >= 1");
  for (size_t i = 0; i < o.signals.size(); ++i) {
    FindSignalKind(o.signals[i]);
    for (size_t j = 0; j < i; ++j) {
      if (o.signals[j] == o.signals[i])
        throw UsageError("--signals: '" + o.signals[i] + "' is listed twice");
    }
  }
  if (wav && o.signals.size() != 1)
    throw UsageError("--signals " + Join(o.signals, ",") +
                     ": a WAV file holds one signal; export one per file (or use csv or mat)");
  if (o.period && (!o.range.empty() || !o.samples.empty()))
    throw UsageError(
        "--period exports the last complete repetition; it takes no --range or "
        "--samples");
  for (double v : o.full_scale) {
    if (!(v > 0) || !std::isfinite(v))
      throw UsageError("--full-scale: expected positive numbers (unit per full scale), got " +
                       ShortNumber(v));
  }
  std::vector<std::string> outputs = {o.output};
  if (wav) outputs.push_back(o.output + ".json");
  for (const auto& out : outputs) CheckOutputPath(out, {path});

  // The reading below streams into the outputs, so the child of files/isolated_read.h cannot run
  // it; it reads what this reading reads instead: every series in blocks (DescribeFile, through
  // h5::Dataset::ReadRows) and every attribute.
  if (!InCheckedRead()) {
    CheckedReadScope scope;
    CheckReadInChild(path, path, kHdf5Library, [&] {
      try {
        (void)DescribeFile(path);
      } catch (const Error&) {  // the attributes are still read below
      }
      h5::ReadEveryAttribute(h5::File(path, h5::File::Mode::kRead));
    });
  }
  h5::File f(path, h5::File::Mode::kRead);
  const std::string schema = f.GetString("schema", "");
  const bool replay = schema == kReplaySchema.name;
  if (replay) {
    h5::CheckSchema(f, kReplaySchema.name, kReplaySchema.version);
  } else if (schema == kLogSchema.name) {
    h5::CheckSchema(f, kLogSchema.name, kLogSchema.version);
  } else if (schema.empty()) {
    h5::CheckSchema(f, kReplaySchema.name, kReplaySchema.version);  // throws: not vibiso
  } else {
    throw InputError(path + ": schema is '" + schema +
                     "'; export signals reads replay files (vibiso.replay) and logs "
                     "(vibiso.log)");
  }
  r.schema = schema;
  r.method = f.GetString("method", "");
  r.status = replay ? f.GetString("status", "ok") : "recorded";
  if (replay && r.status == "diverged") {
    r.diverged_at_s = f.GetDouble("diverged_at_s", -1.0);
    if (!o.allow_diverged) {
      const std::string why = f.GetString("divergence", "");
      throw InputError(path + ": the replay diverged at t = " + ShortNumber(r.diverged_at_s) +
                       " s" + (why.empty() ? "" : " (" + why + ")") +
                       "; its signals are not a usable drive (pass --allow-diverged to export "
                       "them anyway)");
    }
    r.notes.push_back("the replay diverged at t = " + ShortNumber(r.diverged_at_s) +
                      " s; exported because of --allow-diverged");
  }
  if (!f.HasAttribute("sample_rate_hz"))
    throw InputError(f.WhereAttr("sample_rate_hz") + " is missing (the sample rate in Hz)");
  r.fs = f.GetDouble("sample_rate_hz");
  if (!(r.fs > 0) || !std::isfinite(r.fs))
    throw InputError(f.WhereAttr("sample_rate_hz") + " must be a positive finite number of Hz");
  if (wav && (r.fs != std::round(r.fs) || r.fs > INT_MAX)) {
    throw UsageError(path + ": sample rate " + RoundTripNumber(r.fs) +
                     " Hz is not a whole number of Hz, which WAV needs; use --format csv or mat");
  }

  // The datasets, their lengths and channel selections.
  std::vector<h5::Dataset> sets;
  int64_t n = -1;
  std::string n_from;
  for (const std::string& name : o.signals) {
    const SignalKind& k = FindSignalKind(name);
    const std::string ds = replay ? k.replay_dataset : k.log_dataset;
    if (ds.empty()) {
      throw UsageError(path + ": --signals " + name +
                       ": a log (vibiso.log) has drive (/u), sensors (/y) and reference (/x); "
                       "uncontrolled and command are in replay files only");
    }
    if (!f.HasDataset(ds)) {
      if (name == "reference") {
        throw UsageError(path + ": --signals reference: the file has no /x (" +
                         std::string(replay ? "replays record the reference for melms only"
                                            : "the log was recorded without a reference") +
                         ")");
      }
      throw InputError(path + ": missing dataset /" + ds + " (" + name + ")");
    }
    h5::Dataset d = f.OpenDataset(ds);
    if (d.rank() != 2 || !d.IsNumeric())
      throw InputError(d.Where() + ": expected a 2-D numeric dataset (samples x channels)");
    if (n < 0) {
      n = d.rows();
      n_from = ds;
    } else if (d.rows() != n) {
      throw InputError(d.Where() + ": has " + std::to_string(d.rows()) + " rows but /" + n_from +
                       " has " + std::to_string(n));
    }
    ExportedSignal e;
    e.name = name;
    e.dataset = "/" + ds;
    const int cols = static_cast<int>(d.cols());
    std::vector<std::string> names = d.GetStrings("channel_names");
    std::vector<std::string> units = d.GetStrings("units");
    if (static_cast<int>(names.size()) != cols || static_cast<int>(units.size()) != cols)
      throw InputError(d.Where() + ": channel_names and units must have one entry per column (" +
                       std::to_string(cols) + ")");
    const std::string where = path + " (" + name + " " + e.dataset + ")";
    if (TrimSpaces(o.channels).empty()) {
      for (int c = 0; c < cols; ++c) e.columns.push_back(c);
    } else {
      e.columns = ParseColumnList(o.channels, names, cols, "--channels", where);
    }
    if (e.columns.empty())
      throw UsageError(where + ": --channels '" + o.channels + "' selects no channel" +
                       (cols == 0 ? " (the dataset has none)" : ""));
    for (int c : e.columns) {
      e.channel_names.push_back(names[static_cast<size_t>(c)]);
      e.units.push_back(units[static_cast<size_t>(c)]);
    }
    r.signals.push_back(std::move(e));
    sets.push_back(std::move(d));
  }
  r.record_samples = n;
  if (n <= 0) throw InputError(path + ": the record is empty");

  int64_t first = 0, last = n;
  if (o.period) {
    if (!replay) {
      throw UsageError(path +
                       ": --period: a log has no controller repetition; it needs a replay of a "
                       "batch method (fdcb, adjoint)");
    }
    if (!IsBatchMethod(r.method)) {
      throw UsageError(path + ": --period: method '" + r.method +
                       "' adapts sample by sample and has no repetition; --period is for the "
                       "batch methods fdcb and adjoint");
    }
    if (!f.HasGroup("repetitions"))
      throw InputError(path + ": missing group /repetitions (every " + r.method +
                       " replay has it)");
    const int64_t rep = f.OpenGroup("repetitions").GetInt("repetition_samples");
    if (rep <= 0)
      throw InputError(path + ":/repetitions attribute 'repetition_samples' must be > 0");
    if (rep > n)
      throw InputError(path + ": the record (" + std::to_string(n) +
                       " samples) is shorter than one repetition (" + std::to_string(rep) + ")");
    PhaseReference p;
    p.period_samples = rep;
    p.period_s = static_cast<double>(rep) / r.fs;
    p.repetition = n / rep - 1;
    p.start_sample = p.repetition * rep;
    p.start_s = static_cast<double>(p.start_sample) / r.fs;
    p.change_from_previous = std::nan("");
    if (p.repetition >= 1) {
      const h5::Dataset u = f.OpenDataset("u");
      Eigen::MatrixXd two;
      std::vector<double> buf;
      u.ReadRows(p.start_sample - rep, 2 * rep, &two, &buf);
      const Eigen::MatrixXd lastrep = two.bottomRows(rep);
      const double d = Rms(lastrep - two.topRows(rep));
      const double l = Rms(lastrep);
      p.change_from_previous =
          l > 0 ? d / l : (d > 0 ? std::numeric_limits<double>::infinity() : 0.0);
    }
    if (!(p.change_from_previous <= kConvergedChange)) {
      r.notes.push_back(
          std::isfinite(p.change_from_previous)
              ? "the drive still changed by " + ShortNumber(100.0 * p.change_from_previous, 3) +
                    " % RMS over its last repetition: it may not have converged (a longer "
                    "record lets it converge further)"
              : "the record holds one repetition only: nothing shows that the drive converged");
    }
    first = p.start_sample;
    last = first + rep;
    r.period = p;
  } else {
    SelectRows(o, path, n, r.fs, &first, &last);
  }
  r.first_sample = first;
  r.rows = last - first;

  std::vector<std::vector<int>> columns;
  for (const ExportedSignal& e : r.signals) columns.push_back(e.columns);
  ExportRows rows(std::move(sets), std::move(columns), first, r.rows, o.block_rows);
  // First pass: the peak of every channel (the default WAV scale, the clipping check, the
  // summary) and where it is; NaN/Inf refused.
  std::vector<std::vector<int64_t>> peak_at(r.signals.size());
  {
    std::vector<Eigen::MatrixXd> data;
    for (auto& e : r.signals) e.peak.assign(e.columns.size(), 0.0);
    for (size_t i = 0; i < r.signals.size(); ++i) peak_at[i].assign(r.signals[i].columns.size(), 0);
    for (int64_t k0 = 0; k0 < r.rows; k0 += o.block_rows) {
      const int64_t count = std::min(o.block_rows, r.rows - k0);
      rows.Read(k0, count, &data);
      for (size_t i = 0; i < data.size(); ++i) {
        for (Eigen::Index c = 0; c < data[i].cols(); ++c) {
          Eigen::Index at = 0;
          const double p = data[i].col(c).cwiseAbs().maxCoeff(&at);
          if (p > r.signals[i].peak[static_cast<size_t>(c)]) {
            r.signals[i].peak[static_cast<size_t>(c)] = p;
            peak_at[i][static_cast<size_t>(c)] = first + k0 + at;
          }
        }
      }
    }
  }
  r.input_sha256 = Sha256File(path);

  if (wav) {
    ExportedSignal& e = r.signals[0];
    const size_t c = e.columns.size();
    if (!o.full_scale.empty() && o.full_scale.size() != 1 && o.full_scale.size() != c) {
      throw UsageError("--full-scale: " + std::to_string(o.full_scale.size()) + " values for " +
                       std::to_string(c) + " channels; give one for all or one per channel");
    }
    const bool pcm = *r.wav_subtype != WavSubtype::kFloat;
    for (size_t i = 0; i < c; ++i) {
      e.full_scale.push_back(o.full_scale.empty()       ? CeilTo125(e.peak[i])
                             : o.full_scale.size() == 1 ? o.full_scale[0]
                                                        : o.full_scale[i]);
      if (e.peak[i] > e.full_scale[i]) {
        const std::string what =
            "channel " + e.channel_names[i] + " reaches " + ShortNumber(e.peak[i]) + " " +
            e.units[i] + " at t = " + ShortNumber(static_cast<double>(peak_at[0][i]) / r.fs) +
            " s, beyond --full-scale " + ShortNumber(e.full_scale[i]);
        if (pcm) {
          throw UsageError(path + ": " + what + "; " + ToString(*r.wav_subtype) +
                           " would clip it (raise --full-scale or use --wav-subtype float)");
        }
        r.notes.push_back(what +
                          ": float samples beyond 1.0 are stored as they are, but many "
                          "players clip them");
      }
    }
  }

  // Write: every output to its temporary first, then rename (the WAV and its sidecar both or
  // neither).
  r.outputs = outputs;
  AtomicOutput main(o.output, {path});
  switch (r.format) {
    case SignalFormat::kCsv:
      WriteCsv(main.temp_path(), o.output, r, rows);
      main.Commit();
      break;
    case SignalFormat::kMat:
      WriteMat(main.temp_path(), o.output, r, rows);
      main.Commit();
      break;
    case SignalFormat::kWav: {
      WriteWav(main.temp_path(), o.output, r, rows);
      AtomicOutput side(outputs[1], {path});
      WriteText(side.temp_path(), outputs[1],
                SidecarJson(r, o.command_line)
                        .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
                    "\n");
      side.Commit();
      try {
        main.Commit();
      } catch (...) {
        std::remove(outputs[1].c_str());  // neither, rather than a sidecar without its WAV
        throw;
      }
      break;
    }
  }
  return r;
}

}  // namespace signal_export_internal

SignalsResult ExportSignals(const SignalsOptions& options) { return sig_export::Run(options); }

}  // namespace vibiso
