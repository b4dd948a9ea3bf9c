#include "vibiso/files/atomic_output.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "vibiso/core/error.h"

namespace vibiso {
namespace fs = std::filesystem;

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (stat(a.c_str(), &sa) != 0 || stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void CheckOutputPath(const std::string& target, const std::vector<std::string>& inputs) {
  if (target.empty()) throw OutputError("output path is empty");
  for (const auto& in : inputs) {
    if (in == target || SameFile(in, target)) {
      throw OutputError(target + ": output path is the same file as input " + in +
                        "; choose another -o so the input is not overwritten");
    }
  }
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw OutputError(target + ": output path is a directory");
  fs::path dir = fs::path(target).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    throw OutputError(target + ": output directory " + dir.string() + " does not exist");
  }
}

std::vector<std::string> RemoveStaleTemporaries(const std::string& target) {
  std::vector<std::string> removed;
  const fs::path t(target);
  const std::string prefix = t.filename().string() + ".tmp.";
  const fs::path dir = t.parent_path().empty() ? fs::path(".") : t.parent_path();
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    // "<pid>.<n>", both all digits.
    const std::string rest = name.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    auto digits = [](const std::string& x) {
      return !x.empty() && x.size() <= 9 && x.find_first_not_of("0123456789") == std::string::npos;
    };
    if (dot == std::string::npos || !digits(rest.substr(0, dot)) || !digits(rest.substr(dot + 1))) {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(rest.substr(0, dot)));
    if (pid <= 0 || pid == getpid()) continue;
    // Only a process that certainly no longer runs: kill(pid, 0) fails with ESRCH.
    if (kill(pid, 0) == 0 || errno != ESRCH) continue;
    if (std::remove(it->path().c_str()) == 0) {
      removed.push_back(it->path().string());
      std::fprintf(stderr,
                   "vibiso: note: removed %s, a temporary left by process %ld, which no "
                   "longer runs (an interrupted earlier run)\n",
                   it->path().c_str(), static_cast<long>(pid));
    }
  }
  return removed;
}

AtomicOutput::AtomicOutput(std::string target, const std::vector<std::string>& inputs)
    : target_(std::move(target)) {
  CheckOutputPath(target_, inputs);
  RemoveStaleTemporaries(target_);
  static std::atomic<int> counter{0};
  temp_ = target_ + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicOutput::Commit() {
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    throw OutputError(target_ + ": cannot rename the finished temporary file into place: " +
                      std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace vibiso
