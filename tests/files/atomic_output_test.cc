// AtomicOutput: the temporary lives beside the target, is removed unless committed, and an
// output that names one of the inputs (however spelled) is refused before anything is written.
#include "vibiso/files/atomic_output.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

namespace fs = std::filesystem;
using testing::ExpectErrorNaming;
using ::testing::HasSubstr;
using vibiso::testing::ScratchDir;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t CountFiles(const ScratchDir& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++n;
  return n;
}

// Writes an input file holding "input" at `path` and returns the path.
std::string WriteInput(const std::string& path) {
  std::ofstream(path) << "input";
  return path;
}

// Expects construction to throw OutputError mentioning `part`.
void ExpectRefused(const std::string& target, const std::vector<std::string>& inputs,
                   const std::string& part) {
  ExpectErrorNaming([&] { AtomicOutput out(target, inputs); }, ErrorKind::kOutput, part);
}

TEST(AtomicOutput, TemporaryIsBesideTheTarget) {
  ScratchDir dir;
  AtomicOutput out(dir.File("out.h5"));
  EXPECT_EQ(fs::path(out.temp_path()).parent_path(), dir.path());
  EXPECT_NE(out.temp_path(), out.target());
  EXPECT_EQ(out.temp_path().rfind(dir.File("out.h5") + ".tmp.", 0), 0u);
}

TEST(AtomicOutput, CommitRenamesTheTemporaryOntoTheTarget) {
  ScratchDir dir;
  const std::string target = dir.File("out.txt");
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "complete";
    EXPECT_FALSE(fs::exists(target));
    out.Commit();
  }
  EXPECT_EQ(Slurp(target), "complete");
  EXPECT_EQ(CountFiles(dir), 1u);
}

TEST(AtomicOutput, DestroyedWithoutCommitRemovesTheTemporary) {
  ScratchDir dir;
  {
    AtomicOutput out(dir.File("out.txt"));
    std::ofstream(out.temp_path()) << "partial";
    EXPECT_EQ(CountFiles(dir), 1u);
  }
  EXPECT_EQ(CountFiles(dir), 0u);
}

TEST(AtomicOutput, ExistingTargetIsKeptUntilCommitAndReplacedByIt) {
  ScratchDir dir;
  const std::string target = dir.File("out.txt");
  std::ofstream(target) << "old";
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "new";
    EXPECT_EQ(Slurp(target), "old");
  }
  EXPECT_EQ(Slurp(target), "old") << "an uncommitted output must not touch the target";
  {
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "new";
    out.Commit();
  }
  EXPECT_EQ(Slurp(target), "new");
}

TEST(AtomicOutput, TwoOutputsForTheSameTargetGetDifferentTemporaries) {
  ScratchDir dir;
  AtomicOutput a(dir.File("out.h5"));
  AtomicOutput b(dir.File("out.h5"));
  EXPECT_NE(a.temp_path(), b.temp_path());
}

TEST(AtomicOutput, RemovesTemporariesLeftByProcessesThatNoLongerRun) {
  ScratchDir dir;
  const std::string target = dir.File("run.h5");
  // A process that certainly no longer runs: a child that has exited and been reaped.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);
  const std::string stale = target + ".tmp." + std::to_string(child) + ".3";
  const std::string mine = target + ".tmp." + std::to_string(getpid()) + ".99";
  const std::string running = target + ".tmp.1.0";  // init always runs
  const std::string other = target + ".tmp.notes";
  const std::string other_target = dir.File("other.h5") + ".tmp." + std::to_string(child) + ".0";
  for (const auto& f : {stale, mine, running, other, other_target}) std::ofstream(f) << "x";
  { AtomicOutput out(target); }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(mine));
  EXPECT_TRUE(fs::exists(running));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(other_target));  // another target's: its own next run cleans it
}

// The pid of a process that certainly no longer runs: a child that has exited and been reaped.
pid_t DeadPid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  EXPECT_GT(child, 0);
  EXPECT_EQ(waitpid(child, nullptr, 0), child);
  return child;
}

TEST(AtomicOutput, RemovesTemporaryFoldersLeftByProcessesThatNoLongerRun) {
  ScratchDir dir;
  const std::string target = dir.File("rep");
  const std::string stale = target + ".tmp." + std::to_string(DeadPid()) + ".0";
  fs::create_directories(stale + "/figures");
  std::ofstream(stale + "/figures/a.svg") << "x";
  const std::string running = target + ".tmp.1.0";
  fs::create_directory(running);
  const auto removed = RemoveStaleTemporaries(target);
  EXPECT_EQ(removed, std::vector<std::string>{stale});
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(running));
}

TEST(AtomicOutput, RestoresAnEarlierOutputMovedAsideWhenTheTargetIsMissing) {
  ScratchDir dir;
  const std::string target = dir.File("rep");
  const std::string old = target + ".old." + std::to_string(DeadPid());
  fs::create_directory(old);
  std::ofstream(old + "/index.html") << "earlier report";
  EXPECT_EQ(RecoverStaleEarlierOutputs(target), std::vector<std::string>{old});
  EXPECT_FALSE(fs::exists(old));
  EXPECT_EQ(Slurp(target + "/index.html"), "earlier report");
}

