// AtomicOutput: write a file under a temporary name beside the target, rename when complete.
//
// An interrupted or failed stage therefore never leaves a half-written output, and an existing
// target is replaced only by a complete file. The temporary lives in the same directory as the
// target ("<target>.tmp.<pid>.<n>") so the rename is atomic on POSIX file systems.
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

// True when a and b name the same existing file (same device and inode).
bool SameFile(const std::string& a, const std::string& b);

}  // namespace vibiso
