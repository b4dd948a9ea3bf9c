// Reading and writing log files (schema "vibiso.log", docs/hdf5-schema.md).
//
// Plain float64 datasets, time x channel (h5py shape (N, channels); MATLAB h5read gives the
// transpose), chunked along time so long logs stream, optional deflate. Channel names, units and
// the sample rate are attributes; the root carries schema name/version and provenance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vibiso/core/log.h"
#include "vibiso/files/schemas.h"

namespace vibiso {

inline constexpr const char* kLogSchemaName = kLogSchema.name;
inline constexpr int kLogSchemaVersion = kLogSchema.version;

struct LogWriteOptions {
  int compression = 0;        // deflate level, 0 (off) .. 9; 0 keeps h5py/MATLAB reads fastest
  int64_t chunk_rows = 8192;  // rows per HDF5 chunk, 1 .. 2^24; the streaming block size too
                              // (a log shorter than this is stored as one chunk of its length)
  bool IsValid(std::string* why) const;
};

struct ChannelSet {
  std::vector<std::string> names;
  std::vector<std::string> units;
  size_t size() const { return names.size(); }
};

// Streaming writer: declare the channel sets, append rows block by block, Close() commits.
// Writes to a temporary beside `path` and renames on Close(); destroyed without Close() (e.g.
// on an exception) it removes the temporary, so no partial output is ever left. Memory is
// bounded: at most chunk_rows rows are held back (until the log is one chunk long), after that
// each block goes straight to the file. Errors name `path` (not the temporary).
class LogWriter {
 public:
  // `protect` lists input paths the output must not overwrite (OutputError if path is one).
  LogWriter(const std::string& path, double fs, const ChannelSet& u, const ChannelSet& y,
            const std::optional<ChannelSet>& x, const Provenance& provenance,
            const LogWriteOptions& options = {}, const std::vector<std::string>& protect = {});
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Appends rows; all blocks must have the same number of rows and the declared channel counts
  // (x_rows has 0 columns when the log has no reference). Values must be finite (InputError
  // naming the dataset, channel and sample index otherwise).
  void Append(const Eigen::Ref<const Eigen::MatrixXd>& u_rows,
              const Eigen::Ref<const Eigen::MatrixXd>& y_rows,
              const Eigen::Ref<const Eigen::MatrixXd>& x_rows);
  // Simulated logs: the truth group, written whole (it is as long as the log).
  void SetTruth(const LogTruth& truth);
  // Finishes the file (n_samples attribute, flush) and renames it into place.
  void Close();
  int64_t rows_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a whole in-memory log (validated first) through LogWriter.
void WriteLog(const Log& log, const std::string& path, const LogWriteOptions& options = {},
              const std::vector<std::string>& protect = {});

// Reads and validates a log: schema name and version, required datasets, matching lengths,
// finite values, positive sample rate. Throws InputError saying exactly what is wrong.
Log ReadLog(const std::string& path);

}  // namespace vibiso
