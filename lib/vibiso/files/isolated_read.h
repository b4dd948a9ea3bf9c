// ReadIsolated: run a file reader once in a child process before running it here, so that a
// damaged or hostile file gives a one-line error instead of a crash or a hang (issue 18).
//
// libhdf5 (and matio on top of it) trusts much of what it reads. In a damaged file, a global-heap
// reference, a v1 B-tree node or an object-header message that points elsewhere can send it past
// the end of a buffer (SIGSEGV, SIGABRT) or round a cycle (no end); vibiso cannot patch Debian's
// libraries, and no signal handler can recover from either. So every reader of a whole file
// (ReadLog, ReadModelFile, ReadFeedforwardFile, DescribeFile, the report's and export's
// readers, the .mat reader) is run first in a forked child (core/child_process.h): the
// child is a copy of this process at that instant, so it executes exactly the reading this
// process is about to do, and meets any crash or hang first. Then:
//   - the child was killed by a signal, or a sanitizer stopped it: InputError
//     "<file>: damaged file: the HDF5 library crashed reading it (SIGSEGV in a checking
//     process); vibiso did not read it further" (exit 3);
//   - the child did not finish within the time limit: InputError "<file>: damaged file: reading
//     it did not finish in 5.1 s (a loop in its structure?); ..." (exit 3);
//   - the child finished, with or without a vibiso error: the reader runs here, and meets the
//     same error (if any) and reports it as usual.
// Readers called inside a checked reader (the report's ReadHeader inside ReadModelInput, say)
// are not checked again.
//
// Time limit: 5 s plus 1 s per 20 MB of file (vibiso reads its files at several hundred MB/s
// here), or VIBISO_READ_CHECK_TIMEOUT_S seconds when that environment variable is a positive
// number (slow network file systems). VIBISO_READ_CHECK=off skips the child (for files known to
// be sound, at the user's risk). Both in docs/hdf5-schema.md, "Damaged files".
//
// Cost: the file is read twice, plus one fork (measured in docs/hdf5-schema.md).
#pragma once

#include <functional>
#include <string>

namespace vibiso {

// The name of the library in the messages of HDF5 readers.
inline constexpr const char* kHdf5Library = "the HDF5 library";

// Runs `read` in a child as above; `path` sets the time limit, `display` names the file in the
// message, `library` names what crashed ("the HDF5 library", "matio"). Returns normally when
// `read` may be run here (it finished in the child, with or without a vibiso::Error).
void CheckReadInChild(const std::string& path, const std::string& display,
                      const std::string& library, const std::function<void()>& read);

// True while a checked read runs (here or in its child): nested readers skip the check.
bool InCheckedRead();

// Marks a checked read for its lifetime (InCheckedRead() is true until it ends).
class CheckedReadScope {
 public:
  CheckedReadScope();
  ~CheckedReadScope();
  CheckedReadScope(const CheckedReadScope&) = delete;
  CheckedReadScope& operator=(const CheckedReadScope&) = delete;

 private:
  bool outer_;
};

// The usual form: `return ReadIsolated(path, "the HDF5 library", [&] { return ReadNow(path); });`
template <typename Read>
auto ReadIsolated(const std::string& path, const std::string& library, Read read)
    -> decltype(read()) {
  if (InCheckedRead()) return read();
  CheckedReadScope scope;
  CheckReadInChild(path, path, library, [&read] { (void)read(); });
  return read();
}

}  // namespace vibiso
