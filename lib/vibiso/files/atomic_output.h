// AtomicOutput: write a file under a temporary name beside the target, rename when complete.
//
// An interrupted or failed stage therefore never leaves a half-written output, and an existing
// target is replaced only by a complete file. The temporary lives in the same directory as the
// target ("<target>.tmp.<pid>.<n>") so the rename is atomic on POSIX file systems. A process
// killed outright (SIGKILL, a power cut) cannot remove its temporary: the next AtomicOutput for
// the same target removes every "<target>.tmp.<pid>.<n>" whose process no longer exists, with a
// one-line note on stderr (RemoveStaleTemporaries), so nothing stale accumulates. An interrupt
// (SIGINT, SIGTERM, SIGHUP) leaves no temporary file at all once InstallInterruptCleanup() has run:
// its handler unlinks the temporaries of every live AtomicOutput, then the process dies of the
// signal as before.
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
  int interrupt_slot_ = -1;  // this temporary's entry in the interrupt handler's table, or -1
};

// The checks of the constructor, without making a temporary name: lets a stage refuse a bad -o
// before doing the work. Throws OutputError.
void CheckOutputPath(const std::string& target, const std::vector<std::string>& inputs = {});

// Removes the temporaries "<target>.tmp.<pid>.<n>" beside target (files, or folders with what
// they hold) whose process pid no longer exists (kill(pid, 0) fails with ESRCH); a running
// process's, this process's and any other entry are kept. Returns the paths removed; notes each
// on stderr.
std::vector<std::string> RemoveStaleTemporaries(const std::string& target);

// For outputs that replace an earlier one in two renames (target -> "<target>.old.<pid>", then
// the temporary -> target), such as the report folder: a process killed between the two leaves
// the earlier output only as "<target>.old.<pid>". For each such entry of a process that no
// longer runs: when target is missing, renames it back onto target (so the earlier output is
// never lost), else removes it; notes each on stderr. Returns the paths acted on.
std::vector<std::string> RecoverStaleEarlierOutputs(const std::string& target);

// Installs a handler for SIGINT, SIGTERM and SIGHUP (those whose action is still the default;
// an ignored SIGHUP under nohup stays ignored) that unlinks the temporary file of every
// AtomicOutput not yet committed or destroyed, restores the default action and re-raises the
// signal, so the exit status is still "killed by signal". Async-signal-safe: the paths are kept
// in a fixed table (32 entries; a temporary that finds the table full, or a path of 4096 bytes
// or more, is only cleaned by the next run). Folders (the report's) are left for the next run
// (RemoveStaleTemporaries). Call once, early in main.
void InstallInterruptCleanup();

// True when a and b name the same existing file (same device and inode).
bool SameFile(const std::string& a, const std::string& b);

}  // namespace vibiso
