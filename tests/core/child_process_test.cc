// RunInChild: the work runs in another process, and however it ends (returns, crashes, hangs),
// this process goes on and is told how.
#include "vibiso/core/child_process.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>

namespace vibiso {
namespace {

// Time limits long enough for a loaded sanitizer build to fork and run a few lines.
constexpr double kGenerousLimitS = 30.0;
// Short enough to keep the hang test quick; the work sleeps far past it.
constexpr double kHangLimitS = 0.3;

TEST(RunInChild, ReportsTheWorksReturnValueAsItsExitCode) {
  const ChildOutcome r = RunInChild([] { return 7; }, kGenerousLimitS);
  ASSERT_EQ(r.kind, ChildOutcome::Kind::kExited);
  EXPECT_EQ(r.exit_code, 7);
}

TEST(RunInChild, RunsInAnotherProcessSoItsChangesStayThere) {
  static int touched = 0;
  const pid_t parent = getpid();
  const ChildOutcome r = RunInChild(
      [parent] {
        touched = 1;
        return getpid() != parent ? 0 : 1;
      },
      kGenerousLimitS);
  ASSERT_EQ(r.kind, ChildOutcome::Kind::kExited);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(touched, 0);
}

TEST(RunInChild, ACrashInTheChildIsReportedNotSuffered) {
  const ChildOutcome r = RunInChild(
      [] {
        std::raise(SIGSEGV);
        return 0;
      },
      kGenerousLimitS);
  ASSERT_EQ(r.kind, ChildOutcome::Kind::kSignaled);
  EXPECT_EQ(r.signal, SIGSEGV);
  EXPECT_STREQ(SignalName(r.signal), "SIGSEGV");
}

TEST(RunInChild, AnAbortIsReportedAsSuch) {
  const ChildOutcome r = RunInChild(
      [] {
        std::abort();
        return 0;
      },
      kGenerousLimitS);
  ASSERT_EQ(r.kind, ChildOutcome::Kind::kSignaled);
  EXPECT_EQ(r.signal, SIGABRT);
}

TEST(RunInChild, AHangIsCutOffAtTheTimeLimit) {
  const ChildOutcome r = RunInChild(
      [] {
        for (;;) pause();
        return 0;
      },
      kHangLimitS);
  ASSERT_EQ(r.kind, ChildOutcome::Kind::kTimedOut);
  EXPECT_GE(r.seconds, kHangLimitS);
  EXPECT_LT(r.seconds, kGenerousLimitS);
}

TEST(RunInChild, AnExceptionEscapingTheWorkEndsTheChildWithExitOne) {
  const ChildOutcome r = RunInChild([]() -> int { throw 42; }, kGenerousLimitS);
  ASSERT_EQ(r.kind, ChildOutcome::Kind::kExited);
  EXPECT_EQ(r.exit_code, 1);
}

}  // namespace
}  // namespace vibiso
