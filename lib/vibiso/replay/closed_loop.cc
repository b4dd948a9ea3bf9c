#include "vibiso/replay/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/core/progress.h"

namespace vibiso {
namespace {

// One sample of the plant at a time, preallocated, either form.
class PlantStepper {
 public:
  explicit PlantStepper(const ReplayPlant& plant) {
    std::visit([this](const auto& model) { Init(model); }, plant.model);
  }

  Eigen::Index inputs() const { return inputs_; }
  Eigen::Index outputs() const { return outputs_; }

  // y = response to u(k) at sample k (from rest at k = 0); advances one sample.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> y) {
    if (ss_ != nullptr) {
      y.noalias() = ss_->C * state_;
      y.noalias() += ss_->D * u;
      next_.noalias() = ss_->A * state_;
      next_.noalias() += ss_->B * u;
      state_.swap(next_);
    } else {
      position_ = (position_ == 0 ? taps_ : position_) - 1;
      history_.segment(position_ * inputs_, inputs_) = u;
      history_.segment((position_ + taps_) * inputs_, inputs_) = u;
      y.noalias() = stacked_ * history_.segment(position_ * inputs_, taps_ * inputs_);
    }
  }

 private:
  void Init(const StateSpace& ss) {
    ss.Validate("replay plant");
    if (ss.continuous()) throw UsageError("replay plant: expected a discrete-time model");
    ss_ = &ss;
    state_ = Eigen::VectorXd::Zero(ss.states());
    next_ = state_;
    inputs_ = ss.inputs();
    outputs_ = ss.outputs();
  }

  void Init(const FirModel& fir) {
    if (fir.taps.empty()) throw UsageError("replay plant: the FIR model has no taps");
    taps_ = fir.length();
    outputs_ = fir.taps[0].rows();
    inputs_ = fir.taps[0].cols();
    // Column block j holds G_j, so [G_0 .. G_{J-1}] times [u(k); u(k-1); ...] is y(k).
    stacked_.resize(outputs_, taps_ * inputs_);
    for (Eigen::Index j = 0; j < taps_; ++j) {
      if (fir.taps[j].rows() != outputs_ || fir.taps[j].cols() != inputs_) {
        throw UsageError("replay plant: FIR taps of different shapes");
      }
      stacked_.middleCols(j * inputs_, inputs_) = fir.taps[j];
    }
    // Doubled history: the J newest inputs are always contiguous, newest first.
    history_ = Eigen::VectorXd::Zero(2 * taps_ * inputs_);
  }

  const StateSpace* ss_ = nullptr;
  Eigen::VectorXd state_, next_;
  Eigen::MatrixXd stacked_;
  Eigen::VectorXd history_;
  Eigen::Index taps_ = 0, position_ = 0;
  Eigen::Index inputs_ = 0, outputs_ = 0;
};

void CheckClosedLoopOptions(const ClosedLoopOptions& o, Eigen::Index m) {
  if (!(o.snapshot_interval_s > 0) || !std::isfinite(o.snapshot_interval_s)) {
    throw UsageError("snapshot interval: expected a positive number of seconds, got " +
                     ShortNumber(o.snapshot_interval_s));
  }
  if (!(o.divergence_block_s > 0) || !std::isfinite(o.divergence_block_s)) {
    throw UsageError("divergence block: expected a positive number of seconds, got " +
                     ShortNumber(o.divergence_block_s));
  }
  if (!(o.divergence_db > 0) || !std::isfinite(o.divergence_db)) {
    throw UsageError("divergence margin: expected a positive number of dB, got " +
                     ShortNumber(o.divergence_db));
  }
  if (!(o.adapt_start_s >= 0) || !std::isfinite(o.adapt_start_s)) {
    throw UsageError("adaptation start: expected a time >= 0 s, got " +
                     ShortNumber(o.adapt_start_s));
  }
  auto check = [m](const Eigen::VectorXd& v, const char* what) {
    if (v.size() == 0) return;
    if (v.size() != m) {
      throw UsageError(std::string(what) + ": expected " + std::to_string(m) +
                       " values (one per actuator), got " + std::to_string(v.size()));
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!(v(i) >= 0) || !std::isfinite(v(i))) {
        throw UsageError(std::string(what) + ": expected values >= 0 (0 = none), got " +
                         ShortNumber(v(i)) + " for actuator " + std::to_string(i + 1));
      }
    }
  };
  check(o.limits.saturation, "saturation limit");
  check(o.limits.rate, "rate limit");
}

}  // namespace

