// What the library's argument checks share: a matrix's shape as messages name it and the first
// entry of a matrix that is not finite. Each caller still words its own message (users and tests
// match on them); these only supply the parts every such message is built from.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <optional>
#include <string>

namespace vibiso {

// "3 x 4": rows x columns, as most messages name a shape.
std::string ShapeText(Eigen::Index rows, Eigen::Index cols);
// "3x4": the compact form the state-space, LQ preview and batch messages use.
std::string CompactShapeText(Eigen::Index rows, Eigen::Index cols);

template <typename Derived>
std::string ShapeText(const Eigen::EigenBase<Derived>& m) {
  return ShapeText(m.rows(), m.cols());
}

template <typename Derived>
std::string CompactShapeText(const Eigen::EigenBase<Derived>& m) {
  return CompactShapeText(m.rows(), m.cols());
}

// Where an entry stands in a matrix (0-based).
struct MatrixEntry {
  Eigen::Index row = 0;
  Eigen::Index col = 0;
};

inline bool IsFiniteEntry(double v) { return std::isfinite(v); }
inline bool IsFiniteEntry(const std::complex<double>& v) {
  return std::isfinite(v.real()) && std::isfinite(v.imag());
}

// The first entry of x that is NaN or infinite, column by column (all of column 0 from its first
// row, then column 1, ...), or nullopt when every entry is finite.
template <typename Derived>
std::optional<MatrixEntry> FirstNonFinite(const Eigen::DenseBase<Derived>& x) {
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (Eigen::Index r = 0; r < x.rows(); ++r) {
      if (!IsFiniteEntry(x(r, c))) return MatrixEntry{r, c};
    }
  }
  return std::nullopt;
}

}  // namespace vibiso
