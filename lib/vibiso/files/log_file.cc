#include "vibiso/files/log_file.h"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/files/atomic_output.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/isolated_read.h"

namespace vibiso {
namespace {

// Rows [k, k + len) of m. A matrix without columns (no actuators in an output-only log) has a
// null data pointer, and a block of it at row k > 0 offsets that pointer, which is undefined
// behaviour (clang's UBSan stops there); its rows from 0 are the same empty block.
Eigen::Ref<const Eigen::MatrixXd> RowSpan(const Eigen::MatrixXd& m, Eigen::Index k,
                                          Eigen::Index len) {
  return m.middleRows(m.cols() == 0 ? 0 : k, len);
}

// Shortest text that reads back as the same double ("250", "0.002").
std::string LogNumber(double v) { return fmt::format("{}", v); }

constexpr const char* kDescU = "actuator commands";
constexpr const char* kDescY = "sensor outputs";
constexpr const char* kDescX = "disturbance-correlated reference";
constexpr const char* kDescDisturbance = "disturbance at each sensor, before sensor noise";
constexpr const char* kDescNoise = "sensor noise added to y";

// Names unique and non-empty, one unit per name (Signals' rules, applied before any data).
void CheckChannels(const ChannelSet& c, double fs, const std::string& where) {
  Signals s;
  s.data.resize(0, static_cast<Eigen::Index>(c.names.size()));
  s.fs = fs;
  s.names = c.names;
  s.units = c.units;
  s.Validate(where);
}

void CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& block, const ChannelSet& c,
                 int64_t first_row, const std::string& where) {
  if (const auto e = FirstNonFinite(block)) {
    const double v = block(e->row, e->col);
    throw InputError(where + ": channel '" + c.names[static_cast<size_t>(e->col)] +
                     "' has a non-finite value (" + (std::isnan(v) ? "NaN" : "Inf") +
                     ") at sample " + std::to_string(first_row + e->row));
  }
}

h5::MatrixLayout SeriesLayout(const LogWriteOptions& o, bool extensible) {
  h5::MatrixLayout l;
  l.chunked = true;
  l.extensible = extensible;
  l.chunk_rows = o.chunk_rows;
  l.compression = o.compression;
  return l;
}

void WriteSignals(const h5::Location& where, const std::string& name, const Signals& s,
                  const LogWriteOptions& o, const std::string& description) {
  h5::Dataset d = where.WriteMatrix(name, s.data, SeriesLayout(o, false));
  h5::SetSeriesAttributes(d, s.names, s.units, s.fs, description);
}

}  // namespace

bool LogWriteOptions::IsValid(std::string* why) const {
  if (compression < 0 || compression > 9) {
    if (why)
      *why = "compression: expected a deflate level 0..9, got " + std::to_string(compression);
    return false;
  }
  if (chunk_rows < 1 || chunk_rows > (int64_t{1} << 24)) {
    if (why) *why = "chunk_rows: expected 1..16777216 rows, got " + std::to_string(chunk_rows);
    return false;
  }
  return true;
}

struct LogWriter::Impl {
  Impl(const std::string& path, const std::vector<std::string>& protect) : out(path, protect) {}

  // Declaration order is destruction order reversed: datasets, then the file, then the
  // temporary (removed by AtomicOutput unless committed).
  AtomicOutput out;
  h5::File file;
  h5::Dataset u, y, x;
  std::string path;
  double fs = 0;
  ChannelSet cu, cy, cx;
  bool has_x = false;
  LogWriteOptions options;
  int64_t rows = 0;
  int64_t truth_rows = -1;  // -1: no truth
  bool closed = false;
  std::vector<double> buffer;  // row-major staging for one block

  // Until the log is one chunk long the rows wait here, so a log shorter than chunk_rows gets
  // one chunk of exactly its length instead of a mostly empty full-size chunk. Bounded by
  // chunk_rows rows; after that blocks go straight to the file.
  bool created = false;
  Eigen::MatrixXd pending_u, pending_y, pending_x;
  int64_t pending = 0;

