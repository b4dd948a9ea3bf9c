// Random stable MIMO ARX models and their noise-free data, for the ident tests.
#pragma once

#include <Eigen/Eigenvalues>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"
#include "vibiso/core/state_space.h"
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

// A whitespace-separated DaISy file of `columns` columns, no header, from data/ (VIBISO_DATA_DIR),
// as rows x columns; `centred` removes each column's mean. Fails the test on a ragged file.
inline Eigen::MatrixXd ReadDatColumns(const std::string& file, int columns, bool centred) {
  std::ifstream in(std::string(VIBISO_DATA_DIR) + "/" + file);
  std::vector<double> v;
  double x;
  while (in >> x) v.push_back(x);
  EXPECT_EQ(v.size() % columns, 0u) << file;
  const Eigen::Index rows = static_cast<Eigen::Index>(v.size()) / columns;
  Eigen::MatrixXd data =
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          v.data(), rows, columns);
  if (centred) data.rowwise() -= data.colwise().mean();
  return data;
}

// A state-space model in the text format of tests/ident/reference/ (okid_octave.m's and the
// quoted SLICOT result's): '#' comment lines, "n m q", then A, B, C, D row-major, one per line,
// and with x0 != nullptr the initial state on the next line. dt = 1 (DaISy records are in
// samples). Fails the test on a short file.
inline StateSpace ReadStateSpaceText(const std::string& path, Eigen::VectorXd* x0 = nullptr) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::string line;
  while (in.peek() == '#') std::getline(in, line);
  int n = 0, m = 0, q = 0;
  in >> n >> m >> q;
  auto read = [&](Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd x(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) in >> x(i, j);
    }
    return x;
  };
  StateSpace sys;
  sys.A = read(n, n);
  sys.B = read(n, m);
  sys.C = read(q, n);
  sys.D = read(q, m);
  if (x0 != nullptr) *x0 = read(n, 1);
  sys.dt = 1.0;
  EXPECT_TRUE(in.good()) << path;
  return sys;
}

}  // namespace vibiso::testing
