#include "vibiso/plant/simulate.h"

#include <string>

#include "vibiso/core/error.h"

namespace vibiso {

Eigen::MatrixXd SimulateDiscrete(const StateSpace& sys, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                 Eigen::VectorXd* state) {
  if (sys.continuous()) {
    throw UsageError("SimulateDiscrete: model is continuous (dt = 0); discretise it first");
  }
  const Eigen::Index n = sys.states();
  const Eigen::Index m = sys.inputs();
  const Eigen::Index q = sys.outputs();
  if (u.cols() != m) {
    throw UsageError("SimulateDiscrete: input has " + std::to_string(u.cols()) +
                     " columns, model has " + std::to_string(m) + " inputs");
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  if (state != nullptr && state->size() != 0) {
    if (state->size() != n) {
      throw UsageError("SimulateDiscrete: initial state has " + std::to_string(state->size()) +
                       " entries, model has " + std::to_string(n) + " states");
    }
    x = *state;
  }

  const Eigen::Index N = u.rows();
  Eigen::MatrixXd y(N, q);
  Eigen::VectorXd uk(m), yk(q), xn(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    uk = u.row(k).transpose();
    yk.noalias() = sys.C * x;
    yk.noalias() += sys.D * uk;
    y.row(k) = yk.transpose();
    xn.noalias() = sys.A * x;
    xn.noalias() += sys.B * uk;
    x.swap(xn);
  }
  if (state != nullptr) *state = x;
  return y;
}

}  // namespace vibiso
