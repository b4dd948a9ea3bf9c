// Exponentially weighted recursive least squares for vector measurements, the estimator of the
// clear-box controllers (Agrawal & Chen 2004, sec. 3.2.2: "solved in real time using recursive
// least squares (RLS), and employing a 'forgetting factor' lambda_f").
//
// Model: z(k) = H(k) theta + e(k), theta n x 1, H(k) q x n, z(k) q x 1 (q rows per sample).
// After samples 0 .. k, theta(k) minimises
//
//   J_k(theta) = sum_{i=0..k} lambda^(k-i) |z(i) - H(i) theta|^2
//              + lambda^(k+1) (theta - theta_0)^T P_0^-1 (theta - theta_0),
//
// with P_0 = delta I (theta_0 = 0 unless SetTheta was called before the first update). The
// recursion, per sample (I_q the q x q identity):
//
//   S = lambda I_q + H P H^T,   K = P H^T S^-1,   e = z - H theta,
//   theta <- theta + K e,       P <- (P - K H P) / lambda.
//
// P = lambda^-k (sum lambda^(k-i) H^T H + lambda^(k+1) P_0^-1)^-1 times lambda^k, i.e. the
// inverse of the weighted information. The product K H P = P H^T S^-1 H P is symmetric in exact
// arithmetic; P is re-symmetrised after every update so rounding cannot make it indefinite.
//
// Initial covariance: initial_covariance > 0 gives delta directly (units of theta^2 per unit of
// z^2). 0 = automatic: on the first update with a non-zero regressor,
//   delta = automatic_gain q / |H(k0)|_F^2,
// i.e. the prior weighs as much as 1 / automatic_gain average measurement rows (|H|_F^2 / q is
// the mean squared row norm; default gain 1). It pulls theta towards 0 by a relative bias of
// about 1 / (automatic_gain x the rows seen) until forgetting removes it, so a well-determined
// regression (sine/cosine) uses a large gain. Within one memory length (1 / (1 - lambda) samples)
// the data outweigh it in every excited direction, while the first steps stay bounded: a much
// larger delta fits the first few equations exactly with a minimum-norm step that is mostly
// noise, and the loop overshoots (on uqp-varying the adaptive basis' first 50 ms rose to 2.5x
// the uncontrolled level with gain 1e4). The caller should start updating once
// H(k) is representative (the clear-box controllers wait until the basis history is full).
// Updates with H = 0 before the initialisation
// leave theta and P untouched.
//
// Windup: in a direction the data never excite, P grows as lambda^-k. regularization > 0 adds,
// each sample, the pseudo-measurement sqrt(w) theta_j = 0 for one coordinate j (cycling through
// 0 .. n-1, w = regularization n (1 - lambda) / delta, one rank-one update, O(n^2)), so that over
// n samples the information gains regularization (1 - lambda) P_0^-1 per sample: the weighted
// information then never falls below about regularization P_0^-1, P stays below delta /
// regularization, and an unexcited coordinate decays towards 0 (ridge regression). It biases
// theta by about regularization / (delta x the excited information), negligible for the
// defaults. 0 = off (the plain recursion above, which tests compare with the batch closed form).
//
// No allocation in Update (all work arrays are sized in the constructor).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>

#include "vibiso/core/fields.h"

namespace vibiso {

struct RlsOptions {
  // lambda_f in (0, 1]: the weight of a sample halves after ln 2 / (1 - lambda) samples; the
  // memory is about 1 / (1 - lambda) samples. 1 = growing memory (ordinary least squares).
  double forgetting = 0.999;
  // delta of P_0 = delta I, > 0; 0 = automatic from the first non-zero regressor (see above).
  double initial_covariance = 0.0;
  // Anti-windup ridge weight (see above), >= 0; 0 = off.
  double regularization = 0.0;
  // Automatic delta = automatic_gain q / |H(k0)|_F^2 (see above), > 0.
  double automatic_gain = 1.0;

  // Checks ranges; on failure sets *why naming the field (prefixed by `prefix`, e.g. "sincos.")
  // and returns false.
  bool IsValid(const std::string& prefix, std::string* why) const;

  // The field list (core/fields.h): vibiso.ff attributes, JSON.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("forgetting", &forgetting, {"", "forgetting factor lambda_f", Between(0, 1)});
    a->Visit("initial_covariance", &initial_covariance,
             {"", "P(0) = this times I; 0 = automatic", AtLeast(0)});
    a->Visit("regularization", &regularization, {"", "0 = off", AtLeast(0)});
    a->Visit("automatic_gain", &automatic_gain,
             {"", "scale of the automatic initial covariance", Above(0)});
  }
};

class Rls {
 public:
  // parameters n >= 1, rows q >= 1 per measurement. Throws UsageError for invalid options
  // (message prefixed with `prefix`, e.g. "sincos.rls.") or sizes.
  Rls(Eigen::Index parameters, Eigen::Index rows, const RlsOptions& options,
      const std::string& prefix = "rls.");

  // One measurement: H q x n, z q. Before the automatic initial covariance is set, an all-zero H
  // is skipped.
  void Update(const Eigen::Ref<const Eigen::MatrixXd>& H,
              const Eigen::Ref<const Eigen::VectorXd>& z);

  // Sets theta (e.g. a warm start); P is left as it is.
  void SetTheta(const Eigen::Ref<const Eigen::VectorXd>& theta);
  // P back to its initial delta I, theta kept (after a change of the regression's meaning, e.g.
  // a new basis frequency, the information in memory is stale). No-op before initialisation.
  void ResetCovariance();
  // Back to theta = 0 and the initial covariance (re-chosen automatically if it was automatic).
  void Reset();

  const Eigen::VectorXd& theta() const { return theta_; }
  // P (n x n); meaningful once initialized().
  const Eigen::MatrixXd& covariance() const { return P_; }
  bool initialized() const { return initialized_; }
  double initial_covariance() const { return delta_; }  // delta in use (0 before initialisation)
  const RlsOptions& options() const { return options_; }
  Eigen::Index parameters() const { return theta_.size(); }
  Eigen::Index rows() const { return S_.rows(); }
  long updates() const { return updates_; }

  // False when theta or P holds a non-finite value; *why (may be null) then says which.
  bool Healthy(std::string* why) const;

 private:
  void Initialize(double delta);
  void Symmetrize();

  RlsOptions options_;
  bool initialized_ = false;
  double delta_ = 0.0;
  long updates_ = 0;
  Eigen::Index next_ridge_ = 0;
  Eigen::VectorXd theta_, e_, ph_;
  Eigen::MatrixXd P_, PHt_, Kt_, S_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace vibiso
