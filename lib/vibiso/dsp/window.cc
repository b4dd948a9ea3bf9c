#include "vibiso/dsp/window.h"

#include <cmath>
#include <iterator>

#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// Indexed by WindowKind.
constexpr const char* kWindowKindNames[] = {"rectangular", "hann", "hamming", "blackman-harris"};
static_assert(std::size(kWindowKindNames) == EnumCount<WindowKind>::value);

std::string AcceptedNames() {
  std::string names;
  for (const char* k : kWindowKindNames) {
    if (!names.empty()) names += ", ";
    names += k;
  }
  return names;
}

}  // namespace

std::string ToString(WindowKind kind) { return NameAt(kWindowKindNames, kind, "unknown"); }

WindowKind WindowKindFromString(const std::string& name, const std::string& option) {
  if (const auto kind = ValueNamed<WindowKind>(kWindowKindNames, name)) return *kind;
  throw UsageError(option + ": unknown window '" + name + "'; expected one of " + AcceptedNames());
}

Eigen::VectorXd MakeWindow(WindowKind kind, Eigen::Index length) {
  if (length < 1) {
    throw UsageError("window length must be >= 1 sample, got " + std::to_string(length));
  }
  // A single sample carries no shape; scipy.signal.get_window returns [1] too.
  if (length == 1) return Eigen::VectorXd::Ones(1);
  Eigen::VectorXd w(length);
  const double step = 2.0 * M_PI / static_cast<double>(length);
  for (Eigen::Index n = 0; n < length; ++n) {
    const double t = step * static_cast<double>(n);
    switch (kind) {
      case WindowKind::kRectangular:
        w(n) = 1.0;
        break;
      case WindowKind::kHann:
        w(n) = 0.5 - 0.5 * std::cos(t);
        break;
      case WindowKind::kHamming:
        w(n) = 0.54 - 0.46 * std::cos(t);
        break;
      case WindowKind::kBlackmanHarris:
        w(n) = 0.35875 - 0.48829 * std::cos(t) + 0.14128 * std::cos(2.0 * t) -
               0.01168 * std::cos(3.0 * t);
        break;
    }
  }
  return w;
}

}  // namespace vibiso
