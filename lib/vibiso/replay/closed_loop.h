// The closed loop of `vibiso replay`: a discrete plant model, the disturbance at the sensors, a
// feedforward controller and the actuator limits, run sample by sample (control/controller.h
// gives the order of one step).
//
//   u_c(k) = controller.Command(x(k))                       commanded, m
//   u(k)   = rate_limit(saturate(u_c(k)), u(k-1))             applied, held over [k, k+1)
//   y(k)   = G(q) u(k) + y0(k)                                 controlled sensors, q
//   controller.Observe(y(k), u(k))
//
// y0 is the uncontrolled sensor signal: for a simulated log the true disturbance plus the sensor
// noise (truth.disturbance + truth.sensor_noise), for a recorded one the output disturbance
// recovered as y - G u_log (an approximation: it holds what the model G gets wrong). G starts
// from rest at k = 0.
//
// Divergence: the mean square of y over blocks of divergence_block_s is compared with that of
// y0 over the same block (summed over sensors, weighted by the controller's
// DivergenceWeights() when it gives them); a block more than divergence_db above it (blocks
// where y0 is exactly zero are not tested), or a
// controller that reports itself unhealthy (non-finite state), or a non-finite command, is a
// divergence. The controller is then frozen and its command zeroed for the rest of the run
// (a rig's safety trip), so the record never holds NaNs; the result says when and why.
#pragma once

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "vibiso/control/controller.h"
#include "vibiso/core/fields.h"
#include "vibiso/core/state_space.h"
#include "vibiso/dsp/fir.h"

namespace vibiso {

// The plant of the loop: a discrete state-space model (dt = 1/fs) or a FIR model, m inputs and
// q outputs.
struct ReplayPlant {
  std::variant<StateSpace, FirModel> model;
  std::string source;  // for people: "true plant (log truth)", "identified (okid, MODEL.h5)", ...
};

struct ActuatorLimits {
  // |u_i| <= saturation(i), in the input unit; empty = no saturation; 0 entries = none on that
  // actuator. Size m otherwise.
  Eigen::VectorXd saturation;
  // |u_i(k) - u_i(k-1)| <= rate(i) / fs, in input unit per second; empty or 0 = none.
  Eigen::VectorXd rate;
};

struct ClosedLoopOptions {
  ActuatorLimits limits;
  // Time between controller snapshots (coefficients, tracked quantities), s, > 0.
  double snapshot_interval_s = 0.05;
  // Divergence test (see above): block length, s (> 0), and the margin, dB (> 0).
  double divergence_block_s = 0.1;
  double divergence_db = 20.0;
  // Adaptation starts at this time, s (>= 0); before it the controller commands but does not
  // adapt (Freeze(true)).
  double adapt_start_s = 0.0;
  bool progress = false;  // progress line on stderr (only when it is a terminal)

  // The field list (core/fields.h): the replay file's /loop attributes, the provenance and the
  // JSON summary. The limits are per actuator and stored as datasets; progress is not a result.
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit("snapshot_interval_s", &snapshot_interval_s,
             {"s", "time between controller snapshots", Above(0)});
    a->Visit("divergence_block_s", &divergence_block_s,
             {"s", "block length of the divergence test", Above(0)});
    a->Visit("divergence_db", &divergence_db,
             {"dB", "divergence: a block this far above the uncontrolled level", Above(0)});
    a->Visit("adapt_start_s", &adapt_start_s,
             {"s", "adaptation starts at this time (commands before it)", AtLeast(0)});
  }
};

struct ClosedLoopResult {
  double fs = 0.0;
  Eigen::MatrixXd y;                   // N x q controlled sensors
  Eigen::MatrixXd u_command;           // N x m as commanded
  Eigen::MatrixXd u;                   // N x m as applied (after limits)
  Eigen::VectorXd saturated_fraction;  // m: fraction of samples where a limit was active
  // Snapshot s at time snapshot_time_s(s) = k / fs holds the state after sample k's Observe;
  // snapshots stop at a divergence.
  Eigen::VectorXd snapshot_time_s;  // S
  Eigen::MatrixXd coefficients;     // S x CoefficientCount()
  Eigen::MatrixXd tracked;          // S x TrackedNames().size()
  std::vector<std::string> tracked_names;
  bool diverged = false;
  double diverged_at_s = 0.0;
  std::string divergence;  // one line: when and why (empty if not diverged)
};

// Runs the loop for N = y0.rows() samples at fs Hz. reference is N x r (r = the controller's
// references(); N x 0 or empty when it needs none). Throws InputError for shapes that disagree
// (naming which), UsageError for bad options.
ClosedLoopResult RunClosedLoop(const ReplayPlant& plant,
                               const Eigen::Ref<const Eigen::MatrixXd>& y0,
                               const Eigen::Ref<const Eigen::MatrixXd>& reference, double fs,
                               FeedforwardController& controller,
                               const ClosedLoopOptions& options = {});

}  // namespace vibiso
