#include "vibiso/control/adaptive/disturbance_effect_filter.h"

#include <cassert>
#include <cmath>

#include "vibiso/core/error.h"

namespace vibiso {

namespace {

void CheckModel(const ArxModel& model, const std::string& who) {
  if (model.order() < 1 || model.outputs() < 1) {
    throw UsageError(
        who + ": the disturbance-free ARX model is empty (expected order >= 1 and >= 1 output)");
  }
  for (int i = 0; i < model.order(); ++i) {
    if (model.alpha[i].rows() != model.outputs() || model.alpha[i].cols() != model.outputs() ||
        static_cast<int>(model.beta.size()) != model.order() ||
        model.beta[i].rows() != model.outputs() || model.beta[i].cols() != model.inputs()) {
      throw InputError(who + ": ARX coefficient " + std::to_string(i + 1) +
                       " has the wrong shape (expected alpha q x q, beta q x m)");
    }
    if (!model.alpha[i].allFinite() || !model.beta[i].allFinite()) {
      throw InputError(who + ": ARX coefficient " + std::to_string(i + 1) + " is not finite");
    }
  }
}

}  // namespace

void CheckControllerModel(const ArxModel& model, double fs, const std::string& prefix) {
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    throw UsageError(prefix + ": sample rate: expected fs > 0 Hz, got " + std::to_string(fs));
  }
  if (model.order() < 1 || model.outputs() < 1) {
    throw UsageError(prefix + ": model: the disturbance-free ARX is empty (expected order >= 1)");
  }
  if (model.inputs() < 1) {
    throw UsageError(
        prefix +
        ": model: the disturbance-free ARX has no inputs (feedforward needs m >= 1 actuators)");
  }
  if (model.dt > 0.0 && std::abs(model.dt * fs - 1.0) > 1e-6) {
    throw UsageError(prefix + ": model: sampled at " + std::to_string(1.0 / model.dt) +
                     " Hz, but the loop runs at " + std::to_string(fs) + " Hz");
  }
}

DisturbanceEffectFilter::DisturbanceEffectFilter(const ArxModel& model) {
  CheckModel(model, "disturbance effect filter");
  order_ = model.order();
  q_ = model.outputs();
  m_ = model.inputs();
  alpha_.resize(q_, order_ * q_);
  beta_.resize(q_, order_ * m_);
  for (Eigen::Index i = 0; i < order_; ++i) {
    alpha_.middleCols(i * q_, q_) = model.alpha[i];
    if (m_ > 0) beta_.middleCols(i * m_, m_) = model.beta[i];
  }
  y_hist_ = Eigen::VectorXd::Zero(2 * order_ * q_);
  u_hist_ = Eigen::VectorXd::Zero(2 * order_ * m_);
}

void DisturbanceEffectFilter::Reset() {
  y_hist_.setZero();
  u_hist_.setZero();
  head_ = 0;
  steps_ = 0;
}

void DisturbanceEffectFilter::Step(const Eigen::Ref<const Eigen::VectorXd>& y,
                                   const Eigen::Ref<const Eigen::VectorXd>& u,
                                   Eigen::Ref<Eigen::VectorXd> eta) {
  assert(y.size() == q_ && u.size() == m_ && eta.size() == q_);
  eta = y;
  eta.noalias() -= alpha_ * y_hist_.segment(head_ * q_, order_ * q_);
  if (m_ > 0) eta.noalias() -= beta_ * u_hist_.segment(head_ * m_, order_ * m_);
  // Push: the new sample goes to slot head - 1 and its twin p slots later.
  head_ = (head_ + order_ - 1) % order_;
  y_hist_.segment(head_ * q_, q_) = y;
  y_hist_.segment((head_ + order_) * q_, q_) = y;
  if (m_ > 0) {
    u_hist_.segment(head_ * m_, m_) = u;
    u_hist_.segment((head_ + order_) * m_, m_) = u;
  }
  ++steps_;
}

ClearBoxRegression::ClearBoxRegression(const ArxModel& model, Eigen::Index basis_size,
                                       const RlsOptions& rls, const std::string& prefix)
    : filter_(model),
      rls_(model.inputs() * std::max<Eigen::Index>(basis_size, 1), model.outputs(), rls,
           prefix + "rls.") {
  p_ = model.order();
  q_ = model.outputs();
  m_ = model.inputs();
  nb_ = basis_size;
  if (m_ < 1) {
    throw UsageError(
        prefix +
        "model: the disturbance-free ARX has no inputs (feedforward needs m >= 1 actuators)");
  }
  if (nb_ < 1) throw UsageError(prefix + "basis: expected >= 1 basis functions");
  beta2_.resize(q_ * m_, p_);
  for (Eigen::Index j = 0; j < p_; ++j) {
    beta2_.col(j) = Eigen::Map<const Eigen::VectorXd>(model.beta[j].data(), q_ * m_);
  }
  b_hist_ = Eigen::MatrixXd::Zero(nb_, 2 * p_);
  H_ = Eigen::MatrixXd::Zero(q_, m_ * nb_);
  eta_ = Eigen::VectorXd::Zero(q_);
  z_ = Eigen::VectorXd::Zero(q_);
}

Eigen::Map<const Eigen::MatrixXd> ClearBoxRegression::psi() const {
  return Eigen::Map<const Eigen::MatrixXd>(rls_.theta().data(), m_, nb_);
}

void ClearBoxRegression::Command(const Eigen::Ref<const Eigen::VectorXd>& basis,
                                 Eigen::Ref<Eigen::VectorXd> u) const {
  assert(basis.size() == nb_ && u.size() == m_);
  u.noalias() = psi() * basis;
}

void ClearBoxRegression::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                                 const Eigen::Ref<const Eigen::VectorXd>& u_applied,
                                 const Eigen::Ref<const Eigen::VectorXd>& basis, bool adapt) {
  assert(basis.size() == nb_);
  filter_.Step(y, u_applied, eta_);
  if (adapt && filter_.steps() > p_ && basis_steps_ >= p_) {
    // H(k)(r, l m + c) = sum_j beta_j(r, c) b_l(k-j): in memory (column-major) that is the
    // (q m) x nb product beta2 * B^T, B = [b(k-1) .. b(k-p)].
    Eigen::Map<Eigen::MatrixXd> h(H_.data(), q_ * m_, nb_);
    h.noalias() = beta2_ * b_hist_.middleCols(head_, p_).transpose();
    z_ = -eta_;
    rls_.Update(H_, z_);
  }
  head_ = (head_ + p_ - 1) % p_;
  b_hist_.col(head_) = basis;
  b_hist_.col(head_ + p_) = basis;
  ++basis_steps_;
}

bool ClearBoxHealthy(const ClearBoxRegression& regression, const Eigen::VectorXd& last_u,
                     const std::string& what, std::string* why) {
  if (!regression.rls().Healthy(why)) return false;
  if (!last_u.allFinite()) {
    if (why != nullptr) *why = what + " command is not finite";
    return false;
  }
  return true;
}

}  // namespace vibiso
