#include "vibiso/control/batch/frequency_domain_clear_box.h"

#include <Eigen/QR>
#include <algorithm>
#include <cassert>
#include <climits>
#include <cmath>
#include <complex>
#include <iterator>
#include <sstream>
#include <utility>

#include "vibiso/core/checks.h"
#include "vibiso/core/enum_names.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

using cd = std::complex<double>;
using Eigen::Index;

constexpr double kTwoPi = 6.28318530717958647692;
// A sample counts as clipped by the replay when the applied command differs from ours by more
// than rounding (relative to max(1, |u|)).
constexpr double kClipRel = 1e-9;

// e^{i w k}, w = 2 pi f / fs, with the phase reduced in whole cycles first (as
// TonePhasorEstimator does for its reference), so the command's phase and the estimator's agree
// however long the run.
cd Rotator(double f, double fs, long long k) {
  const long double cycles =
      static_cast<long double>(f) / static_cast<long double>(fs) * static_cast<long double>(k);
  const long double fraction = cycles - std::floor(cycles);
  return std::polar(1.0, kTwoPi * static_cast<double>(fraction));
}

std::string Hz(double f) { return ShortNumber(f) + " Hz"; }

// ceil(seconds fs) as a sample count, or -1 when it does not fit an int.
long long CeilSamples(double seconds, double fs) {
  const double n = std::ceil(seconds * fs - 1e-9);
  if (!(n >= 0.0 && n <= static_cast<double>(INT_MAX))) return -1;
  return static_cast<long long>(n);
}

// Indexed by CancellationAllocationRule.
constexpr const char* kAllocationRuleNames[] = {"none", "yesno", "qp"};
static_assert(std::size(kAllocationRuleNames) == EnumCount<CancellationAllocationRule>::value);

}  // namespace

std::string ToString(CancellationAllocationRule rule) {
  return CheckedNameAt(kAllocationRuleNames, rule);
}

CancellationAllocationRule CancellationAllocationRuleFromString(const std::string& name,
                                                                const std::string& what) {
  if (const auto rule = ValueNamed<CancellationAllocationRule>(kAllocationRuleNames, name)) {
    return *rule;
  }
  throw UsageError(what + ": unknown allocation rule '" + name +
                   "', expected one of none, yesno, qp");
}

bool FrequencyDomainClearBoxOptions::IsValid(double fs, Index m, std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = "fdcb." + message;
    return false;
  };
  if (!(fs > 0.0 && std::isfinite(fs))) {
    return fail("fs: expected a sample rate > 0 Hz, got " + ShortNumber(fs));
  }
  const Index f = static_cast<Index>(frequencies_hz.size());
  if (f == 0) return fail("frequencies_hz: expected at least one controlled frequency");
  for (Index i = 0; i < f; ++i) {
    const double fi = frequencies_hz[static_cast<std::size_t>(i)];
    if (!(fi > 0.0 && fi < fs / 2.0)) {
      return fail("frequencies_hz[" + std::to_string(i + 1) +
                  "]: expected 0 < f < fs / 2 = " + Hz(fs / 2.0) + ", got " + ShortNumber(fi));
    }
    for (Index j = 0; j < i; ++j) {
      if (frequencies_hz[static_cast<std::size_t>(j)] == fi) {
        return fail("frequencies_hz[" + std::to_string(i + 1) + "]: " + Hz(fi) +
                    " repeats frequencies_hz[" + std::to_string(j + 1) + "]");
      }
    }
  }
  if (batch != 0 && batch < 2 * f + 1) {
    return fail("batch: expected 0 (automatic) or >= 2 f + 1 = " + std::to_string(2 * f + 1) +
                " samples, got " + std::to_string(batch));
  }
  if (batch == 0) {
    if (!(min_batch_s > 0.0) || CeilSamples(min_batch_s, fs) < 0) {
      return fail("min_batch_s: expected a duration > 0 s, got " + ShortNumber(min_batch_s));
    }
    if (!(max_batch_s >= min_batch_s) || CeilSamples(max_batch_s, fs) < 0) {
      return fail("max_batch_s: expected >= min_batch_s = " + ShortNumber(min_batch_s) +
                  " s (and a sample count that fits an int), got " + ShortNumber(max_batch_s));
    }
  }
  if (settle < -1) {
    return fail("settle: expected -1 (automatic: batch / 2) or >= 0 samples, got " +
                std::to_string(settle));
  }
  std::string inner;
  if (!learning.IsValid(&inner)) return fail(inner);
  const bool limited = allocation != CancellationAllocationRule::kNone;
  if (limited && u_max.size() == 0) {
    return fail("u_max: the " + ToString(allocation) +
                " allocation needs the m = " + std::to_string(m) + " actuator limits");
  }
  if (u_max.size() != 0) {
    if (u_max.size() != m) {
      return fail("u_max: expected m = " + std::to_string(m) + " entries, got " +
                  std::to_string(u_max.size()));
    }
    for (Index a = 0; a < m; ++a) {
      if (!(u_max(a) > 0.0 && std::isfinite(u_max(a)))) {
        return fail("u_max[" + std::to_string(a + 1) + "]: expected a limit > 0, got " +
                    ShortNumber(u_max(a)));
      }
    }
  }
  if (allocation_start < 1) {
    return fail("allocation_start: expected >= 1 repetition, got " +
                std::to_string(allocation_start));
  }
  if (!(qp.tolerance > 0.0 && std::isfinite(qp.tolerance))) {
    return fail("qp.tolerance: expected > 0, got " + ShortNumber(qp.tolerance));
  }
  if (qp.max_evaluations < 1) {
    return fail("qp.max_evaluations: expected >= 1, got " + std::to_string(qp.max_evaluations));
  }
  return true;
}

