// Data windows for spectral estimation.
//
// A window w of length L (n = 0 .. L-1) in its periodic (DFT-even) form, the one Welch averaging
// wants so that 50 % overlapped Hann segments sum to a constant:
//   rectangular  w(n) = 1
//   hann         w(n) = 0.5 - 0.5 cos(2 pi n / L)
//   hamming      w(n) = 0.54 - 0.46 cos(2 pi n / L)
//   blackman-harris (4 term) w(n) = 0.35875 - 0.48829 c1 + 0.14128 c2 - 0.01168 c3,
//                            c_j = cos(2 pi j n / L)
#pragma once

#include <Eigen/Core>
#include <string>

#include "vibiso/core/fields.h"

namespace vibiso {

enum class WindowKind { kRectangular, kHann, kHamming, kBlackmanHarris };

// "rectangular", "hann", "hamming", "blackman-harris".
std::string ToString(WindowKind kind);
template <>
struct EnumCount<WindowKind> : std::integral_constant<int, 4> {};
// Inverse of ToString; throws UsageError naming `option` and the accepted names otherwise.
WindowKind WindowKindFromString(const std::string& name, const std::string& option);

// The periodic window of length L >= 1 (throws UsageError for L < 1); L = 1 gives [1], as
// scipy.signal.get_window does. Same values as get_window('boxcar' | 'hann' | 'hamming' |
// 'blackmanharris', L) (fftbins=True).
Eigen::VectorXd MakeWindow(WindowKind kind, Eigen::Index length);

}  // namespace vibiso
