#include "vibiso/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace vibiso {

Progress::Progress(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled && StderrIsTerminal()) {}

// Destroyed without Finish() means the work failed or was abandoned: clear the line instead of
// claiming "done", so the error message that follows stands alone.
Progress::~Progress() {
  if (enabled_ && drawn_) {
    std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 12, "");
    std::fflush(stderr);
  }
}

bool Progress::StderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

void Progress::Update(int64_t done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  drawn_ = true;
  if (total_ > 0) {
    std::fprintf(stderr, "\r%s: %5.1f%%", label_.c_str(), 100.0 * done / total_);
  } else {
    std::fprintf(stderr, "\r%s: %lld", label_.c_str(), static_cast<long long>(done));
  }
  std::fflush(stderr);
}

void Progress::Finish() {
  if (!enabled_ || !drawn_) return;
  std::fprintf(stderr, "\r%s: done          \n", label_.c_str());
  drawn_ = false;
}

}  // namespace vibiso
