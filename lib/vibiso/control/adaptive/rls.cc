#include "vibiso/control/adaptive/rls.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "vibiso/core/error.h"

namespace vibiso {

bool RlsOptions::IsValid(const std::string& prefix, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = prefix + m;
    return false;
  };
  if (!(forgetting > 0.0 && forgetting <= 1.0)) {
    return fail("forgetting: expected lambda_f in (0, 1], got " + std::to_string(forgetting));
  }
  if (!(initial_covariance >= 0.0) || !std::isfinite(initial_covariance)) {
    return fail("initial_covariance: expected >= 0 (0 = automatic), got " +
                std::to_string(initial_covariance));
  }
  if (!(automatic_gain > 0.0) || !std::isfinite(automatic_gain)) {
    return fail("automatic_gain: expected > 0, got " + std::to_string(automatic_gain));
  }
  if (!(regularization >= 0.0) || !std::isfinite(regularization)) {
    return fail("regularization: expected >= 0 (0 = off), got " + std::to_string(regularization));
  }
  return true;
}

Rls::Rls(Eigen::Index parameters, Eigen::Index rows, const RlsOptions& options,
         const std::string& prefix)
    : options_(options), llt_(std::max<Eigen::Index>(rows, 1)) {
  std::string why;
  if (!options.IsValid(prefix, &why)) throw UsageError(why);
  if (parameters < 1 || rows < 1) {
    throw UsageError(prefix + "size: expected >= 1 parameters and >= 1 rows per measurement, got " +
                     std::to_string(parameters) + " and " + std::to_string(rows));
  }
  theta_ = Eigen::VectorXd::Zero(parameters);
  e_ = Eigen::VectorXd::Zero(rows);
  ph_ = Eigen::VectorXd::Zero(parameters);
  P_ = Eigen::MatrixXd::Zero(parameters, parameters);
  PHt_ = Eigen::MatrixXd::Zero(parameters, rows);
  Kt_ = Eigen::MatrixXd::Zero(rows, parameters);
  S_ = Eigen::MatrixXd::Zero(rows, rows);
  if (options_.initial_covariance > 0.0) Initialize(options_.initial_covariance);
}

void Rls::Initialize(double delta) {
  delta_ = delta;
  P_.setIdentity();
  P_ *= delta;
  initialized_ = true;
  next_ridge_ = 0;
}

void Rls::Reset() {
  theta_.setZero();
  updates_ = 0;
  initialized_ = false;
  delta_ = 0.0;
  P_.setZero();
  if (options_.initial_covariance > 0.0) Initialize(options_.initial_covariance);
}

void Rls::ResetCovariance() {
  if (initialized_) Initialize(delta_);
}

void Rls::SetTheta(const Eigen::Ref<const Eigen::VectorXd>& theta) {
  assert(theta.size() == theta_.size());
  theta_ = theta;
}

void Rls::Symmetrize() {
  const Eigen::Index n = P_.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double v = 0.5 * (P_(i, j) + P_(j, i));
      P_(i, j) = v;
      P_(j, i) = v;
    }
  }
}

void Rls::Update(const Eigen::Ref<const Eigen::MatrixXd>& H,
                 const Eigen::Ref<const Eigen::VectorXd>& z) {
  assert(H.rows() == S_.rows() && H.cols() == theta_.size() && z.size() == S_.rows());
  if (!initialized_) {
    const double power = H.squaredNorm();
    if (!(power > 0.0)) return;  // nothing to learn from and nothing to scale delta by yet
    Initialize(options_.automatic_gain * static_cast<double>(H.rows()) / power);
  }
  const double lambda = options_.forgetting;
  PHt_.noalias() = P_ * H.transpose();
  S_.noalias() = H * PHt_;
  S_.diagonal().array() += lambda;
  llt_.compute(S_);
  // K^T = S^-1 H P (S and P symmetric), so K H P = (H P)^T K^T = PHt Kt.
  Kt_ = PHt_.transpose();
  llt_.solveInPlace(Kt_);
  e_ = z;
  e_.noalias() -= H * theta_;
  theta_.noalias() += Kt_.transpose() * e_;
  P_.noalias() -= PHt_ * Kt_;
  if (lambda != 1.0) P_ *= 1.0 / lambda;

  if (options_.regularization > 0.0) {
    // One ridge pseudo-measurement sqrt(w) theta_j = 0 (see the header).
    const Eigen::Index n = theta_.size();
    const double w = options_.regularization * static_cast<double>(n) * (1.0 - lambda) / delta_;
    if (w > 0.0) {
      const Eigen::Index j = next_ridge_;
      next_ridge_ = (next_ridge_ + 1) % n;
      ph_ = P_.col(j);
      const double s = 1.0 + w * ph_(j);
      theta_.noalias() -= ph_ * (w * theta_(j) / s);
      P_.noalias() -= (w / s) * ph_ * ph_.transpose();
    }
  }
  Symmetrize();
  ++updates_;
}

bool Rls::Healthy(std::string* why) const {
  if (!theta_.allFinite()) {
    if (why != nullptr) *why = "RLS coefficients are not finite";
    return false;
  }
  if (!P_.allFinite()) {
    if (why != nullptr) *why = "RLS covariance is not finite";
    return false;
  }
  return true;
}

}  // namespace vibiso
