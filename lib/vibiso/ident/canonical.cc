#include "vibiso/ident/canonical.h"

#include <string>

#include "vibiso/core/error.h"

namespace vibiso {

StateSpace ArxCanonical(const ArxModel& model) {
  const int p = model.order();
  const Eigen::Index q = model.outputs(), m = model.inputs();
  if (p < 1 || static_cast<int>(model.beta.size()) != p || q < 1) {
    throw InputError("ArxCanonical: ARX model needs p >= 1 alpha and beta matrices, got " +
                     std::to_string(model.alpha.size()) + " and " +
                     std::to_string(model.beta.size()));
  }
  for (int i = 0; i < p; ++i) {
    if (model.alpha[i].rows() != q || model.alpha[i].cols() != q || model.beta[i].rows() != q ||
        model.beta[i].cols() != m) {
      throw InputError("ArxCanonical: alpha_" + std::to_string(i + 1) + " / beta_" +
                       std::to_string(i + 1) + " do not have the shapes " + std::to_string(q) +
                       "x" + std::to_string(q) + " / " + std::to_string(q) + "x" +
                       std::to_string(m));
    }
  }
  StateSpace ss;
  const Eigen::Index n = p * q;
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.B.resize(n, m);
  for (int i = 0; i < p; ++i) {
    ss.A.block(i * q, 0, q, q) = model.alpha[i];
    // Output-only (m = 0): B has no data, and a block of it at row i q > 0 would offset a null
    // pointer (undefined behaviour).
    if (m > 0) ss.B.middleRows(i * q, q) = model.beta[i];
  }
  ss.A.topRightCorner(n - q, n - q).setIdentity();
  ss.C = Eigen::MatrixXd::Zero(q, n);
  ss.C.leftCols(q).setIdentity();
  ss.D = Eigen::MatrixXd::Zero(q, m);
  ss.dt = model.dt > 0.0 ? model.dt : 1.0;
  return ss;
}

}  // namespace vibiso