  void Create(int64_t chunk_rows) {
    LogWriteOptions o = options;
    o.chunk_rows = chunk_rows;
    u = file.CreateMatrix("u", 0, static_cast<int64_t>(cu.size()), SeriesLayout(o, true));
    h5::SetSeriesAttributes(u, cu.names, cu.units, fs, kDescU);
    y = file.CreateMatrix("y", 0, static_cast<int64_t>(cy.size()), SeriesLayout(o, true));
    h5::SetSeriesAttributes(y, cy.names, cy.units, fs, kDescY);
    if (has_x) {
      x = file.CreateMatrix("x", 0, static_cast<int64_t>(cx.size()), SeriesLayout(o, true));
      h5::SetSeriesAttributes(x, cx.names, cx.units, fs, kDescX);
    }
    created = true;
    if (pending > 0) {
      u.AppendRows(pending_u.topRows(pending), &buffer);
      y.AppendRows(pending_y.topRows(pending), &buffer);
      if (has_x) x.AppendRows(pending_x.topRows(pending), &buffer);
    }
    pending = 0;
    pending_u.resize(0, 0);
    pending_y.resize(0, 0);
    pending_x.resize(0, 0);
  }

  static void Stash(Eigen::MatrixXd* to, int64_t at, int64_t cap,
                    const Eigen::Ref<const Eigen::MatrixXd>& rows) {
    const int64_t need = at + rows.rows();
    if (to->rows() < need) {
      // Geometric growth: few reallocations however small the blocks.
      to->conservativeResize(std::min(cap, std::max(need, 2 * to->rows())), rows.cols());
    }
    if (rows.cols() > 0) to->middleRows(at, rows.rows()) = rows;  // see RowSpan
  }
};

LogWriter::LogWriter(const std::string& path, double fs, const ChannelSet& u, const ChannelSet& y,
                     const std::optional<ChannelSet>& x, const Provenance& provenance,
                     const LogWriteOptions& options, const std::vector<std::string>& protect) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(path + ": " + why);
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw InputError(path + ": sample rate must be a positive finite number of Hz, got " +
                     LogNumber(fs));
  }
  CheckChannels(u, fs, path + ":/u");
  CheckChannels(y, fs, path + ":/y");
  if (y.size() < 1) throw InputError(path + ":/y: a log needs at least one sensor channel");
  if (x) CheckChannels(*x, fs, path + ":/x");

  impl_ = std::make_unique<Impl>(path, protect);
  Impl& m = *impl_;
  m.path = path;
  m.fs = fs;
  m.cu = u;
  m.cy = y;
  m.has_x = x.has_value();
  if (x) m.cx = *x;
  m.options = options;

  // Messages name the target the user asked for, not the temporary.
  m.file = h5::File(m.out.temp_path(), h5::File::Mode::kCreate, path);
  const Provenance p = h5::CompleteProvenance(provenance);
  h5::WriteHeader(m.file, kLogSchemaName, kLogSchemaVersion, p);
  m.file.SetDouble("sample_rate_hz", fs);
  m.file.SetInt("n_samples", 0);
}

LogWriter::~LogWriter() = default;

int64_t LogWriter::rows_written() const { return impl_->rows; }

void LogWriter::Append(const Eigen::Ref<const Eigen::MatrixXd>& u_rows,
                       const Eigen::Ref<const Eigen::MatrixXd>& y_rows,
                       const Eigen::Ref<const Eigen::MatrixXd>& x_rows) {
  Impl& m = *impl_;
  assert(!m.closed);
  const int64_t n = y_rows.rows();
  auto check_shape = [&](const Eigen::Ref<const Eigen::MatrixXd>& b, const ChannelSet& c,
                         const char* name) {
    if (b.cols() != static_cast<Eigen::Index>(c.size())) {
      throw InputError(m.path + ":/" + name + ": appended block has " + std::to_string(b.cols()) +
                       " columns, expected " + std::to_string(c.size()));
    }
    if (b.rows() != n) {
      throw InputError(m.path + ":/" + name + ": appended block has " + std::to_string(b.rows()) +
                       " rows, expected " + std::to_string(n) + " like /y");
    }
  };
  check_shape(u_rows, m.cu, "u");
  check_shape(y_rows, m.cy, "y");
  if (m.has_x) {
    check_shape(x_rows, m.cx, "x");
  } else if (x_rows.cols() != 0) {
    throw InputError(m.path + ":/x: the log was declared without a reference, but a block of " +
                     std::to_string(x_rows.cols()) + " columns was appended");
  }
  if (n == 0) return;
  CheckFinite(u_rows, m.cu, m.rows, m.path + ":/u");
  CheckFinite(y_rows, m.cy, m.rows, m.path + ":/y");
  if (m.has_x) CheckFinite(x_rows, m.cx, m.rows, m.path + ":/x");

  if (!m.created && m.pending + n <= m.options.chunk_rows) {
    const int64_t cap = m.options.chunk_rows;
    Impl::Stash(&m.pending_u, m.pending, cap, u_rows);
    Impl::Stash(&m.pending_y, m.pending, cap, y_rows);
    if (m.has_x) Impl::Stash(&m.pending_x, m.pending, cap, x_rows);
    m.pending += n;
    m.rows += n;
    return;
  }
  if (!m.created) m.Create(m.options.chunk_rows);
  m.u.AppendRows(u_rows, &m.buffer);
  m.y.AppendRows(y_rows, &m.buffer);
  if (m.has_x) m.x.AppendRows(x_rows, &m.buffer);
  m.rows += n;
}

