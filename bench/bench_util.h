// Shared by the benchmark programs: seeded standard-normal matrices.
#pragma once

#include <Eigen/Core>
#include <random>

namespace vibiso::bench {

inline Eigen::MatrixXd Randn(Eigen::Index r, Eigen::Index c, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j) {
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = normal(rng);
  }
  return m;
}

}  // namespace vibiso::bench
