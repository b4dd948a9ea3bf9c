// Memory and disk this machine can give a stage, and the up-front check that refuses work which
// would need more (issue 18): a record, order or resampling that needs 2 TB is refused at once
// with the estimate, instead of being found by the OOM killer or a full disk hours later.
//
// Available memory is MemAvailable of /proc/meminfo, or the cgroup v2 limit of this process
// (memory.max minus memory.current of its cgroup in /sys/fs/cgroup) when that is smaller. The
// environment variable VIBISO_MEMORY_LIMIT (bytes, or with a suffix k, M, G, T: powers of 1000,
// e.g. "50M") replaces both, for tests and for users who share a machine; VIBISO_DISK_LIMIT does
// the same for free disk space. Estimates are of the dominant arrays, not exact: a stage is
// refused only when the estimate exceeds what is available.
#pragma once

#include <optional>
#include <string>

namespace vibiso {

// Bytes of memory available to this process; nullopt when nothing says (no /proc/meminfo).
// Throws UsageError for a VIBISO_MEMORY_LIMIT that is not a size.
std::optional<double> AvailableMemoryBytes();

// Bytes free for an unprivileged user on the file system holding `path` (statvfs f_bavail x
// f_frsize of the path, or of its directory when the path does not exist yet); nullopt when
// statvfs fails. VIBISO_DISK_LIMIT replaces it when set.
std::optional<double> FreeDiskBytes(const std::string& path);

// "2.1 TB", "22.9 GB", "512 kB", "12 B" (powers of 1000, three significant digits).
std::string FormatBytes(double bytes);

// Parses a size: digits with an optional fraction or exponent, then an optional k/M/G/T (and
// an optional trailing B). nullopt when the text is not one.
std::optional<double> ParseByteSize(const std::string& text);

// The message CheckMemoryFor would throw, or nullopt when `bytes` fits: for callers that add
// their own prefix (a study file's key).
std::optional<std::string> MemoryShortfall(double bytes, const std::string& what,
                                           const std::string& advice);

// Throws UsageError "<what> needs about <bytes> of memory; <available> is available (<advice>)"
// when `bytes` exceeds AvailableMemoryBytes(). `what` names the option and value at fault, e.g.
// "simulate: --duration 1e7 at 2000 Hz" and `advice` says how to ask for less.
void CheckMemoryFor(double bytes, const std::string& what, const std::string& advice);

// Throws OutputError "<what> needs about <bytes> of disk for <path>; <free> is free on its
// file system (<advice>)" when `bytes` exceeds FreeDiskBytes(path).
void CheckDiskFor(double bytes, const std::string& path, const std::string& what,
                  const std::string& advice);

}  // namespace vibiso
