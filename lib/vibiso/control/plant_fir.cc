#include "vibiso/control/plant_fir.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <utility>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

// Continue the impulse response to at most kTailFactor * J samples in total.
constexpr int kTailFactor = 16;
// A block of J samples adding less than this fraction of a pair's energy ends the continuation.
constexpr double kDecayedFraction = 1e-15;

void CheckTaps(const char* who, int taps) {
  if (taps < 1) {
    throw UsageError(std::string(who) + ": taps must be >= 1, got " + std::to_string(taps));
  }
}

// Collects the truncation energies: call Add(n, g_n) for n = 0, 1, ... in order; after the J
// kept taps, Add returns false once the response has died out or the cap is reached.
class TailEnergy {
 public:
  TailEnergy(Eigen::Index q, Eigen::Index m, int taps)
      : taps_(taps),
        total_(Eigen::MatrixXd::Zero(q, m)),
        tail_(Eigen::MatrixXd::Zero(q, m)),
        block_(Eigen::MatrixXd::Zero(q, m)) {}

  int limit() const { return kTailFactor * taps_; }

  // Returns true while more samples are wanted. state_sq is the squared norm of the recursion's
  // state after sample n (what the rest of the response is made from); may_stop is false while
  // the response can still be fed from outside the state (ARX input terms not yet all applied).
  bool Add(int n, const Eigen::MatrixXd& g, double state_sq, bool may_stop) {
    const Eigen::MatrixXd e = g.array().square().matrix();
    total_ += e;
    state_total_ += state_sq;
    if (n < taps_) return true;
    tail_ += e;
    block_ += e;
    state_block_ += state_sq;
    if ((n - taps_ + 1) % taps_ == 0) {
      // Died out: this block of J samples adds a negligible fraction for every pair, and the
      // state that would feed later samples has decayed as well (so a late-starting pair, e.g.
      // behind a long delay, is not cut off).
      const bool decayed = may_stop &&
                           (block_.array() <= kDecayedFraction * total_.array()).all() &&
                           state_block_ <= kDecayedFraction * state_total_;
      block_.setZero();
      state_block_ = 0.0;
      if (decayed) return false;
    }
    return n + 1 < limit();
  }

  Eigen::MatrixXd Fraction() const {
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(total_.rows(), total_.cols());
    for (Eigen::Index b = 0; b < f.cols(); ++b) {
      for (Eigen::Index a = 0; a < f.rows(); ++a) {
        if (total_(a, b) > 0.0) f(a, b) = std::min(1.0, tail_(a, b) / total_(a, b));
      }
    }
    return f;
  }

 private:
  int taps_;
  Eigen::MatrixXd total_, tail_, block_;
  double state_total_ = 0.0, state_block_ = 0.0;
};

}  // namespace

FirModel FirFromStateSpace(const StateSpace& discrete, int taps) {
  CheckTaps("FirFromStateSpace", taps);
  if (discrete.continuous()) {
    throw UsageError(
        "FirFromStateSpace: the model is continuous (dt = 0); discretise it first (plant/c2d.h)");
  }
  discrete.Validate("FirFromStateSpace: model");
  const Eigen::Index q = discrete.outputs(), m = discrete.inputs();
  FirModel fir;
  fir.dt = discrete.dt;
  fir.taps.reserve(static_cast<size_t>(taps));
  TailEnergy energy(q, m, taps);

  Eigen::MatrixXd g = discrete.D;
  Eigen::MatrixXd ajb = discrete.B;  // A^{j-1} B
  Eigen::MatrixXd next(ajb.rows(), ajb.cols());
  for (int n = 0;; ++n) {
    if (n > 0) {
      g.noalias() = discrete.C * ajb;
      next.noalias() = discrete.A * ajb;
      std::swap(ajb, next);
    }
    if (n < taps) fir.taps.push_back(g);
    if (!energy.Add(n, g, ajb.squaredNorm(), true)) break;
  }
  fir.truncation_error = energy.Fraction();
  return fir;
}

