// Helpers shared by the dsp tests: a known MIMO FIR plant and its exact response (Gaussian data
// and error catching are in test_util.h).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <vector>

#include "test_util.h"

namespace vibiso::testing {

// A 2-output, 2-input FIR plant of 4 taps with distinct, non-trivial responses per pair.
inline std::vector<Eigen::MatrixXd> ExamplePlantTaps() {
  std::vector<Eigen::MatrixXd> g(4, Eigen::MatrixXd(2, 2));
  g[0] << 0.0, 0.3, 0.1, 0.0;
  g[1] << 1.0, -0.4, 0.5, 0.8;
  g[2] << -0.6, 0.2, 0.25, -0.3;
  g[3] << 0.2, 0.05, -0.1, 0.15;
  return g;
}

// y(k) = sum_j g_j u(k - j) from rest, by the definition (no library code).
inline Eigen::MatrixXd Convolve(const std::vector<Eigen::MatrixXd>& g, const Eigen::MatrixXd& u) {
  const Eigen::Index q = g[0].rows(), N = u.rows();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(N, q);
  for (Eigen::Index k = 0; k < N; ++k) {
    for (std::size_t j = 0; j < g.size() && static_cast<Eigen::Index>(j) <= k; ++j) {
      y.row(k) += (g[j] * u.row(k - static_cast<Eigen::Index>(j)).transpose()).transpose();
    }
  }
  return y;
}

// sum_j g_j e^{-i 2 pi f j / fs}.
inline Eigen::MatrixXcd FirResponse(const std::vector<Eigen::MatrixXd>& g, double f, double fs) {
  Eigen::MatrixXcd h = Eigen::MatrixXcd::Zero(g[0].rows(), g[0].cols());
  for (std::size_t j = 0; j < g.size(); ++j) {
    h += std::polar(1.0, -2.0 * M_PI * f * static_cast<double>(j) / fs) *
         g[j].cast<std::complex<double>>();
  }
  return h;
}

}  // namespace vibiso::testing
