// Random stable MIMO ARX models and their noise-free data, for the ident tests.
#pragma once

#include <Eigen/Eigenvalues>
#include <random>

#include "test_util.h"
#include "vibiso/ident/arx.h"

namespace vibiso::testing {

// Spectral radius of the ARX recursion, from its block companion matrix built here independently
// of vibiso::ArxCanonical.
inline double ArxSpectralRadius(const ArxModel& model) {
  const int p = model.order();
  const Eigen::Index q = model.outputs();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(p * q, p * q);
  for (int i = 0; i < p; ++i) a.block(0, i * q, q, q) = model.alpha[i];
  a.bottomLeftCorner((p - 1) * q, (p - 1) * q).setIdentity();
  return a.eigenvalues().cwiseAbs().maxCoeff();
}

// Random ARX with spectral radius `radius` (alpha_i -> c^i alpha_i scales every pole by c).
inline ArxModel RandomStableArx(int p, Eigen::Index q, Eigen::Index m, double radius,
                                std::mt19937_64& rng) {
  ArxModel model;
  model.dt = 1e-3;
  for (int i = 0; i < p; ++i) {
    model.alpha.push_back(0.5 * RandomNormal(q, q, rng));
    model.beta.push_back(RandomNormal(q, m, rng));
  }
  const double c = radius / ArxSpectralRadius(model);
  double ci = 1.0;
  for (int i = 0; i < p; ++i) {
    ci *= c;
    model.alpha[i] *= ci;
  }
  return model;
}

}  // namespace vibiso::testing