void LogWriter::SetTruth(const LogTruth& truth) {
  Impl& m = *impl_;
  assert(!m.closed);
  if (m.truth_rows >= 0) throw InputError(m.path + ":/truth: truth was already written");
  const std::string where = m.path + ":/truth";
  truth.disturbance.Validate(where + "/disturbance");
  if (truth.disturbance.channels() != static_cast<Eigen::Index>(m.cy.size())) {
    throw InputError(where + "/disturbance: has " + std::to_string(truth.disturbance.channels()) +
                     " channels, expected " + std::to_string(m.cy.size()) + " like /y");
  }
  if (truth.disturbance.fs != m.fs) {
    throw InputError(where + "/disturbance: sample rate " + LogNumber(truth.disturbance.fs) +
                     " Hz differs from the log's " + LogNumber(m.fs) + " Hz");
  }
  const bool has_noise = !truth.sensor_noise.empty();
  if (has_noise) {
    truth.sensor_noise.Validate(where + "/sensor_noise");
    if (truth.sensor_noise.samples() != truth.disturbance.samples() ||
        truth.sensor_noise.channels() != truth.disturbance.channels() ||
        truth.sensor_noise.fs != m.fs) {
      throw InputError(where +
                       "/sensor_noise: expected the shape and sample rate of "
                       "/truth/disturbance");
    }
  }
  if (truth.plant) {
    const StateSpace& p = *truth.plant;
    p.Validate(where + "/plant");
    if (p.inputs() != static_cast<Eigen::Index>(m.cu.size()) ||
        p.outputs() != static_cast<Eigen::Index>(m.cy.size())) {
      throw InputError(where + "/plant: expected " + std::to_string(m.cu.size()) + " inputs and " +
                       std::to_string(m.cy.size()) + " outputs like /u, /y");
    }
    if (std::abs(p.dt * m.fs - 1.0) > 1e-9) {
      throw InputError(where + "/plant: dt must be 1/fs = " + LogNumber(1.0 / m.fs) + " s");
    }
  }

  h5::Group g = m.file.CreateGroup("truth");
  g.SetString("scenario", truth.scenario);
  g.SetString("description", truth.description);
  WriteSignals(g, "disturbance", truth.disturbance, m.options, kDescDisturbance);
  if (has_noise) WriteSignals(g, "sensor_noise", truth.sensor_noise, m.options, kDescNoise);
  if (truth.plant) {
    h5::WriteStateSpace(g, "plant", *truth.plant,
                        "true discrete plant from u to y: x(k+1) = A x(k) + B u(k), "
                        "y(k) = C x(k) + D u(k)");
  }
  m.truth_rows = truth.disturbance.samples();
}

void LogWriter::Close() {
  Impl& m = *impl_;
  assert(!m.closed);
  if (m.rows == 0) {
    throw InputError(m.path + ": no samples were written; a log needs at least one");
  }
  if (m.truth_rows >= 0 && m.truth_rows != m.rows) {
    throw InputError(m.path + ":/truth/disturbance: has " + std::to_string(m.truth_rows) +
                     " samples, expected " + std::to_string(m.rows) + " like /y");
  }
  if (!m.created) m.Create(m.rows);
  m.file.SetInt("n_samples", m.rows);
  m.u.Close();
  m.y.Close();
  m.x.Close();
  try {
    m.file.Close();
  } catch (const Error& e) {
    throw OutputError(m.path + ": cannot finish writing the HDF5 file (" + e.what() + ")");
  }
  m.out.Commit();
  m.closed = true;
}

