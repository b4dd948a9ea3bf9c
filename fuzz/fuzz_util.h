// Shared by the fuzz harnesses (fuzz/*_fuzz.cc): the readers under test take paths, so each
// input is written to a file of this process's own before it is read.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/files/ingest/ingest.h"

namespace vibiso::fuzz {

// A path of this process's own, "<dir>/vibiso-fuzz-<pid>-<name>": <dir> is /dev/shm when it is
// writable (no disk traffic at thousands of inputs a second), else $TMPDIR, else /tmp. Each
// harness is one process, so the pid keeps parallel fuzzers (-jobs) apart. The file is removed
// at a normal exit; a crash leaves it (the crashing input is saved by libFuzzer anyway).
inline std::string ScratchPath(const std::string& name) {
  static const std::string dir = [] {
    if (access("/dev/shm", W_OK) == 0) return std::string("/dev/shm");
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp");
  }();
  return dir + "/vibiso-fuzz-" + std::to_string(getpid()) + "-" + name;
}

// Writes `size` bytes to `path` (replacing it) and registers it for removal at exit. Aborts if
// it cannot: a harness that silently tests nothing would be worse than one that stops.
inline void WriteScratch(const std::string& path, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
  static bool registered = false;
  static std::string paths[4];
  static int count = 0;
  for (int i = 0; i < count; ++i) {
    if (paths[i] == path) return;
  }
  if (count < 4) paths[count++] = path;
  if (!registered) {
    registered = true;
    std::atexit([] {
      for (int i = 0; i < count; ++i) unlink(paths[i].c_str());
    });
  }
}

// Removes a file the code under test may have written (ingest's log), ignoring absence.
inline void RemoveScratch(const std::string& path) { unlink(path.c_str()); }

// A damaged file that makes libhdf5 or matio loop is stopped by the checking child of
// files/isolated_read.h after its time limit (5 s for small files); a harness runs several
// readers per input under libFuzzer's 10 s limit per input, so it sets 1 s (unless the
// environment already sets one). Call at the start of each input; it acts once.
inline void ShortReadCheckLimit() {
  static const bool done = [] { return setenv("VIBISO_READ_CHECK_TIMEOUT_S", "1", 0) == 0; }();
  (void)done;
}

// The whole ingest of `o.input` into the scratch log `o.output` (no inputs, no progress),
// vibiso's errors ignored; the log is removed afterwards.
inline void IngestToScratch(IngestOptions o) {
  o.inputs = "none";
  o.progress = false;
  try {
    (void)Ingest(o);
  } catch (const Error&) {
  }
  RemoveScratch(o.output);
}

}  // namespace vibiso::fuzz
