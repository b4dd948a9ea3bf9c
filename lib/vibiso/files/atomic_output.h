// AtomicOutput: write a file under a temporary name beside the target, rename when complete.
//
// An interrupted or failed stage therefore never leaves a half-written output, and an existing
// target is replaced only by a complete file. The temporary lives in the same directory as the
// target ("<target>.tmp.<pid>.<n>") so the rename is atomic on POSIX file systems. A process
// killed outright (SIGKILL, a power cut) cannot remove its temporary: the next AtomicOutput for
// the same target removes every "<target>.tmp.<pid>.<n>" whose process no longer exists, with a
// one-line note on stderr (RemoveStaleTemporaries), so nothing stale accumulates.
#pragma once

#include <string>
#include <vector>

namespace vibiso {

class AtomicOutput {
 public:
  // Throws OutputError if `target` is empty, is one of `inputs` (same file, also through links
  // or different spellings), is a directory, or its directory does not exist.
  explicit AtomicOutput(std::string target, const std::vector<std::string>& inputs = {});
  ~AtomicOutput();  // removes the temporary unless Commit() succeeded
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& temp_path() const { return temp_; }
  const std::string& target() const { return target_; }

  // Renames the temporary onto the target. Throws OutputError on failure.
  void Commit();

 private:
  std::string target_;
  std::string temp_;
  bool committed_ = false;
};

// The checks of the constructor, without making a temporary name: lets a stage refuse a bad -o
// before doing the work. Throws OutputError.
void CheckOutputPath(const std::string& target, const std::vector<std::string>& inputs = {});

// Removes the temporaries "<target>.tmp.<pid>.<n>" beside target whose process pid no longer
// exists (kill(pid, 0) fails with ESRCH); a running process's, this process's and any other
// file are kept. Returns the paths removed; notes each on stderr.
std::vector<std::string> RemoveStaleTemporaries(const std::string& target);

// True when a and b name the same existing file (same device and inode).
bool SameFile(const std::string& a, const std::string& b);

}  // namespace vibiso