struct FrequencyDomainClearBox::State {
  FrequencyDomainClearBoxOptions options;
  double fs = 0.0;
  Index f = 0, q = 0, m = 0;
  int batch = 0, settle = 0;
  long long period = 0;  // settle + batch

  std::vector<Eigen::MatrixXcd> G;       // q x m, the model
  std::vector<Eigen::MatrixXcd> L;       // m x q
  std::vector<Eigen::MatrixXcd> G_pinv;  // m x q, for the cancelling input c_i
  std::vector<IterationAnalysis> predicted;
  TonePhasorEstimator estimator;

  Eigen::MatrixXcd U;        // f x m, row i = U_i^T
  Eigen::VectorXcd rotator;  // f, e^{i w_i k} for the next sample k
  Eigen::VectorXcd step;     // f, e^{i w_i}

  long long k = 0;        // index of the sample the next Command is for
  int repetitions = 0;    // measured windows processed
  int updates = 0;        // of those, the ones that changed U
  long long clipped = 0;  // samples whose applied command differed from ours

  // Workspace, sized at construction.
  Eigen::MatrixXd window;  // batch x q
  Eigen::MatrixXcd Y;      // f x q, the last window's phasors
  Eigen::MatrixXcd D;      // q x f, column i = D_i, the disturbance estimate
  Eigen::VectorXcd y_i, d_i, e_i, c_i, du;
  Eigen::VectorXd beta, residual;  // f
  Eigen::VectorXd last_u;          // m
  PartialCancellationProblem problem;
  CancellationAllocation allocation;

  explicit State(TonePhasorEstimator e) : estimator(std::move(e)) {}
};

namespace {

// The estimator of the resolved window, its errors reported as the controller's.
TonePhasorEstimator MakeEstimator(const std::vector<double>& hz, double fs, int batch, Index q) {
  try {
    return TonePhasorEstimator(hz, fs, batch, static_cast<int>(q));
  } catch (const Error& e) {
    throw Error(e.kind(), std::string("fdcb.frequencies_hz: ") + e.what());
  }
}

}  // namespace

