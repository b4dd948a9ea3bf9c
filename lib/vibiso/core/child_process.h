// RunInChild: run a piece of work in a forked child process, with a time limit, and report how
// it ended without letting a crash or a hang in it reach this process.
//
// For code vibiso cannot make safe itself: a system library that trusts what it reads from a
// file (libhdf5 on a damaged file can read past a buffer or loop round a cycle; files/
// hdf5_check.h). The child inherits a copy of this process, runs `work`, and leaves with
// _exit(work's return value): no destructors, no atexit handlers, no buffered output of the
// parent's flushed twice. Its stdout and stderr go to /dev/null, and its handlers of fatal
// signals (the sanitizers', libFuzzer's, vibiso's own for SIGINT/SIGTERM) are reset to the
// default, so a crash in it kills only it and writes nothing.
//
// Not for work whose results are needed: nothing comes back but the exit status. POSIX only;
// call it while this process has one thread (fork copies only the calling thread).
#pragma once

#include <functional>

namespace vibiso {

struct ChildOutcome {
  enum class Kind {
    kExited,    // the child returned from `work` (or called _exit); exit_code holds the status
    kSignaled,  // a signal ended it (SIGSEGV, SIGABRT, SIGBUS, SIGKILL from elsewhere, ...)
    kTimedOut,  // it ran past the time limit and was killed with SIGKILL
    kNoChild,   // fork() failed (no process slots or memory): the work was not run
  };
  Kind kind = Kind::kNoChild;
  int exit_code = -1;  // kExited: 0..255
  int signal = 0;      // kSignaled: the signal number
  double seconds = 0;  // wall time until the child ended or was killed
};

// Runs `work` in a child and waits at most `timeout_s` seconds (> 0) for it. The child's exit
// code is work's return value modulo 256; a sanitizer's error report in the child (which would
// otherwise exit through the sanitizer's death callback) ends it with exit code 86.
ChildOutcome RunInChild(const std::function<int()>& work, double timeout_s);

// "SIGSEGV", "SIGABRT", ... ("signal 42" for others).
const char* SignalName(int signal);

}  // namespace vibiso
