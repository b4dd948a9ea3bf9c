// LqffController: the LQR + preview feedforward design of Hampton et al. 1992 (eqs. 35, 41) run
// digitally at the log's sample rate, so that `vibiso replay` evaluates it like any other
// controller (control/controller.h).
//
// The paper's control assumes the states accessible. A rig measures the experiment
// acceleration and the relative position; the controller therefore carries a steady-state
// Kalman predictor of the design model's state, driven by those sensors, the command and the
// measured disturbance w (the reference: a wall accelerometer), at dt = 1/fs:
//
//   u_d(k)    = -K xh(k) + sum_r g_r w^(r)(k)                design input (eq. 35 with f = E w,
//                                                             g_r = Kf_r E; w^(r) by backward
//                                                             differences of the reference)
//   command   = current_row xh(k) + current_input u_d(k)      what the actuator gets (current, A)
//   xh(k+1)   = Ad xh(k) + Bd u_d(k) + Ed w(k) + L (y(k) - Cy xh(k) - Dy u_d(k) - Fy w(k))
//
// (Ad, [Bd Ed]) is the zero-order-hold model of (A, [B E]). When the current is a state of the
// model (sdof-accel: u = di/dt) that state is the controller's own integrator: it is set to the
// current actually applied (after saturation) before each update, so a limit does not make the
// estimate wander. L = the stationary predictor gain, from the filter DARE (control/lq/riccati.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/control/controller.h"

namespace vibiso {

struct LqffControllerData {
  double dt = 0.0;             // s, 1 / fs
  Eigen::MatrixXd Ad, Bd, Ed;  // n x n, n x 1, n x 1 (ZOH of A, B, E)
  Eigen::RowVectorXd K;        // 1 x n feedback gain (continuous design or DLQR)
  Eigen::VectorXd g;           // R + 1 feedforward gains on w, w', ..., w^(R) (A or A/s per ...)
  Eigen::MatrixXd L;           // n x q predictor gain
  Eigen::MatrixXd Cy;          // q x n sensor model
  Eigen::VectorXd Dy, Fy;      // q: sensors' dependence on u_d and on w
  Eigen::RowVectorXd current_row;  // 1 x n
  double current_input = 1.0;
  // The state index that is the actuator current (sdof-accel), or -1.
  Eigen::Index current_state = -1;
  bool IsValid(std::string* why) const;
};

class LqffController : public FeedforwardController {
 public:
  // UsageError when the data are inconsistent (shapes, non-finite entries).
  explicit LqffController(const LqffControllerData& data);

  std::string method() const override { return "lqff"; }
  Eigen::Index actuators() const override { return 1; }
  Eigen::Index sensors() const override { return data_.Cy.rows(); }
  Eigen::Index references() const override { return 1; }
  void Command(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) override;
  void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
               const Eigen::Ref<const Eigen::VectorXd>& u_applied) override;
  // Fixed gains: freezing changes nothing.
  void Freeze(bool frozen) override { (void)frozen; }
  // The state estimate xh (n entries, the design model's state order).
  Eigen::Index CoefficientCount() const override { return data_.Ad.rows(); }
  void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const override { out = xh_; }
  bool Healthy(std::string* why) const override;
  // The divergence test watches the experiment acceleration (sensor 0) only.
  Eigen::VectorXd DivergenceWeights() const override;
  std::string Describe() const override;

 private:
  LqffControllerData data_;
  Eigen::VectorXd xh_, next_, innovation_;
  Eigen::VectorXd history_;  // w(k), w(k-1), ..., w(k-R) for the backward differences
  Eigen::VectorXd derivatives_;
  double u_design_ = 0.0, w_ = 0.0;
  Eigen::Index seen_ = 0;  // samples of w seen (differences need R + 1)
};

}  // namespace vibiso