FrequencyDomainClearBox::FrequencyDomainClearBox(
    const std::vector<Eigen::MatrixXcd>& plant_response, double fs,
    const FrequencyDomainClearBoxOptions& options) {
  if (plant_response.empty()) {
    throw UsageError("fdcb: plant_response is empty, expected one q x m matrix per frequency");
  }
  const Index q = plant_response[0].rows(), m = plant_response[0].cols();
  std::string why;
  if (!options.IsValid(fs, m, &why)) throw UsageError(why);
  const Index f = static_cast<Index>(options.frequencies_hz.size());
  if (static_cast<Index>(plant_response.size()) != f) {
    throw UsageError("fdcb: plant_response has " + std::to_string(plant_response.size()) +
                     " matrices, expected one per frequency (f = " + std::to_string(f) + ")");
  }
  if (q < 1 || m < 1) {
    throw UsageError("fdcb: plant_response[1] is " + std::to_string(q) + " x " + std::to_string(m) +
                     ", expected q x m with q, m >= 1");
  }
  for (Index i = 0; i < f; ++i) {
    const Eigen::MatrixXcd& g = plant_response[static_cast<std::size_t>(i)];
    if (g.rows() != q || g.cols() != m) {
      throw UsageError("fdcb: plant_response[" + std::to_string(i + 1) + "] is " + ShapeText(g) +
                       ", expected " + std::to_string(q) + " x " + std::to_string(m) +
                       " like plant_response[1]");
    }
  }

  // Resolve batch and settle.
  int batch = options.batch;
  if (batch == 0) {
    const int lo =
        static_cast<int>(std::max<long long>(CeilSamples(options.min_batch_s, fs), 2 * f + 1));
    const int hi = static_cast<int>(
        std::max<long long>(CeilSamples(options.max_batch_s, fs), static_cast<long long>(lo)));
    batch = WholePeriodWindow(options.frequencies_hz, fs, lo, hi);
    if (batch == 0) batch = lo;
  }
  const int settle = options.settle == -1 ? batch / 2 : options.settle;

  s_ = std::make_unique<State>(MakeEstimator(options.frequencies_hz, fs, batch, q));
  State& s = *s_;
  s.options = options;
  s.options.batch = batch;
  s.options.settle = settle;
  s.fs = fs;
  s.f = f;
  s.q = q;
  s.m = m;
  s.batch = batch;
  s.settle = settle;
  s.period = static_cast<long long>(batch) + settle;

  for (Index i = 0; i < f; ++i) {
    const Eigen::MatrixXcd& g = plant_response[static_cast<std::size_t>(i)];
    const std::string at = "fdcb: at " + Hz(options.frequencies_hz[static_cast<std::size_t>(i)]) +
                           " (frequencies_hz[" + std::to_string(i + 1) + "]): ";
    try {
      s.L.push_back(LearningGain(g, options.learning));
      s.predicted.push_back(AnalyseIteration(g, s.L.back()));
    } catch (const Error& e) {
      throw Error(e.kind(), at + e.what());
    }
    s.G.push_back(g);
    s.G_pinv.push_back(Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXcd>(g).pseudoInverse());
  }

  s.U = Eigen::MatrixXcd::Zero(f, m);
  s.rotator = Eigen::VectorXcd::Ones(f);
  s.step.resize(f);
  for (Index i = 0; i < f; ++i) {
    s.step(i) = Rotator(options.frequencies_hz[static_cast<std::size_t>(i)], fs, 1);
  }
  s.window = Eigen::MatrixXd::Zero(batch, q);
  s.Y = Eigen::MatrixXcd::Zero(f, q);
  s.D = Eigen::MatrixXcd::Zero(q, f);
  s.y_i = Eigen::VectorXcd::Zero(q);
  s.d_i = Eigen::VectorXcd::Zero(q);
  s.e_i = Eigen::VectorXcd::Zero(q);
  s.c_i = Eigen::VectorXcd::Zero(m);
  s.du = Eigen::VectorXcd::Zero(m);
  s.beta = Eigen::VectorXd::Zero(f);
  s.residual = Eigen::VectorXd::Zero(f);
  s.last_u = Eigen::VectorXd::Zero(m);
  s.problem.D = Eigen::MatrixXd::Zero(q, f);
  s.problem.C = Eigen::MatrixXd::Zero(m, f);
  s.problem.u_max = options.u_max;
  s.allocation.alpha = Eigen::VectorXd::Ones(f);
  s.allocation.beta = Eigen::VectorXd::Zero(f);
  s.allocation.worst_case_residual = Eigen::VectorXd::Zero(q);
  s.allocation.worst_case_command = Eigen::VectorXd::Zero(m);
  s.allocation.full = true;
  s.allocation.solver = "none";
}

FrequencyDomainClearBox::~FrequencyDomainClearBox() = default;

Index FrequencyDomainClearBox::actuators() const { return s_->m; }
Index FrequencyDomainClearBox::sensors() const { return s_->q; }
Index FrequencyDomainClearBox::CoefficientCount() const { return 2 * s_->f * s_->m; }
Index FrequencyDomainClearBox::RepetitionSamples() const { return s_->period; }
int FrequencyDomainClearBox::batch() const { return s_->batch; }
int FrequencyDomainClearBox::settle() const { return s_->settle; }
bool FrequencyDomainClearBox::synchronous() const { return s_->estimator.synchronous(); }
const std::vector<Eigen::MatrixXcd>& FrequencyDomainClearBox::learning_matrices() const {
  return s_->L;
}
const std::vector<IterationAnalysis>& FrequencyDomainClearBox::predicted() const {
  return s_->predicted;
}
int FrequencyDomainClearBox::repetitions_done() const { return s_->repetitions; }
const Eigen::MatrixXcd& FrequencyDomainClearBox::phasors() const { return s_->U; }
const CancellationAllocation& FrequencyDomainClearBox::last_allocation() const {
  return s_->allocation;
}