TEST(AtomicOutput, RemovesAnEarlierOutputMovedAsideWhenTheTargetExists) {
  ScratchDir dir;
  const std::string target = dir.File("rep");
  fs::create_directory(target);
  std::ofstream(target + "/index.html") << "new report";
  const std::string old = target + ".old." + std::to_string(DeadPid());
  const std::string running = target + ".old.1";  // init's: kept
  const std::string other = target + ".old.notes";
  for (const auto& d : {old, running, other}) fs::create_directory(d);
  std::ofstream(old + "/index.html") << "earlier report";
  EXPECT_EQ(RecoverStaleEarlierOutputs(target), std::vector<std::string>{old});
  EXPECT_FALSE(fs::exists(old));
  EXPECT_TRUE(fs::exists(running));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_EQ(Slurp(target + "/index.html"), "new report");
}

// A child with the interrupt cleanup installed makes an AtomicOutput, writes its temporary and
// is sent `sig`: it must die of that signal and leave neither the temporary nor the target.
void ExpectInterruptLeavesNoTemporary(int sig) {
  ScratchDir dir;
  const std::string target = dir.File("out.h5");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstallInterruptCleanup();
    AtomicOutput out(target);
    std::ofstream(out.temp_path()) << "partial";
    AtomicOutput committed(dir.File("done.h5"));
    std::ofstream(committed.temp_path()) << "complete";
    committed.Commit();
    const char c = 'r';
    if (write(ready[1], &c, 1) != 1) _exit(3);
    for (;;) pause();
  }
  close(ready[1]);
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  close(ready[0]);
  ASSERT_EQ(kill(child, sig), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
  EXPECT_EQ(WTERMSIG(status), sig);
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(Slurp(dir.File("done.h5")), "complete");  // a committed output is not touched
  EXPECT_EQ(CountFiles(dir), 1u) << "a temporary was left behind";
}

TEST(AtomicOutput, InterruptUnlinksTheTemporaryAndDiesOfTheSignal) {
  ExpectInterruptLeavesNoTemporary(SIGINT);
  ExpectInterruptLeavesNoTemporary(SIGTERM);
  ExpectInterruptLeavesNoTemporary(SIGHUP);
}

TEST(AtomicOutput, RefusesOutputEqualToAnInput) {
  ScratchDir dir;
  const std::string in = WriteInput(dir.File("log.h5"));
  ExpectRefused(in, {dir.File("other.h5"), in}, "same file as input");
  EXPECT_EQ(Slurp(in), "input");
}

TEST(AtomicOutput, RefusesOutputThatIsAnInputThroughASymlink) {
  ScratchDir dir;
  const std::string in = WriteInput(dir.File("log.h5"));
  fs::create_symlink(in, dir.File("alias.h5"));
  ExpectRefused(dir.File("alias.h5"), {in}, "same file as input");
  ExpectRefused(in, {dir.File("alias.h5")}, "same file as input");
  EXPECT_EQ(Slurp(in), "input");
}

TEST(AtomicOutput, RefusesOutputThatIsAnInputSpelledDifferently) {
  ScratchDir dir;
  fs::create_directory(dir.path() / "sub");
  const std::string in = WriteInput(dir.File("sub/log.h5"));
  ExpectRefused(dir.File("sub/../sub/./log.h5"), {in}, "same file as input");
}

TEST(AtomicOutput, RefusesOutputThatIsAnInputThroughAHardLink) {
  ScratchDir dir;
  const std::string in = WriteInput(dir.File("log.h5"));
  fs::create_hard_link(in, dir.File("hard.h5"));
  ExpectRefused(dir.File("hard.h5"), {in}, "same file as input");
}

TEST(AtomicOutput, AcceptsAnInputThatDoesNotExistYet) {
  ScratchDir dir;
  EXPECT_NO_THROW(AtomicOutput(dir.File("out.h5"), {dir.File("missing.csv")}));
}

TEST(AtomicOutput, RefusesADirectoryTarget) {
  ScratchDir dir;
  ExpectRefused(dir.path().string(), {}, "is a directory");
}

TEST(AtomicOutput, RefusesATargetInAMissingDirectory) {
  ScratchDir dir;
  ExpectRefused(dir.File("no/such/dir/out.h5"), {}, "does not exist");
}

TEST(AtomicOutput, RefusesAnEmptyTarget) { ExpectRefused("", {}, "empty"); }

TEST(AtomicOutput, CommitFailureIsAnOutputError) {
  ScratchDir dir;
  AtomicOutput out(dir.File("out.txt"));
  // No temporary was written, so the rename has nothing to move.
  try {
    out.Commit();
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_THAT(e.what(), HasSubstr(dir.File("out.txt")));
  }
}

}  // namespace
}  // namespace vibiso
