// Describing any vibiso HDF5 file (log, model, ff, replay; docs/hdf5-schema.md) for people and
// scripts: what `vibiso info` prints.
//
// The description is generic, driven by the shared conventions rather than by one schema: the
// root attributes (schema, schema_version, sample_rate_hz, n_samples, provenance), every
// time-series dataset (a 2-D numeric dataset with `channel_names` and its own `sample_rate_hz`,
// or, in a file written without the latter, as many rows as the root's `n_samples`) with its
// channel names, units and per-channel statistics, every other dataset (matrices, tables with
// named columns such as FIR taps or frequency responses) by shape and type, and every group.
// Statistics are computed streaming, `block_rows` rows at a time, so a multi-gigabyte log is
// described in bounded memory:
//
//   rms_c  = sqrt( (1/N_c) sum_k y(k, c)^2 )   over the N_c finite samples of channel c
//   peak_c = max_k |y(k, c)|                   over the finite samples
// and mean, min, max, standard deviation, drift and clipped samples as dsp/channel_stats.h
// defines them; the recorded series (/u, /y, /x) get its offset, drift and clipping notes.
//
// Non-finite samples are counted, not included, so a damaged file is still described.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/dsp/channel_stats.h"

namespace vibiso {

struct FileInfoOptions {
  // Rows read at a time for the statistics (>= 1). Rounded to whole chunks when the dataset is
  // chunked. Memory used is about block_rows x channels x 16 bytes.
  int64_t block_rows = 65536;
  // Draw a progress line on stderr while computing statistics (only if it is a terminal).
  bool progress = false;
  bool IsValid(std::string* why) const;
};

struct ChannelInfo {
  std::string name;
  std::string unit;
  double rms = 0.0;        // of the finite samples, in `unit`
  double peak = 0.0;       // largest |value| of the finite samples, in `unit`
  int64_t non_finite = 0;  // NaN / Inf samples (a valid vibiso file has none)
  ChannelStats stats;      // mean, min, max, std, drift, clipped (dsp/channel_stats.h)
};

struct SeriesInfo {
  std::string path;                   // "/y", "/truth/disturbance"
  std::string description;            // the dataset's `description` attribute ("" if none)
  int64_t samples = 0;                // rows
  int64_t columns = 0;                // channels
  double sample_rate_hz = 0.0;        // the dataset's own attribute, 0 when absent
  bool partial = false;               // covers part of the record (attribute first_sample)
  int64_t chunk_rows = 0;             // 0 = contiguous
  std::vector<std::string> filters;   // "shuffle", "deflate", ...
  std::vector<ChannelInfo> channels;  // one per column (names "column N" if unnamed)
};

struct DatasetInfo {  // every dataset that is not a time series: plant matrices, string lists
  std::string path;
  std::vector<int64_t> shape;  // as h5py reports it
  std::string type;            // "float64", "string", ...
};

struct GroupInfo {
  std::string path;         // "/provenance", "/truth/plant"
  std::string description;  // the group's `description` attribute ("" if none)
};

struct FileInfo {
  std::string path;
  int64_t file_bytes = 0;
  std::string schema;  // "vibiso.log", ...
  int schema_version = 0;
  bool schema_known = false;    // this vibiso knows the schema and version
  double sample_rate_hz = 0.0;  // root attribute, 0 when absent
  // A file with a time axis (log, replay, model) has a root `n_samples`; a feedforward file has
  // none, and then n_samples and duration_s are 0 and printed as absent (JSON null).
  bool has_time_axis = false;
  int64_t n_samples = 0;    // root attribute (or the longest series when it is absent)
  double duration_s = 0.0;  // n_samples / sample_rate_hz, 0 when either is unknown
  std::vector<SeriesInfo> series;
  std::vector<DatasetInfo> datasets;
  std::vector<GroupInfo> groups;
  Provenance provenance;
  std::vector<std::string> notes;  // what looks wrong or unusual, one line each

  // Human-readable, several lines, ending with a newline.
  std::string ToText() const;
  // Every field above; numbers as numbers (non-finite statistics cannot occur: they are counted).
  nlohmann::json ToJson() const;
};

// Describes a vibiso HDF5 file. Throws InputError (one line, starting with `path`) when the file
// is missing, unreadable, not HDF5, or HDF5 but not vibiso's (naming what its `schema` attribute
// is, or that it has none). A newer schema_version or an unknown vibiso.* kind is described
// best-effort with a note, not refused: this is the tool for looking at files you cannot read.
FileInfo DescribeFile(const std::string& path, const FileInfoOptions& options = {});

}  // namespace vibiso
