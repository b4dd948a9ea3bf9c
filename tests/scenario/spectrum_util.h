// Test-only spectral helpers for the scenario tests: a radix-2 FFT, a single-bin DFT and an
// upward zero-crossing frequency estimate. Independent of the code under test.
#pragma once

#include <Eigen/Core>
#include <cassert>
#include <cmath>
#include <complex>
#include <vector>

namespace vibiso::testing {

// X_k = sum_n x_n e^{-j 2 pi k n / N}, N a power of two (iterative Cooley-Tukey).
inline std::vector<std::complex<double>> Fft(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const size_t n = static_cast<size_t>(x.size());
  assert(n > 0 && (n & (n - 1)) == 0);
  std::vector<std::complex<double>> a(n);
  for (size_t i = 0; i < n; ++i) a[i] = x(static_cast<Eigen::Index>(i));
  for (size_t i = 1, j = 0; i < n; ++i) {
    size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (size_t len = 2; len <= n; len <<= 1) {
    const double ang = -2.0 * M_PI / static_cast<double>(len);
    for (size_t i = 0; i < n; i += len) {
      for (size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> w = std::polar(1.0, ang * static_cast<double>(k));
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
  return a;
}

// One DFT bin of x (any length).
inline std::complex<double> DftBin(const Eigen::Ref<const Eigen::VectorXd>& x, double bin) {
  std::complex<double> s = 0;
  const double n = static_cast<double>(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    s += x(i) * std::polar(1.0, -2.0 * M_PI * bin * static_cast<double>(i) / n);
  }
  return s;
}

struct ZeroCrossingEstimate {
  double t_s;   // midpoint between two successive upward zero crossings
  double f_hz;  // 1 / their spacing
};

// Upward zero crossings located by linear interpolation; one estimate per pair of crossings.
inline std::vector<ZeroCrossingEstimate> UpwardCrossingFrequencies(
    const Eigen::Ref<const Eigen::VectorXd>& x, double fs) {
  std::vector<double> times;
  for (Eigen::Index k = 0; k + 1 < x.size(); ++k) {
    if (x(k) < 0.0 && x(k + 1) >= 0.0) {
      times.push_back((static_cast<double>(k) + x(k) / (x(k) - x(k + 1))) / fs);
    }
  }
  std::vector<ZeroCrossingEstimate> out;
  for (size_t i = 1; i < times.size(); ++i) {
    out.push_back({0.5 * (times[i] + times[i - 1]), 1.0 / (times[i] - times[i - 1])});
  }
  return out;
}

}  // namespace vibiso::testing