FirModel FirFromArx(const ArxModel& model, int taps) {
  CheckTaps("FirFromArx", taps);
  const int p = model.order();
  if (p < 1 || static_cast<int>(model.beta.size()) != p) {
    throw InputError("FirFromArx: the ARX model is empty or has " +
                     std::to_string(model.alpha.size()) + " alpha and " +
                     std::to_string(model.beta.size()) + " beta blocks (expected p each)");
  }
  const Eigen::Index q = model.outputs(), m = model.inputs();
  if (q < 1) throw InputError("FirFromArx: the ARX model has no outputs");
  if (m < 1) {
    throw InputError(
        "FirFromArx: the ARX model has no inputs (an AR model has no impulse "
        "response from u)");
  }
  for (int i = 0; i < p; ++i) {
    const auto& a = model.alpha[static_cast<size_t>(i)];
    const auto& b = model.beta[static_cast<size_t>(i)];
    if (a.rows() != q || a.cols() != q || b.rows() != q || b.cols() != m) {
      throw InputError("FirFromArx: alpha_" + std::to_string(i + 1) + " or beta_" +
                       std::to_string(i + 1) + " is not " + std::to_string(q) + " x " +
                       std::to_string(q) + " / " + std::to_string(q) + " x " + std::to_string(m));
    }
    if (!a.allFinite() || !b.allFinite()) {
      throw InputError("FirFromArx: alpha_" + std::to_string(i + 1) + " or beta_" +
                       std::to_string(i + 1) + " has a non-finite entry");
    }
  }
  FirModel fir;
  fir.dt = model.dt;
  fir.taps.reserve(static_cast<size_t>(taps));
  TailEnergy energy(q, m, taps);

  // The last p impulse-response samples, newest at hist[(n - 1) mod p]: the recursion only looks
  // back p samples, so the continuation to 16 J needs no more memory.
  std::vector<Eigen::MatrixXd> hist(static_cast<size_t>(p), Eigen::MatrixXd::Zero(q, m));
  Eigen::MatrixXd h(q, m);
  for (int n = 0;; ++n) {
    h.setZero();
    if (n >= 1 && n <= p) h = model.beta[static_cast<size_t>(n - 1)];
    for (int i = 1; i <= std::min(n, p); ++i) {
      h.noalias() +=
          model.alpha[static_cast<size_t>(i - 1)] * hist[static_cast<size_t>((n - i) % p)];
    }
    hist[static_cast<size_t>(n % p)] = h;
    if (n < taps) fir.taps.push_back(h);
    double state_sq = 0.0;
    for (const auto& past : hist) state_sq += past.squaredNorm();
    if (!energy.Add(n, h, state_sq, n >= p)) break;
  }
  fir.truncation_error = energy.Fraction();
  return fir;
}

namespace {

// The long FIR's length, after checking that its first J taps exist (both covers' contract).
int LongFirLength(const char* who, const FirModel& long_fir, int taps) {
  const int length = static_cast<int>(long_fir.taps.size());
  if (taps < 1 || taps > length) {
    throw UsageError(std::string(who) + ": expected 1 <= J <= " + std::to_string(length) +
                     " (the long FIR's length), got " + std::to_string(taps));
  }
  return length;
}

}  // namespace

FirEnergyCover CoverOfFirstTaps(const FirModel& long_fir, int taps, double keep) {
  const int length = LongFirLength("CoverOfFirstTaps", long_fir, taps);
  if (!(keep > 0.0 && keep <= 1.0)) {
    throw UsageError("CoverOfFirstTaps: keep must be in (0, 1], got " + std::to_string(keep));
  }
  const Eigen::Index q = long_fir.taps[0].rows(), m = long_fir.taps[0].cols();
  Eigen::MatrixXd head = Eigen::MatrixXd::Zero(q, m), kept = Eigen::MatrixXd::Zero(q, m);
  std::vector<double> cumulative(static_cast<size_t>(length));  // sum_ab E_ab(n <= j)
  double running = 0.0;
  for (int j = 0; j < length; ++j) {
    const Eigen::MatrixXd& g = long_fir.taps[static_cast<size_t>(j)];
    kept.array() += g.array().square();
    if (j < taps) head.array() += g.array().square();
    running += g.squaredNorm();
    cumulative[static_cast<size_t>(j)] = running;
  }
  // The tail beyond the long FIR, from its own estimate: E_ab = kept_ab / (1 - e_ab).
  // e_ab = 1 (all of the estimate beyond the long FIR: a growing, unstable response) is an
  // unbounded total: nothing short holds it.
  Eigen::MatrixXd total = kept;
  const Eigen::MatrixXd& e = long_fir.truncation_error;
  FirEnergyCover c;
  if (e.rows() == q && e.cols() == m) {
    for (Eigen::Index b = 0; b < m; ++b) {
      for (Eigen::Index a = 0; a < q; ++a) {
        if (e(a, b) >= 1.0 && kept(a, b) > 0.0) {
          c.lost_fraction = c.worst_pair_lost = 1.0;
          c.worst_output = a;
          c.worst_input = b;
          return c;
        }
        if (e(a, b) > 0.0) total(a, b) = kept(a, b) / (1.0 - e(a, b));
      }
    }
  }
  const double all = total.sum();
  if (!(all > 0.0)) return c;
  c.lost_fraction = std::clamp((all - head.sum()) / all, 0.0, 1.0);
  for (Eigen::Index b = 0; b < m; ++b) {
    for (Eigen::Index a = 0; a < q; ++a) {
      if (!(total(a, b) > 0.0)) continue;
      const double lost = std::clamp((total(a, b) - head(a, b)) / total(a, b), 0.0, 1.0);
      if (lost > c.worst_pair_lost) {
        c.worst_pair_lost = lost;
        c.worst_output = a;
        c.worst_input = b;
      }
    }
  }
  const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), keep * all);
  const int holding = static_cast<int>(it - cumulative.begin()) + 1;
  if (it != cumulative.end() && holding <= length / 2) c.taps_holding = holding;
  return c;
}

