// Progress: a one-line progress indicator on stderr for long work.
//
// Shown only when stderr is a terminal and the user did not pass --quiet, so batch logs and
// pipes stay clean. Cheap to call per block: it redraws at most ~10 times a second.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace vibiso {

class Progress {
 public:
  // total <= 0 means unknown (shows a count instead of a percentage). `enabled` is ANDed with
  // "stderr is a terminal".
  Progress(std::string label, int64_t total, bool enabled);
  ~Progress();  // without Finish(): clears the line (the work failed), prints nothing more
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Update(int64_t done);
  void Finish();

  static bool StderrIsTerminal();

 private:
  std::string label_;
  int64_t total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace vibiso
