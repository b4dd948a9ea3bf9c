#include "vibiso/core/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>

// The sanitizers' runtime exports this; libFuzzer registers a death callback through it that
// writes a crash artifact, which a child must not do for a crash that is caught here.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));

namespace vibiso {
namespace {

constexpr int kSanitizerDeathExit = 86;

void ChildDeath() { _exit(kSanitizerDeathExit); }

// In the child: quiet, default fatal-signal actions, then the work.
[[noreturn]] void BecomeChild(const std::function<int()>& work, int keep_fd) {
  const int devnull = open("/dev/null", O_RDWR);
  if (devnull >= 0) {
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    if (devnull > STDERR_FILENO) close(devnull);
  }
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGALRM, SIGINT, SIGTERM, SIGHUP,
                SIGPIPE, SIGXCPU}) {
    std::signal(s, SIG_DFL);
  }
  if (&__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(&ChildDeath);
  (void)keep_fd;  // held open until _exit: its closing tells the parent the child has ended
  int code = 1;
  try {
    code = work();
  } catch (...) {
    code = 1;
  }
  _exit(code & 0xff);
}

}  // namespace

const char* SignalName(int signal) {
  switch (signal) {
    case SIGSEGV:
      return "SIGSEGV";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGILL:
      return "SIGILL";
    case SIGABRT:
      return "SIGABRT";
    case SIGTRAP:
      return "SIGTRAP";
    case SIGKILL:
      return "SIGKILL";
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGALRM:
      return "SIGALRM";
    case SIGXCPU:
      return "SIGXCPU";
    default:
      return "another signal";
  }
}

ChildOutcome RunInChild(const std::function<int()>& work, double timeout_s) {
  using Clock = std::chrono::steady_clock;
  ChildOutcome out;
  // The child holds the write end of a pipe; the read end sees end-of-file when the child has
  // ended (it is the only holder), so the wait is a poll with a time limit, not a busy loop.
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return out;
  std::fflush(nullptr);
  const Clock::time_point start = Clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return out;
  }
  if (pid == 0) {
    close(fds[0]);
    BecomeChild(work, fds[1]);
  }
  close(fds[1]);
  bool ended = false;
  for (;;) {
    const double left = timeout_s - std::chrono::duration<double>(Clock::now() - start).count();
    if (left <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left * 1000.0) + 1);
    if (r < 0 && errno == EINTR) continue;
    if (r > 0) {
      char c;
      if (read(fds[0], &c, 1) == 0) {  // end of file: the child is gone
        ended = true;
        break;
      }
      continue;
    }
    if (r == 0) continue;  // re-check the clock
    break;                 // poll failed: treat as a time-out below
  }
  close(fds[0]);
  int status = 0;
  if (!ended) {
    kill(pid, SIGKILL);
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    out.kind = ChildOutcome::Kind::kTimedOut;
  } else {
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFSIGNALED(status)) {
      out.kind = ChildOutcome::Kind::kSignaled;
      out.signal = WTERMSIG(status);
    } else {
      out.kind = ChildOutcome::Kind::kExited;
      out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace vibiso
