// The real-time half of the time-domain clear box (Agrawal & Chen 2004, eqs. 16-17): the
// disturbance effect eta(k) computed sample by sample, and the linear regression of eq. (17)
// that both clear-box controllers (sine_cosine.h, adaptive_basis.h) solve by RLS.
//
// DisturbanceEffectFilter, eq. (16) with the disturbance-free ARX (alpha_bar, beta_bar; order p,
// q outputs, m inputs):
//
//   eta(k) = y(k) - sum_{i=1..p} alpha_bar_i y(k-i) - sum_{i=1..p} beta_bar_i u(k-i).
//
// If the model is exact and y = G u + y0 (G = Abar^-1 Bbar), eta = Abar(q) y0: the control does
// not appear in eta, so it can be computed in closed loop while the controller acts.
//
// ClearBoxRegression, eq. (17) with u_f(k) = Psi b(k) (Psi m x nb, b(k) the controller's basis
// vector of nb entries, applied as u(k) = Psi b(k)): with Psi held constant,
//
//   sum_{j=1..p} beta_bar_j Psi b(k-j) = -eta(k)   <=>   H(k) vec(Psi) = -eta(k),
//   H(k) = sum_{j=1..p} b(k-j)^T (x) beta_bar_j            (q x m nb, (x) the Kronecker product),
//
// since vec(beta Psi b) = (b^T (x) beta) vec(Psi) with vec stacking the columns of Psi. The
// regression is solved by RLS (rls.h) with z(k) = -eta(k). When it holds, Bbar u + eta = 0, so
// Abar y = 0 and y decays to zero with the disturbance-free model's (stable) poles.
#pragma once

#include <Eigen/Core>
#include <string>

#include "vibiso/control/adaptive/rls.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// Checks that a disturbance-free model can drive a controller at fs: fs > 0, model order >= 1,
// m >= 1 inputs, and the model's dt (when set) equal to 1 / fs within 1e-6 relative. Throws
// UsageError starting with `prefix` (e.g. "sincos") otherwise.
void CheckControllerModel(const ArxModel& disturbance_free, double fs, const std::string& prefix);

class DisturbanceEffectFilter {
 public:
  // The disturbance-free ARX (order p >= 1, q >= 1 outputs, m >= 0 inputs). Throws UsageError
  // for an empty model, InputError for a non-finite coefficient.
  explicit DisturbanceEffectFilter(const ArxModel& disturbance_free);

  // Sample k: returns eta(k) in *eta (q) from y(k) (q), the stored y(k-1..k-p) and
  // u(k-1..k-p), then stores y(k) and u(k) (m, the input applied over [k, k+1)) for the next
  // samples. Samples before the first Step count as zero (plant and record at rest), so eta
  // equals the batch DisturbanceEffect (disturbance_free.h) from the p-th step on (valid()).
  // No allocation.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::Ref<const Eigen::VectorXd>& u,
            Eigen::Ref<Eigen::VectorXd> eta);

  // True once p samples of history are stored (the eta of the next Step is exact).
  bool valid() const { return steps_ >= order_; }
  long steps() const { return steps_; }
  void Reset();

  Eigen::Index order() const { return order_; }
  Eigen::Index outputs() const { return q_; }
  Eigen::Index inputs() const { return m_; }

 private:
  Eigen::Index order_ = 0, q_ = 0, m_ = 0;
  long steps_ = 0;
  Eigen::MatrixXd alpha_, beta_;  // [alpha_1 .. alpha_p] q x p q, [beta_1 .. beta_p] q x p m
  // Doubled ring buffers (2 p slots): slots head .. head + p - 1 hold samples k-1 .. k-p, so the
  // lagged vector is one contiguous segment.
  Eigen::VectorXd y_hist_, u_hist_;
  Eigen::Index head_ = 0;
};

class ClearBoxRegression {
 public:
  // basis_size nb >= 1; rls options as for Rls (message prefix `prefix`). The regression has
  // m nb parameters (vec(Psi)) and q rows per sample.
  ClearBoxRegression(const ArxModel& disturbance_free, Eigen::Index basis_size,
                     const RlsOptions& rls, const std::string& prefix);

  // u(k) = Psi b(k), b(k) nb entries (the command for sample k, before limits).
  void Command(const Eigen::Ref<const Eigen::VectorXd>& basis, Eigen::Ref<Eigen::VectorXd> u) const;

  // Sample k, after the plant responded: eta(k) from y(k) and the applied u(k); when `adapt`,
  // one RLS update of H(k) vec(Psi) = -eta(k) (once the eta filter and the basis history hold
  // p samples); then stores b(k) (the basis the command of sample k used). No allocation.
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied,
               const Eigen::Ref<const Eigen::VectorXd>& basis, bool adapt);

  const Eigen::VectorXd& eta() const { return eta_; }  // eta(k) of the last Observe
  // eta of the last Observe is exact (it had p samples of history before it).
  bool eta_valid() const { return filter_.steps() > p_; }
  const Eigen::MatrixXd& regressor() const { return H_; }  // H(k) of the last update
  const Rls& rls() const { return rls_; }
  Rls& rls() { return rls_; }
  Eigen::Map<const Eigen::MatrixXd> psi() const;  // m x nb
  Eigen::Index basis_size() const { return nb_; }
  Eigen::Index outputs() const { return q_; }
  Eigen::Index inputs() const { return m_; }
  Eigen::Index order() const { return p_; }

 private:
  Eigen::Index p_ = 0, q_ = 0, m_ = 0, nb_ = 0;
  long basis_steps_ = 0;
  DisturbanceEffectFilter filter_;
  Rls rls_;
  Eigen::MatrixXd beta2_;   // (q m) x p: column j is vec(beta_bar_{j+1})
  Eigen::MatrixXd b_hist_;  // nb x 2p doubled ring buffer of b(k-1) .. b(k-p)
  Eigen::Index head_ = 0;
  Eigen::MatrixXd H_;  // q x m nb
  Eigen::VectorXd eta_, z_;
};

// A clear-box controller's health (FeedforwardController::Healthy): the regression's RLS state
// and the last command `last_u` are finite; `what` names the command in the message.
bool ClearBoxHealthy(const ClearBoxRegression& regression, const Eigen::VectorXd& last_u,
                     const std::string& what, std::string* why);

}  // namespace vibiso