void FrequencyDomainClearBox::SetPhasors(const Eigen::Ref<const Eigen::MatrixXcd>& U) {
  if (U.rows() != s_->f || U.cols() != s_->m) {
    throw UsageError("fdcb: SetPhasors: U is " + ShapeText(U) +
                     ", expected f x m = " + std::to_string(s_->f) + " x " + std::to_string(s_->m));
  }
  s_->U = U;
}

void FrequencyDomainClearBox::Command(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      Eigen::Ref<Eigen::VectorXd> u) {
  (void)x;
  State& s = *s_;
  assert(u.size() == s.m);
  for (Index a = 0; a < s.m; ++a) {
    double v = 0.0;
    for (Index i = 0; i < s.f; ++i) v += std::real(s.U(i, a) * s.rotator(i));
    u(a) = v;
  }
  s.last_u = u;
}

void FrequencyDomainClearBox::Observe(const Eigen::Ref<const Eigen::VectorXd>& y,
                                      const Eigen::Ref<const Eigen::VectorXd>& u_applied) {
  State& s = *s_;
  assert(y.size() == s.q && u_applied.size() == s.m);
  for (Index a = 0; a < s.m; ++a) {
    if (std::abs(u_applied(a) - s.last_u(a)) > kClipRel * std::max(1.0, std::abs(s.last_u(a)))) {
      ++s.clipped;
      break;
    }
  }
  const long long position = s.k % s.period;
  if (position >= s.settle) s.window.row(static_cast<Index>(position - s.settle)) = y.transpose();
  ++s.k;
  for (Index i = 0; i < s.f; ++i) s.rotator(i) *= s.step(i);
  if (position == s.period - 1) {
    Update(s.window, s.k - s.batch);
    // Re-anchor the rotators once per repetition: the products drift by ~1e-16 per sample.
    for (Index i = 0; i < s.f; ++i) {
      s.rotator(i) = Rotator(s.options.frequencies_hz[static_cast<std::size_t>(i)], s.fs, s.k);
    }
  }
}

void FrequencyDomainClearBox::Update(const Eigen::Ref<const Eigen::MatrixXd>& window,
                                     long long k0) {
  State& s = *s_;
  if (window.rows() != s.batch || window.cols() != s.q) {
    throw UsageError("fdcb: Update: the window is " + ShapeText(window) +
                     ", expected batch x q = " + std::to_string(s.batch) + " x " +
                     std::to_string(s.q));
  }
  s.estimator.Estimate(window, k0, s.Y);
  ++s.repetitions;

  // D_i = Y_i - G_i U_i, and the allocation problem's amplitudes (eqs. 35-37).
  for (Index i = 0; i < s.f; ++i) {
    s.y_i = s.Y.row(i).transpose();
    s.residual(i) = s.y_i.norm();
    s.d_i.noalias() = s.y_i - s.G[i].lazyProduct(s.U.row(i).transpose());
    s.D.col(i) = s.d_i;
    s.c_i.noalias() = s.G_pinv[i].lazyProduct(s.d_i);
    s.problem.D.col(i) = s.d_i.cwiseAbs();
    s.problem.C.col(i) = s.c_i.cwiseAbs();
  }
  if (frozen_) return;

  const bool limited = s.options.allocation != CancellationAllocationRule::kNone;
  if (limited) {
    if (s.repetitions < s.options.allocation_start) return;  // hold U until the allocation starts
    // The one allocating step (once per repetition): the QP / yes-no solve and its result.
    s.allocation = s.options.allocation == CancellationAllocationRule::kQp
                       ? AllocateByQp(s.problem, s.options.qp)
                       : AllocateYesNo(s.problem);
    s.beta = s.allocation.beta;
  } else {
    // kNone: cancel everything; record what that needs (C 1) for Describe and the replay.
    s.allocation.worst_case_command = s.problem.C.rowwise().sum();
  }

  // Eq. (24) with Y_d,i = beta_i D_i (eq. 25: E = Y_d - Y).
  for (Index i = 0; i < s.f; ++i) {
    s.e_i = s.beta(i) * s.D.col(i) - s.Y.row(i).transpose();
    s.du.noalias() = s.L[i].lazyProduct(s.e_i);
    s.U.row(i) += s.du.transpose();
  }
  ++s.updates;
}

