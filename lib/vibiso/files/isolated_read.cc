#include "vibiso/files/isolated_read.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <new>
#include <string>

#include "vibiso/core/child_process.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

// The time limit: a base for opening and metadata, plus the reading at a rate well below what
// vibiso reads its files at here (several hundred MB/s), so a sound file on a slow disk passes.
constexpr double kBaseTimeoutS = 5.0;
constexpr double kTimeoutBytesPerS = 20e6;
// The child's exit codes when `read` returned or threw a vibiso::Error; anything else (another
// code, a signal, a sanitizer's 86) means the library under the reader failed.
constexpr int kReadReturned = 0;
constexpr int kReadThrew = 3;
constexpr int kReadOutOfMemory = 4;
constexpr int kReadOtherException = 5;

bool in_checked_read = false;

}  // namespace

bool InCheckedRead() { return in_checked_read; }

CheckedReadScope::CheckedReadScope() : outer_(in_checked_read) { in_checked_read = true; }
CheckedReadScope::~CheckedReadScope() { in_checked_read = outer_; }

void CheckReadInChild(const std::string& path, const std::string& display,
                      const std::string& library, const std::function<void()>& read) {
  const char* mode = std::getenv("VIBISO_READ_CHECK");
  if (mode != nullptr && std::string(mode) == "off") return;
  struct stat st {};
  const double bytes = stat(path.c_str(), &st) == 0 ? static_cast<double>(st.st_size) : 0.0;
  double timeout = kBaseTimeoutS + bytes / kTimeoutBytesPerS;
  if (const char* t = std::getenv("VIBISO_READ_CHECK_TIMEOUT_S")) {
    char* end = nullptr;
    const double v = std::strtod(t, &end);
    if (end != t && *end == '\0' && v > 0 && std::isfinite(v)) timeout = v;
  }
  const ChildOutcome r = RunInChild(
      [&read] {
        try {
          read();
        } catch (const Error&) {
          return kReadThrew;
        } catch (const std::bad_alloc&) {
          return kReadOutOfMemory;
        } catch (...) {
          return kReadOtherException;
        }
        return kReadReturned;
      },
      timeout);
  const std::string tail = " in a checking process); vibiso did not read it further";
  switch (r.kind) {
    case ChildOutcome::Kind::kExited:
      // An internal error is left for the read here to show as such.
      if (r.exit_code == kReadReturned || r.exit_code == kReadThrew ||
          r.exit_code == kReadOtherException) {
        return;
      }
      if (r.exit_code == kReadOutOfMemory) {
        throw InputError(display + ": reading it needs more memory than is available (found" +
                         tail);
      }
      throw InputError(display + ": damaged file: " + library + " failed reading it (exit status " +
                       std::to_string(r.exit_code) + tail);
    case ChildOutcome::Kind::kSignaled:
      throw InputError(display + ": damaged file: " + library + " crashed reading it (" +
                       SignalName(r.signal) + tail);
    case ChildOutcome::Kind::kTimedOut:
      throw InputError(display + ": damaged file: reading it did not finish in " +
                       ShortNumber(timeout, 3) +
                       " s (a loop in its structure?); set VIBISO_READ_CHECK_TIMEOUT_S for a "
                       "slow file system");
    case ChildOutcome::Kind::kNoChild:
      // No process to check in (out of process slots or memory): read unchecked rather than
      // refuse every file; hdf5_util.cc's size checks still bound what is allocated.
      return;
  }
}

}  // namespace vibiso
