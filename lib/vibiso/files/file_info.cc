#include "vibiso/files/file_info.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/progress.h"
#include "vibiso/files/hdf5_util.h"
#include "vibiso/files/isolated_read.h"
#include "vibiso/files/log_file.h"
#include "vibiso/files/schemas.h"

namespace vibiso {
namespace {

// Schemas this vibiso reads, with the newest version it understands. Later file kinds add a
// line here as their readers land.
const SchemaId* FindSchema(const std::string& name) {
  for (const auto& k : kKnownSchemaIds) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

std::string HumanBytes(int64_t b) {
  if (b < 1024) return std::to_string(b) + " B";
  const char* units[] = {"KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(b);
  int i = -1;
  while (v >= 1024 && i < 3) {
    v /= 1024;
    ++i;
  }
  return fmt::format("{:.1f} {}", v, units[i]);
}

// One pass over the rows of `d`, `block` rows at a time: sum of squares, peak and non-finite
// count per column.
void Accumulate(const h5::Dataset& d, int64_t block, std::vector<ChannelInfo>* channels,
                Progress* progress, int64_t* done) {
  const int64_t rows = d.rows();
  const size_t cols = channels->size();
  std::vector<double> sumsq(cols, 0.0);
  std::vector<int64_t> finite(cols, 0);
  Eigen::MatrixXd m;
  std::vector<double> buffer;
  ChannelStatsAccumulator stats(static_cast<Eigen::Index>(cols));
  for (int64_t first = 0; first < rows && cols > 0; first += block) {
    const int64_t n = std::min(block, rows - first);
    d.ReadRows(first, n, &m, &buffer);
    stats.Add(m);
    for (size_t c = 0; c < cols; ++c) {
      ChannelInfo& ch = (*channels)[c];
      const auto col = m.col(static_cast<Eigen::Index>(c));
      for (Eigen::Index k = 0; k < col.size(); ++k) {
        const double v = col(k);
        if (!std::isfinite(v)) {
          ++ch.non_finite;
          continue;
        }
        sumsq[c] += v * v;
        ch.peak = std::max(ch.peak, std::abs(v));
        ++finite[c];
      }
    }
    *done += n;
    progress->Update(*done);
  }
  const std::vector<ChannelStats> s = stats.Finish();
  for (size_t c = 0; c < cols; ++c) {
    (*channels)[c].rms = finite[c] > 0 ? std::sqrt(sumsq[c] / static_cast<double>(finite[c])) : 0.0;
    (*channels)[c].stats = s[c];
  }
}

std::vector<std::string> StringsOrEmpty(const h5::Object& o, const std::string& name,
                                        std::vector<std::string>* notes) {
  if (!o.HasAttribute(name)) return {};
  if (o.AttributeKind(name) != h5::AttrKind::kString) {
    notes->push_back(o.WhereAttr(name) + " is not text");
    return {};
  }
  return o.GetStrings(name);
}

// An integer attribute, or `fallback` with a note when it is missing or not a whole number:
// info describes damaged files rather than refusing them.
int64_t IntOr(const h5::Object& o, const std::string& name, int64_t fallback,
              std::vector<std::string>* notes) {
  if (!o.HasAttribute(name)) {
    notes->push_back(o.WhereAttr(name) + " is missing");
    return fallback;
  }
  try {
    return o.GetInt(name);
  } catch (const Error& e) {
    notes->push_back(e.what());
    return fallback;
  }
}

std::string TextAttr(const h5::Object& o, const std::string& name) {
  return o.AttributeKind(name) == h5::AttrKind::kString ? o.GetString(name) : std::string();
}

// Everything but the statistics (ComputeStatistics fills those in a second pass, so progress
// can show a total).
SeriesInfo DescribeSeries(const h5::Dataset& d, std::vector<std::string>* notes) {
  SeriesInfo s;
  s.path = d.path();
  s.description = TextAttr(d, "description");
  s.samples = d.rows();
  s.columns = d.cols();
  s.partial = d.HasAttribute("first_sample");
  if (d.HasAttribute("sample_rate_hz") &&
      (d.AttributeKind("sample_rate_hz") == h5::AttrKind::kFloat ||
       d.AttributeKind("sample_rate_hz") == h5::AttrKind::kInteger)) {
    s.sample_rate_hz = d.GetDouble("sample_rate_hz");
  }
  s.chunk_rows = d.ChunkRows();
  s.filters = d.Filters();
  std::vector<std::string> names = StringsOrEmpty(d, "channel_names", notes);
  std::vector<std::string> units = StringsOrEmpty(d, "units", notes);
  const size_t cols = static_cast<size_t>(s.columns);
  if (names.size() != cols) {
    notes->push_back(d.Where() + ": channel_names has " + std::to_string(names.size()) +
                     " entries for " + std::to_string(cols) + " columns");
  }
  if (d.HasAttribute("units") && units.size() != cols) {
    notes->push_back(d.Where() + ": units has " + std::to_string(units.size()) + " entries for " +
                     std::to_string(cols) + " columns");
  }
  s.channels.resize(cols);
  for (size_t c = 0; c < cols; ++c) {
    s.channels[c].name = c < names.size() ? names[c] : "column " + std::to_string(c + 1);
    s.channels[c].unit = c < units.size() ? units[c] : "";
  }
  return s;
}

void ComputeStatistics(const h5::File& f, const FileInfoOptions& options, FileInfo* info) {
  int64_t total = 0;
  for (const auto& s : info->series) total += s.samples;
  Progress progress("info: statistics", total, options.progress);
  int64_t done = 0;
  for (SeriesInfo& s : info->series) {
    const h5::Dataset d = f.OpenDataset(s.path);
    // Whole chunks per read: a partial chunk read decompresses the chunk anyway.
    int64_t block = options.block_rows;
    if (s.chunk_rows > 0) {
      block = std::max<int64_t>(1, options.block_rows / s.chunk_rows) * s.chunk_rows;
    }
    Accumulate(d, block, &s.channels, &progress, &done);
    for (const auto& ch : s.channels) {
      if (ch.non_finite > 0) {
        info->notes.push_back(d.Where() + ": channel '" + ch.name + "' has " +
                              std::to_string(ch.non_finite) + " non-finite samples");
      }
    }
    if (s.path == "/u" || s.path == "/y" || s.path == "/x") {
      std::vector<std::string> names, units;
      std::vector<ChannelStats> stats;
      for (const auto& ch : s.channels) {
        names.push_back(ch.name);
        units.push_back(ch.unit);
        stats.push_back(ch.stats);
      }
      for (const std::string& n :
           DataQualityNotes(names, units, stats, "; identify --detrend removes it",
                            "; identify --detrend linear removes it")) {
        info->notes.push_back(d.Where() + " " + n);
      }
    }
  }
  progress.Finish();
}

// Section 1 of docs/hdf5-schema.md: a time series names its channels and carries its own sample
// rate; a table with named columns (FIR taps, a frequency response, controller snapshots) does
// not. A file made by hand without the series' rate is still described when the rows match the
// root's n_samples.
bool IsTimeSeries(const h5::Dataset& d, int64_t root_samples) {
  if (d.rank() != 2 || !d.IsNumeric() || !d.HasAttribute("channel_names")) return false;
  if (d.HasAttribute("sample_rate_hz")) return true;
  return root_samples > 0 && d.rows() == root_samples;
}

void Walk(const h5::Location& loc, int64_t root_samples, FileInfo* info) {
  for (const std::string& name : loc.Children()) {
    if (loc.HasGroup(name)) {
      h5::Group g = loc.OpenGroup(name);
      info->groups.push_back({g.path(), TextAttr(g, "description")});
      Walk(g, root_samples, info);
    } else if (loc.HasDataset(name)) {
      h5::Dataset d = loc.OpenDataset(name);
      // A model file's /evidence (identify's measured-vs-model traces and spectra, many channel
      // pairs each) is listed by shape with the other datasets, not channel by channel.
      const bool evidence = d.path().rfind("/evidence/", 0) == 0;
      if (IsTimeSeries(d, root_samples) && !evidence) {
        info->series.push_back(DescribeSeries(d, &info->notes));
      } else {
        DatasetInfo di;
        di.path = d.path();
        for (hsize_t v : d.dims()) di.shape.push_back(static_cast<int64_t>(v));
        di.type = d.TypeName();
        info->datasets.push_back(std::move(di));
      }
    } else {
      info->notes.push_back(loc.file() + ":" + loc.Child(name) +
                            ": a link that is neither a group nor a dataset (skipped)");
    }
  }
}

std::string Shape(const std::vector<int64_t>& shape) {
  if (shape.empty()) return "scalar";
  std::string s;
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? " x " : "") + std::to_string(shape[i]);
  return s;
}

}  // namespace

bool FileInfoOptions::IsValid(std::string* why) const {
  if (block_rows < 1) {
    if (why) *why = "block_rows: expected >= 1, got " + std::to_string(block_rows);
    return false;
  }
  return true;
}

FileInfo DescribeFile(const std::string& path, const FileInfoOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw UsageError(why);
  if (!InCheckedRead()) {
    return ReadIsolated(path, kHdf5Library, [&] { return DescribeFile(path, options); });
  }
  h5::File f(path, h5::File::Mode::kRead);
  FileInfo info;
  info.path = path;
  std::error_code ec;
  info.file_bytes = static_cast<int64_t>(std::filesystem::file_size(path, ec));

  switch (f.AttributeKind("schema")) {
    case h5::AttrKind::kMissing:
      throw InputError(path +
                       ": HDF5 file but not a vibiso file: the root has no 'schema' "
                       "attribute");
    case h5::AttrKind::kString:
      break;
    default:
      throw InputError(path +
                       ": HDF5 file but not a vibiso file: the root 'schema' attribute "
                       "is not text");
  }
  info.schema = f.GetString("schema");
  if (info.schema.rfind("vibiso.", 0) != 0) {
    throw InputError(path + ": HDF5 file but not a vibiso file: its schema attribute is '" +
                     info.schema + "' (vibiso files have 'vibiso.log', 'vibiso.model', ...)");
  }
  const SchemaId* known = FindSchema(info.schema);
  info.schema_version = static_cast<int>(IntOr(f, "schema_version", 0, &info.notes));
  if (known == nullptr) {
    info.notes.push_back("schema '" + info.schema + "' is not known to this vibiso " +
                         "(described from the shared conventions only)");
  } else if (info.schema_version > known->version) {
    info.notes.push_back("schema_version " + std::to_string(info.schema_version) + " of '" +
                         info.schema + "' was written by a newer vibiso (this one reads up to " +
                         std::to_string(known->version) + "); described best-effort");
  } else if (info.schema_version >= 1) {
    info.schema_known = true;
  }

  if (f.AttributeKind("sample_rate_hz") == h5::AttrKind::kFloat ||
      f.AttributeKind("sample_rate_hz") == h5::AttrKind::kInteger) {
    info.sample_rate_hz = f.GetDouble("sample_rate_hz");
    if (!(info.sample_rate_hz > 0)) {
      info.notes.push_back(path + ": sample_rate_hz is " + ShortNumber(info.sample_rate_hz) +
                           ", expected > 0");
    }
  }
  info.provenance = h5::ReadProvenance(f);
  info.has_time_axis = f.HasAttribute("n_samples");
  const int64_t root_samples = info.has_time_axis ? IntOr(f, "n_samples", 0, &info.notes) : 0;
  Walk(f, root_samples, &info);

  // The log's own series first, in the order people think of them (u, y, x), then the rest by
  // depth and name.
  auto rank = [](const std::string& p) {
    if (p == "/u") return 0;
    if (p == "/y") return 1;
    if (p == "/x") return 2;
    return 3 + static_cast<int>(std::count(p.begin(), p.end(), '/'));
  };
  std::stable_sort(info.series.begin(), info.series.end(),
                   [&](const SeriesInfo& a, const SeriesInfo& b) {
                     const int ra = rank(a.path), rb = rank(b.path);
                     return ra != rb ? ra < rb : a.path < b.path;
                   });

  ComputeStatistics(f, options, &info);

  int64_t longest = 0;
  for (const auto& s : info.series) longest = std::max(longest, s.samples);
  if (!info.has_time_axis && !info.series.empty()) {
    // Time series but no root count: a damaged or hand-made file; the longest series stands in.
    info.notes.push_back(f.WhereAttr("n_samples") + " is missing");
    info.has_time_axis = true;
  }
  info.n_samples = root_samples > 0 ? root_samples : longest;
  for (const auto& s : info.series) {
    // A series that covers part of the record (a model's eta) says where it starts.
    if (s.samples != info.n_samples && !s.partial) {
      info.notes.push_back(path + ":" + s.path + ": " + std::to_string(s.samples) +
                           " samples, the file says " + std::to_string(info.n_samples));
    }
    if (s.sample_rate_hz > 0 && info.sample_rate_hz > 0 &&
        s.sample_rate_hz != info.sample_rate_hz) {
      info.notes.push_back(path + ":" + s.path + ": sample rate " + ShortNumber(s.sample_rate_hz) +
                           " Hz, the file says " + ShortNumber(info.sample_rate_hz) + " Hz");
    }
  }
  if (info.sample_rate_hz > 0 && info.has_time_axis) {
    info.duration_s = static_cast<double>(info.n_samples) / info.sample_rate_hz;
  }
  return info;
}

std::string FileInfo::ToText() const {
  std::ostringstream o;
  o << path << "  (" << HumanBytes(file_bytes) << ")\n";
  auto row = [&](const std::string& key, const std::string& value) {
    o << fmt::format("  {:<10} {}\n", key, value);
  };
  row("schema", schema + " version " + std::to_string(schema_version) +
                    (schema_known ? "" : "  (not fully known to this vibiso)"));
  if (!has_time_axis) {
    if (sample_rate_hz > 0) row("rate", ShortNumber(sample_rate_hz) + " Hz (no time axis)");
  } else if (sample_rate_hz > 0) {
    row("samples", fmt::format("{} at {} Hz = {} s", n_samples, ShortNumber(sample_rate_hz),
                               ShortNumber(duration_s)));
  } else {
    row("samples", std::to_string(n_samples));
  }
  const Provenance& p = provenance;
  if (!p.created_utc.empty() || !p.vibiso_version.empty()) {
    row("created",
        p.created_utc + (p.vibiso_version.empty() ? "" : " by vibiso " + p.vibiso_version));
  }
  if (!p.command_line.empty()) row("command", p.command_line);
  if (p.inputs.empty()) {
    row("inputs", "(none)");
  } else {
    for (size_t i = 0; i < p.inputs.size(); ++i) {
      row(i == 0 ? "inputs" : "", p.inputs[i].path + "  sha256 " + p.inputs[i].sha256);
    }
  }
  if (!groups.empty()) {
    for (size_t i = 0; i < groups.size(); ++i) {
      row(i == 0 ? "groups" : "",
          groups[i].path + (groups[i].description.empty() ? "" : "  " + groups[i].description));
    }
  }
  for (const SeriesInfo& s : series) {
    std::string storage =
        s.chunk_rows > 0 ? "chunked " + std::to_string(s.chunk_rows) + " rows" : "contiguous";
    for (const auto& fl : s.filters) storage += ", " + fl;
    o << fmt::format("\n  {}  {} x {}{}  [{}]\n", s.path, s.samples, s.columns,
                     s.description.empty() ? "" : "  " + s.description, storage);
    if (s.channels.empty()) {
      o << "      (no channels)\n";
      continue;
    }
    size_t w = 7;
    for (const auto& c : s.channels) w = std::max(w, c.name.size());
    size_t wu = 4;
    for (const auto& c : s.channels) wu = std::max(wu, c.unit.size());
    o << fmt::format("      {:<{}}  {:<{}}  {:>12}  {:>12}  {:>12}  {:>12}  {:>12}  {:>7}\n",
                     "channel", w, "unit", wu, "rms", "peak", "mean", "min", "max", "clipped");
    for (const auto& c : s.channels) {
      o << fmt::format(
          "      {:<{}}  {:<{}}  {:>12}  {:>12}  {:>12}  {:>12}  {:>12}  {:>7}{}\n", c.name, w,
          c.unit.empty() ? "-" : c.unit, wu, ShortNumber(c.rms), ShortNumber(c.peak),
          ShortNumber(c.stats.mean), ShortNumber(c.stats.min), ShortNumber(c.stats.max),
          c.stats.clipped,
          c.non_finite > 0 ? "  (" + std::to_string(c.non_finite) + " non-finite)" : "");
    }
  }
  // The provenance lists were shown as "inputs" above.
  std::vector<const DatasetInfo*> others;
  for (const auto& d : datasets) {
    if (d.path.rfind("/provenance/input_", 0) != 0) others.push_back(&d);
  }
  if (!others.empty()) {
    o << "\n  other datasets\n";
    size_t w = 0;
    for (const auto* d : others) w = std::max(w, d->path.size());
    for (const auto* d : others) {
      o << fmt::format("      {:<{}}  {} {}\n", d->path, w, Shape(d->shape), d->type);
    }
  }
  if (!p.options.empty()) {
    o << "\n  options\n";
    std::istringstream lines(p.options);
    std::string line;
    while (std::getline(lines, line)) o << (line.empty() ? "" : "      " + line) << "\n";
  }
  if (!notes.empty()) {
    o << "\n  notes\n";
    for (const auto& n : notes) o << "      " << n << "\n";
  }
  return o.str();
}

nlohmann::json FileInfo::ToJson() const {
  using nlohmann::json;
  json j;
  j["path"] = path;
  j["file_bytes"] = file_bytes;
  j["schema"] = schema;
  j["schema_version"] = schema_version;
  j["schema_known"] = schema_known;
  j["sample_rate_hz"] = sample_rate_hz;
  j["n_samples"] = has_time_axis ? json(n_samples) : json(nullptr);
  j["duration_s"] = has_time_axis ? json(duration_s) : json(nullptr);
  json series_j = json::array();
  for (const SeriesInfo& s : series) {
    json ch = json::array();
    for (const auto& c : s.channels) {
      ch.push_back({{"name", c.name},
                    {"unit", c.unit},
                    {"rms", c.rms},
                    {"peak", c.peak},
                    {"mean", c.stats.mean},
                    {"min", c.stats.min},
                    {"max", c.stats.max},
                    {"std", c.stats.std},
                    {"drift", c.stats.drift},
                    {"clipped", c.stats.clipped},
                    {"non_finite", c.non_finite}});
    }
    series_j.push_back({{"path", s.path},
                        {"description", s.description},
                        {"n_samples", s.samples},
                        {"columns", s.columns},
                        {"sample_rate_hz", s.sample_rate_hz},
                        {"chunk_rows", s.chunk_rows},
                        {"filters", s.filters},
                        {"channels", ch}});
  }
  j["series"] = series_j;
  json ds = json::array();
  for (const auto& d : datasets)
    ds.push_back({{"path", d.path}, {"shape", d.shape}, {"type", d.type}});
  j["datasets"] = ds;
  json gs = json::array();
  for (const auto& g : groups) gs.push_back({{"path", g.path}, {"description", g.description}});
  j["groups"] = gs;
  json inputs = json::array();
  for (const auto& in : provenance.inputs)
    inputs.push_back({{"path", in.path}, {"sha256", in.sha256}});
  j["provenance"] = {{"vibiso_version", provenance.vibiso_version},
                     {"created_utc", provenance.created_utc},
                     {"command_line", provenance.command_line},
                     {"options", provenance.options},
                     {"inputs", inputs}};
  j["notes"] = notes;
  return j;
}

}  // namespace vibiso
