// FeedforwardController: the per-sample interface every cancellation controller implements, so
// that `vibiso replay` (replay/closed_loop.h) runs any of them against a plant the same way.
//
// One sample k of the closed loop, in this order:
//   1. Command(x(k), u)      the controller's command u(k) (m), from what it has observed up to
//                            k - 1 and the reference x(k) (r entries, measured now; empty when
//                            the method needs none).
//   2. the replay engine applies actuator limits (saturation, rate) to u(k), holds it over
//      [k, k+1) and the plant responds: y(k) = C s(k) + D u(k) + disturbance(k) + noise(k).
//   3. Observe(y(k), u_applied(k))   the controller adapts (error = y(k): the sensors are the
//                            error signals) using the command as actually applied.
// Command and Observe do not allocate; they are called N times each.
//
// Batch methods (frequency-domain clear box, repetitive control) implement the same interface:
// they play back a precomputed or per-repetition signal in Command and collect a repetition in
// Observe, updating at the period boundary.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vibiso {

class FeedforwardController {
 public:
  virtual ~FeedforwardController() = default;

  // Short method name as used on the command line ("melms", "sincos", "basis", ...).
  virtual std::string method() const = 0;
  virtual Eigen::Index actuators() const = 0;   // m, the length of u
  virtual Eigen::Index sensors() const = 0;     // q, the length of y
  virtual Eigen::Index references() const = 0;  // r, the length of x (0: needs no reference)

  // Step k, first half (see above). x has references() entries, u has actuators().
  virtual void Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                       Eigen::Ref<Eigen::VectorXd> u) = 0;
  // Step k, second half. y has sensors() entries, u_applied actuators().
  virtual void Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                       const Eigen::Ref<const Eigen::VectorXd>& u_applied) = 0;

  // Adaptation off (true) keeps the coefficients fixed; Command still produces the signal.
  virtual void Freeze(bool frozen) = 0;

  // The adapted coefficients, flattened in a documented order (each class says which), for the
  // replay's snapshots: CoefficientCount() entries written into out (no allocation).
  virtual Eigen::Index CoefficientCount() const = 0;
  virtual void Coefficients(Eigen::Ref<Eigen::VectorXd> out) const = 0;

  // Other tracked quantities for snapshots (e.g. sine/cosine's current frequency estimates, Hz),
  // TrackedNames().size() entries written into out. Default: none.
  virtual std::vector<std::string> TrackedNames() const { return {}; }
  virtual void Tracked(Eigen::Ref<Eigen::VectorXd> out) const { (void)out; }

  // False when an internal quantity (coefficient, covariance, output) is no longer finite;
  // *why (may be null) then says which, in one line. The replay engine checks it every sample
  // and reports divergence instead of writing NaNs.
  virtual bool Healthy(std::string* why) const = 0;

  // Batch methods (fdcb, adjoint): the samples in one repetition, repetitions starting at
  // k = 0, R, 2 R, ...; the replay's per-repetition metrics use it. 0 for per-sample methods.
  virtual Eigen::Index RepetitionSamples() const { return 0; }

  // Which sensors the replay's divergence test sums (weights, sensors() entries; empty = all
  // alike). A controller whose sensors are not all error signals says so here (lqff: the
  // relative position is rattle space, not an error).
  virtual Eigen::VectorXd DivergenceWeights() const { return {}; }

  // A few lines for people: method, sizes and the resolved options (step size and its bound,
  // forgetting factor, delays, frequencies, ...).
  virtual std::string Describe() const = 0;
};

}  // namespace vibiso
