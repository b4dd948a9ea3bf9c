#include "vibiso/files/atomic_output.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "vibiso/core/error.h"

namespace vibiso {
namespace fs = std::filesystem;

bool SameFile(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (stat(a.c_str(), &sa) != 0 || stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void CheckOutputPath(const std::string& target, const std::vector<std::string>& inputs) {
  if (target.empty()) throw OutputError("output path is empty");
  for (const auto& in : inputs) {
    if (in == target || SameFile(in, target)) {
      throw OutputError(target + ": output path is the same file as input " + in +
                        "; choose another -o so the input is not overwritten");
    }
  }
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw OutputError(target + ": output path is a directory");
  fs::path dir = fs::path(target).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    throw OutputError(target + ": output directory " + dir.string() + " does not exist");
  }
}

namespace {

// The leftovers "<target><tag><pid>[.<n>]" beside target whose process pid certainly no longer
// runs (kill(pid, 0) fails with ESRCH): this process's, a running one's and any other name are
// skipped. `with_counter`: the name ends in ".<n>" after the pid.
struct StaleEntry {
  fs::path path;
  long pid;
};
std::vector<StaleEntry> FindStale(const std::string& target, const std::string& tag,
                                  bool with_counter) {
  std::vector<StaleEntry> found;
  const fs::path t(target);
  const std::string prefix = t.filename().string() + tag;
  const fs::path dir = t.parent_path().empty() ? fs::path(".") : t.parent_path();
  auto digits = [](const std::string& x) {
    return !x.empty() && x.size() <= 9 && x.find_first_not_of("0123456789") == std::string::npos;
  };
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const std::size_t dot = rest.find('.');
    const std::string pid_text = with_counter ? rest.substr(0, dot) : rest;
    if (!digits(pid_text)) continue;
    if (with_counter && (dot == std::string::npos || !digits(rest.substr(dot + 1)))) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid <= 0 || pid == getpid()) continue;
    if (kill(pid, 0) == 0 || errno != ESRCH) continue;
    // Spelled as the target is (no "./" for a target in the current directory).
    found.push_back({t.parent_path().empty() ? fs::path(name) : t.parent_path() / name,
                     static_cast<long>(pid)});
  }
  std::sort(found.begin(), found.end(),
            [](const StaleEntry& a, const StaleEntry& b) { return a.path < b.path; });
  return found;
}

}  // namespace

std::vector<std::string> RemoveStaleTemporaries(const std::string& target) {
  std::vector<std::string> removed;
  for (const StaleEntry& e : FindStale(target, ".tmp.", true)) {
    std::error_code ec;
    fs::remove_all(e.path, ec);
    if (ec) continue;
    removed.push_back(e.path.string());
    std::fprintf(stderr,
                 "vibiso: note: removed %s, a temporary left by process %ld, which no "
                 "longer runs (an interrupted earlier run)\n",
                 e.path.c_str(), e.pid);
  }
  return removed;
}

std::vector<std::string> RecoverStaleEarlierOutputs(const std::string& target) {
  std::vector<std::string> acted;
  for (const StaleEntry& e : FindStale(target, ".old.", false)) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(target, ec))) {
      fs::rename(e.path, target, ec);
      if (ec) continue;
      std::fprintf(stderr,
                   "vibiso: note: restored %s from %s, where process %ld, which no longer runs, "
                   "had moved it aside while replacing it (an interrupted earlier run)\n",
                   target.c_str(), e.path.c_str(), e.pid);
    } else {
      fs::remove_all(e.path, ec);
      if (ec) continue;
      std::fprintf(stderr,
                   "vibiso: note: removed %s, an earlier copy of %s left by process %ld, which "
                   "no longer runs (an interrupted earlier run)\n",
                   e.path.c_str(), target.c_str(), e.pid);
    }
    acted.push_back(e.path.string());
  }
  return acted;
}

// ---------------------------------------------------------------------------------------------
// Interrupt cleanup. The handler may only call async-signal-safe functions (unlink, sigaction,
// raise) and read lock-free atomics, so the temporaries' paths are kept in a fixed table of
// fixed-size buffers: a slot is claimed (0 -> 1), filled, then published (2); the handler only
// reads published slots.

namespace {

constexpr int kInterruptSlots = 32;
constexpr std::size_t kInterruptPathBytes = 4096;
struct InterruptSlot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a temporary to unlink
  char path[kInterruptPathBytes];
};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slot states");
InterruptSlot g_interrupt_slots[kInterruptSlots];
constexpr int kInterruptSignals[] = {SIGINT, SIGTERM, SIGHUP};

int RegisterInterruptTemporary(const std::string& path) {
  if (path.size() >= kInterruptPathBytes) return -1;
  for (int i = 0; i < kInterruptSlots; ++i) {
    int expected = 0;
    if (!g_interrupt_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_interrupt_slots[i].path, path.c_str(), path.size() + 1);
    g_interrupt_slots[i].state.store(2);
    return i;
  }
  return -1;
}

void UnregisterInterruptTemporary(int slot) {
  if (slot >= 0) g_interrupt_slots[slot].state.store(0);
}

extern "C" void InterruptCleanupHandler(int sig) {
  const int saved_errno = errno;
  for (InterruptSlot& s : g_interrupt_slots) {
    if (s.state.load() == 2) unlink(s.path);
  }
  // SA_RESETHAND has restored the default action; the signal is blocked until the handler
  // returns, and then kills the process as if no handler had been installed.
  raise(sig);
  errno = saved_errno;
}

}  // namespace

void InstallInterruptCleanup() {
  for (int sig : kInterruptSignals) {
    struct sigaction old {};
    if (sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = InterruptCleanupHandler;
    sigemptyset(&sa.sa_mask);
    for (int other : kInterruptSignals) sigaddset(&sa.sa_mask, other);  // one cleanup at a time
    sa.sa_flags = SA_RESETHAND;
    sigaction(sig, &sa, nullptr);
  }
}

AtomicOutput::AtomicOutput(std::string target, const std::vector<std::string>& inputs)
    : target_(std::move(target)) {
  CheckOutputPath(target_, inputs);
  RemoveStaleTemporaries(target_);
  static std::atomic<int> counter{0};
  temp_ = target_ + ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter++);
  interrupt_slot_ = RegisterInterruptTemporary(temp_);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_.c_str());
  UnregisterInterruptTemporary(interrupt_slot_);
}

void AtomicOutput::Commit() {
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
    throw OutputError(target_ + ": cannot rename the finished temporary file into place: " +
                      std::strerror(errno));
  }
  committed_ = true;
  // After the rename: an interrupt in between only unlinks a name that no longer exists.
  UnregisterInterruptTemporary(interrupt_slot_);
  interrupt_slot_ = -1;
}

}  // namespace vibiso