void WriteLog(const Log& log, const std::string& path, const LogWriteOptions& options,
              const std::vector<std::string>& protect) {
  log.Validate(path);
  std::optional<ChannelSet> x;
  if (log.x) x = ChannelSet{log.x->names, log.x->units};
  LogWriter w(path, log.fs(), ChannelSet{log.u.names, log.u.units},
              ChannelSet{log.y.names, log.y.units}, x, log.provenance, options, protect);
  const Eigen::Index n = log.samples();
  const Eigen::Index step = static_cast<Eigen::Index>(options.chunk_rows);
  const Eigen::MatrixXd no_x(0, 0);
  for (Eigen::Index k = 0; k < n; k += step) {
    const Eigen::Index len = std::min(step, n - k);
    if (log.x) {
      w.Append(RowSpan(log.u.data, k, len), RowSpan(log.y.data, k, len),
               RowSpan(log.x->data, k, len));
    } else {
      w.Append(RowSpan(log.u.data, k, len), RowSpan(log.y.data, k, len), Eigen::MatrixXd(len, 0));
    }
  }
  if (log.truth) w.SetTruth(*log.truth);
  w.Close();
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

Signals ReadSeries(const h5::Location& loc, const std::string& name, double fs,
                   const std::string& what) {
  const std::string where = loc.file() + ":" + loc.Child(name);
  if (!loc.HasDataset(name)) {
    throw InputError(loc.file() + ": missing dataset " + loc.Child(name) + " (" + what + ")");
  }
  h5::Dataset d = loc.OpenDataset(name);
  if (d.rank() != 2) {
    throw InputError(where + ": expected a 2-D dataset (samples x channels), found " +
                     std::to_string(d.rank()) + "-D");
  }
  if (!d.IsNumeric()) {
    throw InputError(where + ": expected float64 samples, found " + d.TypeName());
  }
  const int64_t cols = d.cols();
  Signals s;
  s.fs = fs;
  for (const char* attr : {"channel_names", "units"}) {
    if (!d.HasAttribute(attr)) {
      throw InputError(d.WhereAttr(attr) + " is missing (one string per column)");
    }
    std::vector<std::string> v = d.GetStrings(attr);
    if (static_cast<int64_t>(v.size()) != cols) {
      throw InputError(d.WhereAttr(attr) + " has " + std::to_string(v.size()) +
                       " entries but the dataset has " + std::to_string(cols) + " columns");
    }
    (std::string(attr) == "units" ? s.units : s.names) = std::move(v);
  }
  if (d.HasAttribute("sample_rate_hz")) {
    const double own = d.GetDouble("sample_rate_hz");
    if (own != fs) {
      throw InputError(d.WhereAttr("sample_rate_hz") + " is " + LogNumber(own) +
                       " Hz but the file's root says " + LogNumber(fs) + " Hz");
    }
  }
  s.data = d.ReadMatrix();
  return s;
}

LogTruth ReadTruth(const h5::File& f, double fs) {
  h5::Group g = f.OpenGroup("truth");
  LogTruth t;
  t.scenario = g.GetString("scenario", "");
  t.description = g.GetString("description", "");
  t.disturbance = ReadSeries(g, "disturbance", fs, "the disturbance at each sensor");
  if (g.HasDataset("sensor_noise")) {
    t.sensor_noise = ReadSeries(g, "sensor_noise", fs, "sensor noise");
  }
  if (g.HasGroup("plant")) {
    StateSpace p = h5::ReadStateSpace(g, "plant");
    t.plant = std::move(p);
  }
  return t;
}

}  // namespace

Log ReadLog(const std::string& path) {
  if (!InCheckedRead()) return ReadIsolated(path, kHdf5Library, [&] { return ReadLog(path); });
  h5::File f(path, h5::File::Mode::kRead);
  h5::CheckSchema(f, kLogSchemaName, kLogSchemaVersion);
  if (!f.HasAttribute("sample_rate_hz")) {
    throw InputError(f.WhereAttr("sample_rate_hz") + " is missing (the sample rate in Hz)");
  }
  const double fs = f.GetDouble("sample_rate_hz");
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw InputError(f.WhereAttr("sample_rate_hz") +
                     " must be a positive finite number of Hz, "
                     "got " +
                     LogNumber(fs));
  }
  Log log;
  log.y = ReadSeries(f, "y", fs, "sensor outputs; every log needs it");
  log.u = ReadSeries(f, "u", fs, "actuator commands; N x 0 for an output-only log");
  if (f.Has("x")) log.x = ReadSeries(f, "x", fs, "reference");
  if (f.HasAttribute("n_samples")) {
    const int64_t n = f.GetInt("n_samples");
    if (n != log.y.samples()) {
      throw InputError(f.WhereAttr("n_samples") + " is " + std::to_string(n) + " but /y has " +
                       std::to_string(log.y.samples()) + " rows");
    }
  }
  log.provenance = h5::ReadProvenance(f);
  if (f.Has("truth")) log.truth = ReadTruth(f, fs);
  log.Validate(path);
  return log;
}

}  // namespace vibiso