FirResponseCover ResponseCoverOfFirstTaps(const FirModel& long_fir, int taps,
                                          const std::vector<double>& frequencies_hz,
                                          double tolerance) {
  const int length = LongFirLength("ResponseCoverOfFirstTaps", long_fir, taps);
  if (!(long_fir.dt > 0.0)) {
    throw UsageError("ResponseCoverOfFirstTaps: the FIR's sample time must be > 0");
  }
  FirResponseCover c;
  // last_bad: the largest J'' (over every frequency) whose error exceeds the tolerance.
  int last_bad = 0;
  bool counted = false;
  const double pi = std::acos(-1.0);
  for (double f : frequencies_hz) {
    const std::complex<double> step = std::polar(1.0, -2.0 * pi * f * long_fir.dt);
    // Tail sums T_J = sum_{n>=J} G_n z^n, built from the end: T_length = 0.
    Eigen::MatrixXcd tail =
        Eigen::MatrixXcd::Zero(long_fir.taps[0].rows(), long_fir.taps[0].cols());
    std::vector<double> tail_norm(static_cast<size_t>(length) + 1, 0.0);
    std::complex<double> zn = std::pow(step, length - 1);
    const std::complex<double> back = std::conj(step);  // |step| = 1
    for (int n = length - 1; n >= 0; --n) {
      tail += zn * long_fir.taps[static_cast<size_t>(n)].cast<std::complex<double>>();
      tail_norm[static_cast<size_t>(n)] = tail.norm();
      zn *= back;
    }
    const double full = tail_norm[0];
    if (!(full > 0.0)) continue;
    const double err = tail_norm[static_cast<size_t>(taps)] / full;
    if (!counted || err > c.worst_error) {
      c.worst_error = err;
      c.worst_frequency_hz = f;
    }
    counted = true;
    for (int j = length; j >= 1; --j) {
      if (tail_norm[static_cast<size_t>(j)] > tolerance * full) {
        last_bad = std::max(last_bad, j);
        break;
      }
    }
  }
  const int within = last_bad + 1;
  c.taps_within = within <= length / 2 ? within : 0;
  return c;
}

void PerturbFir(FirModel* model, double scale, int delay_samples) {
  if (model == nullptr) throw UsageError("PerturbFir: no model given");
  const int taps = static_cast<int>(model->taps.size());
  if (taps < 1) throw UsageError("PerturbFir: the model has no taps");
  if (!std::isfinite(scale)) {
    throw UsageError("PerturbFir: scale must be finite, got " + std::to_string(scale));
  }
  if (std::abs(delay_samples) >= taps) {
    throw UsageError("PerturbFir: |delay| must be < J = " + std::to_string(taps) + " taps, got " +
                     std::to_string(delay_samples));
  }
  for (auto& g : model->taps) g *= scale;
  if (delay_samples > 0) {
    std::rotate(model->taps.rbegin(), model->taps.rbegin() + delay_samples, model->taps.rend());
    for (int j = 0; j < delay_samples; ++j) model->taps[static_cast<size_t>(j)].setZero();
  } else if (delay_samples < 0) {
    const int d = -delay_samples;
    std::rotate(model->taps.begin(), model->taps.begin() + d, model->taps.end());
    for (int j = taps - d; j < taps; ++j) model->taps[static_cast<size_t>(j)].setZero();
  }
}

}  // namespace vibiso
