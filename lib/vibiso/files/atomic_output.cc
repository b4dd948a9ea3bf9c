#include "vibiso/files/atomic_output.h"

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

AtomicOutput::AtomicOutput(std::string target, const std::vector<std::string>& inputs)
    : target_(std::move(target)) {
  CheckOutputPath(target_, inputs);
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