void FrequencyDomainClearBox::Coefficients(Eigen::Ref<Eigen::VectorXd> out) const {
  const State& s = *s_;
  assert(out.size() == CoefficientCount());
  Index n = 0;
  for (Index i = 0; i < s.f; ++i) {
    for (Index a = 0; a < s.m; ++a) {
      out(n++) = s.U(i, a).real();
      out(n++) = s.U(i, a).imag();
    }
  }
}

std::vector<std::string> FrequencyDomainClearBox::TrackedNames() const {
  std::vector<std::string> names = {"repetition"};
  for (double f : s_->options.frequencies_hz) {
    names.push_back("alpha_" + ShortNumber(f) + "hz");
    names.push_back("residual_" + ShortNumber(f) + "hz");
  }
  return names;
}

void FrequencyDomainClearBox::Tracked(Eigen::Ref<Eigen::VectorXd> out) const {
  const State& s = *s_;
  assert(out.size() == 1 + 2 * s.f);
  out(0) = s.repetitions;
  for (Index i = 0; i < s.f; ++i) {
    out(1 + 2 * i) = 1.0 - s.beta(i);
    out(2 + 2 * i) = s.residual(i);
  }
}

bool FrequencyDomainClearBox::Healthy(std::string* why) const {
  const State& s = *s_;
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = "fdcb: " + m;
    return false;
  };
  for (Index i = 0; i < s.f; ++i) {
    const std::string at = Hz(s.options.frequencies_hz[static_cast<std::size_t>(i)]);
    for (Index a = 0; a < s.m; ++a) {
      if (!std::isfinite(s.U(i, a).real()) || !std::isfinite(s.U(i, a).imag())) {
        return fail("the control phasor at " + at + ", actuator " + std::to_string(a + 1) +
                    " is not finite");
      }
    }
    if (!std::isfinite(s.residual(i))) {
      return fail("the measured error phasor at " + at + " is not finite (after repetition " +
                  std::to_string(s.repetitions) + ")");
    }
  }
  for (Index a = 0; a < s.m; ++a) {
    if (!std::isfinite(s.last_u(a))) {
      return fail("the command to actuator " + std::to_string(a + 1) + " is not finite");
    }
  }
  return true;
}

std::string FrequencyDomainClearBox::Describe() const {
  const State& s = *s_;
  const FrequencyDomainClearBoxOptions& o = s.options;
  std::ostringstream out;
  out << "frequency-domain clear box (Agrawal & Chen 2004, sec. 3.3): q = " << s.q
      << " sensors, m = " << s.m << " actuators, f = " << s.f << " frequencies, "
      << CoefficientCount() << " coefficients\n";
  out << "  frequencies (Hz):";
  for (double f : o.frequencies_hz) out << " " << ShortNumber(f);
  out << "\n  repetition: settle " << s.settle << " + batch " << s.batch << " = " << s.period
      << " samples (" << ShortNumber(static_cast<double>(s.period) / s.fs) << " s); phasors by "
      << (synchronous() ? "FFT bins (whole periods in the batch)"
                        : "joint least-squares fit (the batch is not whole periods)")
      << "\n";
  out << "  learning: law " << ToString(o.learning.law) << ", gamma "
      << ShortNumber(o.learning.gain) << ", g0 " << ShortNumber(o.learning.magnitude_floor)
      << "; predicted contraction per repetition (spectral radius of I - G L):";
  for (Index i = 0; i < s.f; ++i) {
    out << " " << ShortNumber(s.predicted[static_cast<std::size_t>(i)].spectral_radius, 4);
  }
  out << "\n  allocation: " << ToString(o.allocation);
  if (o.u_max.size() > 0) {
    out << ", u_max";
    for (Index a = 0; a < o.u_max.size(); ++a) out << " " << ShortNumber(o.u_max(a));
  }
  if (o.allocation != CancellationAllocationRule::kNone) {
    out << ", from repetition " << o.allocation_start << "; last alpha";
    for (Index i = 0; i < s.f; ++i) out << " " << ShortNumber(1.0 - s.beta(i), 4);
    out << " (" << s.allocation.solver << ")";
  }
  out << "\n  repetitions: " << s.repetitions << " measured, " << s.updates << " updates, "
      << s.clipped << " samples clipped by the actuator limits";
  return out.str();
}

}  // namespace vibiso
