#include "vibiso/control/adaptive/basis_delays.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <utility>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"

namespace vibiso {

namespace {

// Indexed by BasisDelayGuideline.
constexpr const char* kBasisDelayGuidelineNames[] = {"none", "empty", "eq. 20a (delay >= 1)",
                                                     "eq. 20b (distinct delays)",
                                                     "eq. 20c (distinct differences)"};

}  // namespace

std::string ToString(BasisDelayGuideline guideline) {
  return NameAt(kBasisDelayGuidelineNames, guideline, "unknown");
}

BasisDelayCheck CheckBasisDelays(const std::vector<int>& delays) {
  BasisDelayCheck check;
  const int n = static_cast<int>(delays.size());
  auto name = [&](int i) {
    return "Delta_" + std::to_string(i + 1) + " = " + std::to_string(delays[i]);
  };
  if (n == 0) {
    check.failed = BasisDelayGuideline::kEmpty;
    check.message = "no basis delays given (expected N >= 1)";
    return check;
  }
  for (int i = 0; i < n; ++i) {
    if (delays[i] < 1) {
      check.failed = BasisDelayGuideline::kCausal;
      check.first = i;
      check.message =
          ToString(check.failed) + " fails: " + name(i) + " < 1 (eta(k) is not known at sample k)";
      return check;
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (delays[i] == delays[j]) {
        check.failed = BasisDelayGuideline::kDistinct;
        check.first = i;
        check.second = j;
        check.message = ToString(check.failed) + " fails: " + name(i) + " equals " + name(j);
        return check;
      }
    }
  }
  std::map<int, std::pair<int, int>> seen;  // difference -> the first pair that had it
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const int d = std::abs(delays[i] - delays[j]);
      auto [it, inserted] = seen.emplace(d, std::make_pair(i, j));
      if (!inserted) {
        check.failed = BasisDelayGuideline::kDistinctDifferences;
        check.first = it->second.first;
        check.second = it->second.second;
        check.third = i;
        check.fourth = j;
        check.message = ToString(check.failed) + " fails: |" + name(check.first) + " - " +
                        name(check.second) + "| = |" + name(i) + " - " + name(j) +
                        "| = " + std::to_string(d);
        return check;
      }
    }
  }
  return check;
}

int DefaultBasisCount(int disturbance_frequencies) {
  if (disturbance_frequencies < 0) {
    throw UsageError("basis count: expected f >= 0 disturbance frequencies, got " +
                     std::to_string(disturbance_frequencies));
  }
  return 2 * disturbance_frequencies + 1;
}

std::vector<int> GreedyGolombRuler(int count) {
  if (count < 1)
    throw UsageError("basis delays: expected count >= 1, got " + std::to_string(count));
  std::vector<int> marks{0};
  std::set<int> differences;
  for (int candidate = 1; static_cast<int>(marks.size()) < count; ++candidate) {
    bool fresh = true;
    for (int mark : marks) {
      if (differences.count(candidate - mark) != 0) {
        fresh = false;
        break;
      }
    }
    // The new differences must also be distinct among themselves; with increasing marks they
    // are (candidate - mark differs for every mark).
    if (!fresh) continue;
    for (int mark : marks) differences.insert(candidate - mark);
    marks.push_back(candidate);
  }
  return marks;
}

std::vector<int> GenerateBasisDelays(int count, const BasisDelayOptions& options) {
  if (count < 1) throw UsageError("basis.count: expected N >= 1, got " + std::to_string(count));
  if (options.offset < 1) {
    throw UsageError("basis.offset: expected the shortest delay >= 1 sample (eq. 20a), got " +
                     std::to_string(options.offset));
  }
  if (!(options.band_hz >= 0.0) || !std::isfinite(options.band_hz)) {
    throw UsageError("basis.band_hz: expected >= 0 Hz (0 = unit spacing)");
  }
  int scale = 1;
  if (options.band_hz > 0.0) {
    if (!(options.fs_hz > 0.0) || options.band_hz >= options.fs_hz / 2.0) {
      throw UsageError("basis.band_hz: expected 0 < band_hz < fs / 2 with fs > 0, got band " +
                       std::to_string(options.band_hz) + " Hz at fs " +
                       std::to_string(options.fs_hz) + " Hz");
    }
    scale = std::max(1, static_cast<int>(std::lround(options.fs_hz / (4.0 * options.band_hz))));
  }
  std::vector<int> delays = GreedyGolombRuler(count);
  for (int& d : delays) d = options.offset + scale * d;
  return delays;
}

}  // namespace vibiso