ClosedLoopResult RunClosedLoop(const ReplayPlant& plant,
                               const Eigen::Ref<const Eigen::MatrixXd>& y0,
                               const Eigen::Ref<const Eigen::MatrixXd>& reference, double fs,
                               FeedforwardController& controller,
                               const ClosedLoopOptions& options) {
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw UsageError("replay: expected a positive sample rate, got " + ShortNumber(fs));
  }
  PlantStepper stepper(plant);
  const Eigen::Index n = y0.rows();
  const Eigen::Index q = stepper.outputs();
  const Eigen::Index m = stepper.inputs();
  const Eigen::Index r = controller.references();
  if (n < 1) throw InputError("replay: the uncontrolled record has no samples");
  if (y0.cols() != q) {
    throw InputError("replay: the plant has " + std::to_string(q) +
                     " outputs but the uncontrolled record has " + std::to_string(y0.cols()) +
                     " sensors");
  }
  if (controller.sensors() != q || controller.actuators() != m) {
    throw InputError("replay: the controller is for " + std::to_string(controller.sensors()) +
                     " sensors and " + std::to_string(controller.actuators()) +
                     " actuators but the plant has " + std::to_string(q) + " outputs and " +
                     std::to_string(m) + " inputs");
  }
  if (r > 0 && (reference.rows() != n || reference.cols() != r)) {
    throw InputError("replay: the controller needs a reference of " + std::to_string(r) +
                     " channels over " + std::to_string(n) + " samples, got " +
                     ShapeText(reference));
  }
  CheckClosedLoopOptions(options, m);

  ClosedLoopResult out;
  out.fs = fs;
  out.y.resize(n, q);
  out.u_command.resize(n, m);
  out.u.resize(n, m);
  out.tracked_names = controller.TrackedNames();
  const Eigen::Index coef = controller.CoefficientCount();
  const Eigen::Index tracked = static_cast<Eigen::Index>(out.tracked_names.size());
  const Eigen::Index snap_every = std::max<Eigen::Index>(
      1, static_cast<Eigen::Index>(std::llround(options.snapshot_interval_s * fs)));
  const Eigen::Index snaps = (n + snap_every - 1) / snap_every;
  out.snapshot_time_s.resize(snaps);
  out.coefficients.resize(snaps, coef);
  out.tracked.resize(snaps, tracked);
  Eigen::VectorXd coef_buf(coef), tracked_buf(tracked);

  const Eigen::Index block = std::max<Eigen::Index>(
      1, static_cast<Eigen::Index>(std::llround(options.divergence_block_s * fs)));
  const double ratio = std::pow(10.0, options.divergence_db / 10.0);
  const Eigen::Index adapt_start =
      static_cast<Eigen::Index>(std::ceil(options.adapt_start_s * fs - 1e-9));

  const bool has_sat = options.limits.saturation.size() == m;
  const bool has_rate = options.limits.rate.size() == m;
  Eigen::VectorXd step_limit =
      has_rate ? Eigen::VectorXd(options.limits.rate / fs) : Eigen::VectorXd();
  Eigen::VectorXd xk(r), uc(m), ua(m), u_prev = Eigen::VectorXd::Zero(m), yk(q), gy(q);
  Eigen::VectorXd limited = Eigen::VectorXd::Zero(m);
  double block_y = 0.0, block_y0 = 0.0;
  const Eigen::VectorXd divergence_weights = controller.DivergenceWeights();
  if (divergence_weights.size() != 0 && divergence_weights.size() != q) {
    throw UsageError(controller.method() + ": divergence weights for " +
                     std::to_string(divergence_weights.size()) + " sensors, the plant has " +
                     std::to_string(q));
  }
  bool diverged = false;
  Eigen::Index snap = 0;

  controller.Freeze(adapt_start > 0);
  Progress progress("replay", n, options.progress);
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k == adapt_start && adapt_start > 0 && !diverged) controller.Freeze(false);
    if (!diverged) {
      if (r > 0) xk = reference.row(k).transpose();
      controller.Command(xk, uc);
      if (!uc.allFinite()) {
        diverged = true;
        out.diverged_at_s = k / fs;
        out.divergence = "the " + controller.method() +
                         " command became non-finite at t = " + ShortNumber(k / fs) + " s";
      }
    }
    if (diverged) uc.setZero();
    ua = uc;
    for (Eigen::Index i = 0; i < m; ++i) {
      bool hit = false;
      if (has_sat && options.limits.saturation(i) > 0) {
        const double s = options.limits.saturation(i);
        if (ua(i) > s) {
          ua(i) = s;
          hit = true;
        }
        if (ua(i) < -s) {
          ua(i) = -s;
          hit = true;
        }
      }
      if (has_rate && step_limit(i) > 0) {
        const double d = ua(i) - u_prev(i);
        if (d > step_limit(i)) {
          ua(i) = u_prev(i) + step_limit(i);
          hit = true;
        }
        if (d < -step_limit(i)) {
          ua(i) = u_prev(i) - step_limit(i);
          hit = true;
        }
      }
      if (hit) limited(i) += 1.0;
    }
    stepper.Step(ua, gy);
    yk = gy + y0.row(k).transpose();
    if (!diverged) controller.Observe(yk, ua);
    out.u_command.row(k) = uc.transpose();
    out.u.row(k) = ua.transpose();
    out.y.row(k) = yk.transpose();
    u_prev = ua;

    if (divergence_weights.size() == 0) {
      block_y += yk.squaredNorm();
      block_y0 += y0.row(k).squaredNorm();
    } else {
      block_y += divergence_weights.dot(yk.cwiseAbs2());
      block_y0 += divergence_weights.dot(y0.row(k).transpose().cwiseAbs2());
    }
    if ((k + 1) % block == 0 || k + 1 == n) {
      std::string why;
      if (!diverged && !controller.Healthy(&why)) {
        diverged = true;
        out.diverged_at_s = (k + 1) / fs;
        out.divergence = "the " + controller.method() +
                         " controller became unhealthy by t = " + ShortNumber((k + 1) / fs) +
                         " s: " + why;
      } else if (!diverged && block_y0 > 0 && block_y > ratio * block_y0) {
        diverged = true;
        out.diverged_at_s = (k + 1) / fs;
        out.divergence = "the " + controller.method() +
                         " loop diverged by t = " + ShortNumber((k + 1) / fs) +
                         " s: the controlled sensors' mean square over the last " +
                         ShortNumber(options.divergence_block_s) + " s is " +
                         ShortNumber(10.0 * std::log10(block_y / block_y0)) +
                         " dB above the uncontrolled level (limit " +
                         ShortNumber(options.divergence_db) + " dB)";
      }
      if (diverged) controller.Freeze(true);
      block_y = block_y0 = 0.0;
    }
    // Snapshots stop at a divergence: the coefficients then are what tripped it.
    if (k % snap_every == 0 && !diverged) {
      out.snapshot_time_s(snap) = k / fs;
      // A row of a matrix without columns offsets its null data pointer (undefined behaviour):
      // only matrices with columns take a row.
      controller.Coefficients(coef_buf);
      if (coef > 0) out.coefficients.row(snap) = coef_buf.transpose();
      if (tracked > 0) {
        controller.Tracked(tracked_buf);
        out.tracked.row(snap) = tracked_buf.transpose();
      }
      ++snap;
    }
    if ((k & 1023) == 0) progress.Update(k);
  }
  progress.Finish();
  out.diverged = diverged;
  out.snapshot_time_s.conservativeResize(snap);
  out.coefficients.conservativeResize(snap, coef);
  out.tracked.conservativeResize(snap, tracked);
  out.saturated_fraction = limited / static_cast<double>(n);
  return out;
}

}  // namespace vibiso
