#include "vibiso/core/resources.h"

#include <sys/statvfs.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// A size from the environment variable `name`, if set.
std::optional<double> EnvironmentLimit(const char* name) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return std::nullopt;
  const std::optional<double> v = ParseByteSize(text);
  if (!v) {
    throw UsageError(std::string(name) +
                     ": expected a size in bytes such as 2000000000 or 2G, got '" + text + "'");
  }
  return v;
}

// The first number of a one-line file such as memory.max ("max" when unlimited: nullopt).
std::optional<double> ReadNumberFile(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  if (end == word.c_str() || !std::isfinite(v) || v < 0) return std::nullopt;
  return v;
}

// memory.max - memory.current of this process's cgroup (v2), when it has a limit.
std::optional<double> CgroupMemoryHeadroom() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, group;
  while (std::getline(self, line)) {
    if (line.compare(0, 3, "0::") == 0) group = line.substr(3);  // the v2 hierarchy
  }
  if (group.empty()) return std::nullopt;
  // Inside a container the process's own group is often the root of the mounted tree.
  for (const std::string& dir : {"/sys/fs/cgroup" + group, std::string("/sys/fs/cgroup")}) {
    const std::optional<double> max = ReadNumberFile(dir + "/memory.max");
    if (!max) continue;
    const double current = ReadNumberFile(dir + "/memory.current").value_or(0.0);
    return std::max(0.0, *max - current);
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> ParseByteSize(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(v) || v < 0 || *begin == '-' || *begin == '+')
    return std::nullopt;
  std::string unit(end);
  if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
  double scale = 1.0;
  if (unit.empty()) {
  } else if (unit == "k" || unit == "K") {
    scale = 1e3;
  } else if (unit == "M") {
    scale = 1e6;
  } else if (unit == "G") {
    scale = 1e9;
  } else if (unit == "T") {
    scale = 1e12;
  } else {
    return std::nullopt;
  }
  return v * scale;
}

std::optional<double> AvailableMemoryBytes() {
  if (const std::optional<double> limit = EnvironmentLimit("VIBISO_MEMORY_LIMIT")) return limit;
  std::optional<double> available;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (meminfo >> key >> kb) {
    std::getline(meminfo, unit);
    if (key == "MemAvailable:") {
      available = kb * 1024.0;
      break;
    }
  }
  if (const std::optional<double> cg = CgroupMemoryHeadroom()) {
    available = available ? std::min(*available, *cg) : *cg;
  }
  return available;
}

std::optional<double> FreeDiskBytes(const std::string& path) {
  if (const std::optional<double> limit = EnvironmentLimit("VIBISO_DISK_LIMIT")) return limit;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(path);
  if (!fs::exists(p, ec)) p = p.parent_path();
  if (p.empty()) p = ".";
  struct statvfs st {};
  if (statvfs(p.c_str(), &st) != 0) return std::nullopt;
  return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
}

std::string FormatBytes(double bytes) {
  static const char* const kUnits[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 999.5 && u < 6) {
    bytes /= 1000.0;
    ++u;
  }
  char text[64];
  if (u == 0) {
    std::snprintf(text, sizeof text, "%.0f B", bytes);
  } else {
    std::snprintf(text, sizeof text, "%.3g %s", bytes, kUnits[u]);
  }
  return text;
}

std::optional<std::string> MemoryShortfall(double bytes, const std::string& what,
                                           const std::string& advice) {
  const std::optional<double> available = AvailableMemoryBytes();
  if (!available || !(bytes > *available)) return std::nullopt;
  return what + " needs about " + FormatBytes(bytes) + " of memory; " + FormatBytes(*available) +
         " is available (" + advice + ")";
}

void CheckMemoryFor(double bytes, const std::string& what, const std::string& advice) {
  if (const std::optional<std::string> why = MemoryShortfall(bytes, what, advice)) {
    throw UsageError(*why);
  }
}

void CheckDiskFor(double bytes, const std::string& path, const std::string& what,
                  const std::string& advice) {
  const std::optional<double> free = FreeDiskBytes(path);
  if (!free || !(bytes > *free)) return;
  throw OutputError(what + " needs about " + FormatBytes(bytes) + " of disk for " + path + "; " +
                    FormatBytes(*free) + " is free on its file system (" + advice + ")");
}

}  // namespace vibiso
