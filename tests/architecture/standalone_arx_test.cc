// An algorithm library used from C++ on its own: this program links vibiso::ident (and what it
// needs below it) and nothing of files/, so no HDF5, toml++ or matio. CTest runs it, and a second
// entry (architecture_standalone_links_no_file_libraries) checks with ldd that none of the
// file-format libraries is among its shared libraries.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <random>

#include "vibiso/ident/arx.h"

int main() {
  // y(k) = 0.5 y(k-1) + 2 u(k-1): a first-order ARX the least-squares fit recovers exactly from
  // noise-free data.
  constexpr Eigen::Index kSamples = 400;
  constexpr double kTolerance = 1e-10;  // exact data: only rounding separates fit and truth
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd u(kSamples, 1), y(kSamples, 1);
  y(0, 0) = 0.0;
  u(0, 0) = n(rng);
  for (Eigen::Index k = 1; k < kSamples; ++k) {
    u(k, 0) = n(rng);
    y(k, 0) = 0.5 * y(k - 1, 0) + 2.0 * u(k - 1, 0);
  }
  vibiso::ArxOptions options;
  options.order = 1;
  const vibiso::ArxFit fit = vibiso::FitArx(y, u, 1e-3, options);
  const double a = fit.model.alpha[0](0, 0), b = fit.model.beta[0](0, 0);
  std::printf("alpha_1 = %.15g, beta_1 = %.15g\n", a, b);
  if (std::abs(a - 0.5) > kTolerance || std::abs(b - 2.0) > kTolerance) {
    std::printf("FAILED: expected alpha_1 = 0.5, beta_1 = 2\n");
    return 1;
  }
  std::printf("1 passed, 0 failed\n");
  return 0;
}
