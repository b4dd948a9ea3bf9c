#include "vibiso/dsp/tone_phasor.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <string>
#include <utility>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/fftw_handle.h"

namespace vibiso {
namespace {

using dsp_internal::FftwArray;
using Eigen::Index;

constexpr double kTwoPi = 6.28318530717958647692;
// Largest condition number of the joint-fit basis accepted: beyond it the tones cannot be told
// apart over the window (1e8 leaves ~8 good digits of a phasor in double precision).
constexpr double kMaxBasisCondition = 1e8;

void CheckFrequencies(const std::vector<double>& frequencies_hz, double fs,
                      const std::string& what) {
  if (!(fs > 0.0 && std::isfinite(fs))) {
    throw UsageError(what + ": fs must be > 0 Hz and finite, got " + ShortNumber(fs));
  }
  for (std::size_t i = 0; i < frequencies_hz.size(); ++i) {
    const double f = frequencies_hz[i];
    if (!(f > 0.0 && f < fs / 2.0)) {
      throw UsageError(what + ": frequencies_hz[" + std::to_string(i + 1) +
                       "]: expected 0 < f < fs / 2 = " + ShortNumber(fs / 2.0) + " Hz, got " +
                       ShortNumber(f));
    }
  }
}

// The DFT bin of every tone for a window of n samples, when each f n / fs is within tolerance of
// an integer strictly between 0 and n / 2 and no two tones share a bin; else empty.
std::vector<Index> SynchronousBins(const std::vector<double>& frequencies_hz, double fs, Index n,
                                   double tolerance) {
  std::vector<Index> bins;
  for (double f : frequencies_hz) {
    const double cycles = f * static_cast<double>(n) / fs;
    const double nearest = std::round(cycles);
    if (!(std::abs(cycles - nearest) <= tolerance)) return {};
    const Index k = static_cast<Index>(nearest);
    if (k < 1 || 2 * k >= n) return {};
    if (std::find(bins.begin(), bins.end(), k) != bins.end()) return {};
    bins.push_back(k);
  }
  return bins;
}

// e^{-i w k0} with w = 2 pi f / fs, the phase reduced in whole cycles first so that a large k0
// (hours of samples) loses no accuracy to the size of w k0.
std::complex<double> PhaseReference(double f, double fs, long long k0) {
  const long double cycles =
      static_cast<long double>(f) / static_cast<long double>(fs) * static_cast<long double>(k0);
  const long double fraction = cycles - std::floor(cycles);
  return std::polar(1.0, -kTwoPi * static_cast<double>(fraction));
}

}  // namespace

int WholePeriodWindow(const std::vector<double>& frequencies_hz, double fs, int min_samples,
                      int max_samples, double tolerance) {
  CheckFrequencies(frequencies_hz, fs, "WholePeriodWindow");
  if (min_samples < 1 || max_samples < min_samples) {
    throw UsageError("WholePeriodWindow: expected 1 <= min_samples <= max_samples, got [" +
                     std::to_string(min_samples) + ", " + std::to_string(max_samples) + "]");
  }
  if (!(tolerance >= 0.0 && tolerance < 0.5)) {
    throw UsageError("WholePeriodWindow: tolerance must be in [0, 0.5) cycles, got " +
                     ShortNumber(tolerance));
  }
  for (int n = min_samples; n <= max_samples; ++n) {
    bool whole = true;
    for (double f : frequencies_hz) {
      const double cycles = f * static_cast<double>(n) / fs;
      const double nearest = std::round(cycles);
      // 0 < k < n / 2: a tone on bin 0 or the Nyquist bin has no separable phase.
      if (!(std::abs(cycles - nearest) <= tolerance) || nearest < 1.0 ||
          2.0 * nearest >= static_cast<double>(n)) {
        whole = false;
        break;
      }
    }
    if (whole) return n;
  }
  return 0;
}

struct TonePhasorEstimator::Impl {
  std::vector<double> frequencies_hz;
  double fs = 0.0;
  Index n = 0;
  Index channels = 0;
  Index tones = 0;

  // FFT path.
  std::vector<Index> bins;  // empty: joint-fit path
  std::unique_ptr<FftwArray<double>> in;
  std::unique_ptr<FftwArray<fftw_complex>> out;
  dsp_internal::Plan plan;

  // Joint-fit path: basis Phi (n x p, p = 2 f + 1) = Q R, Q n x p with orthonormal columns.
  // Columns 2i, 2i+1: cos(w_i n), sin(w_i n); column 2f: 1.
  Eigen::MatrixXd q;
  Eigen::MatrixXd r;
  Eigen::MatrixXd coef;  // p x channels workspace
};

TonePhasorEstimator::TonePhasorEstimator(std::vector<double> frequencies_hz, double fs, int window,
                                         int channels, double sync_tolerance)
    : impl_(std::make_unique<Impl>()) {
  const std::string what = "TonePhasorEstimator";
  if (frequencies_hz.empty()) throw UsageError(what + ": frequencies_hz: expected >= 1 tone");
  CheckFrequencies(frequencies_hz, fs, what);
  const Index f = static_cast<Index>(frequencies_hz.size());
  for (Index i = 0; i < f; ++i) {
    for (Index j = 0; j < i; ++j) {
      if (frequencies_hz[i] == frequencies_hz[j]) {
        throw UsageError(what + ": frequencies_hz[" + std::to_string(i + 1) +
                         "] = " + ShortNumber(frequencies_hz[i]) + " Hz repeats frequencies_hz[" +
                         std::to_string(j + 1) + "]; the tones must be distinct");
      }
    }
  }
  if (window < 2 * f + 1) {
    throw UsageError(what + ": window: expected >= 2 f + 1 = " + std::to_string(2 * f + 1) +
                     " samples for f = " + std::to_string(f) + " tones, got " +
                     std::to_string(window));
  }
  if (channels < 1) {
    throw UsageError(what + ": channels: expected >= 1, got " + std::to_string(channels));
  }
  if (!(sync_tolerance >= 0.0 && sync_tolerance < 0.5)) {
    throw UsageError(what + ": sync_tolerance must be in [0, 0.5) cycles, got " +
                     ShortNumber(sync_tolerance));
  }

  Impl& s = *impl_;
  s.frequencies_hz = std::move(frequencies_hz);
  s.fs = fs;
  s.n = window;
  s.channels = channels;
  s.tones = f;
  s.bins = SynchronousBins(s.frequencies_hz, fs, s.n, sync_tolerance);
  s.coef.resize(2 * f + 1, channels);

  if (!s.bins.empty()) {
    s.in = std::make_unique<FftwArray<double>>(static_cast<std::size_t>(s.n));
    s.out = std::make_unique<FftwArray<fftw_complex>>(static_cast<std::size_t>(s.n / 2 + 1));
    s.plan = dsp_internal::PlanR2c(static_cast<int>(s.n), s.in->data(), s.out->data());
    return;
  }

  const Index p = 2 * f + 1;
  Eigen::MatrixXd phi(s.n, p);
  for (Index i = 0; i < f; ++i) {
    const double w = kTwoPi * s.frequencies_hz[static_cast<std::size_t>(i)] / fs;
    for (Index k = 0; k < s.n; ++k) {
      phi(k, 2 * i) = std::cos(w * static_cast<double>(k));
      phi(k, 2 * i + 1) = std::sin(w * static_cast<double>(k));
    }
  }
  phi.col(2 * f).setOnes();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(phi);
  s.r = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  s.q = qr.householderQ() * Eigen::MatrixXd::Identity(s.n, p);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(s.r);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double condition = sv(p - 1) > 0.0 ? sv(0) / sv(p - 1) : INFINITY;
  if (!(condition <= kMaxBasisCondition)) {
    // Name the pair closest together (or the tone closest to 0 or fs / 2, whose sine column
    // vanishes), relative to the window's resolution fs / N.
    double closest = INFINITY;
    std::string culprit;
    for (Index i = 0; i < f; ++i) {
      const double fi = s.frequencies_hz[static_cast<std::size_t>(i)];
      const double edge = std::min(fi, fs / 2.0 - fi) * 2.0;
      if (edge < closest) {
        closest = edge;
        culprit = "frequencies_hz[" + std::to_string(i + 1) + "] = " + ShortNumber(fi) +
                  " Hz is too close to 0 or fs / 2";
      }
      for (Index j = 0; j < i; ++j) {
        const double gap = std::abs(fi - s.frequencies_hz[static_cast<std::size_t>(j)]);
        if (gap < closest) {
          closest = gap;
          culprit = "frequencies_hz[" + std::to_string(j + 1) + "] and [" + std::to_string(i + 1) +
                    "] are " + ShortNumber(gap) + " Hz apart";
        }
      }
    }
    throw UsageError(
        what + ": " + culprit + ": over window = " + std::to_string(window) +
        " samples (resolution fs / N = " + ShortNumber(fs / static_cast<double>(window)) +
        " Hz) the joint fit's basis has condition number " + ShortNumber(condition) + " > " +
        ShortNumber(kMaxBasisCondition) + "; use a longer window");
  }
}

TonePhasorEstimator::~TonePhasorEstimator() = default;
TonePhasorEstimator::TonePhasorEstimator(TonePhasorEstimator&&) noexcept = default;
TonePhasorEstimator& TonePhasorEstimator::operator=(TonePhasorEstimator&&) noexcept = default;

bool TonePhasorEstimator::synchronous() const { return !impl_->bins.empty(); }
int TonePhasorEstimator::window() const { return static_cast<int>(impl_->n); }
int TonePhasorEstimator::channels() const { return static_cast<int>(impl_->channels); }
const std::vector<double>& TonePhasorEstimator::frequencies_hz() const {
  return impl_->frequencies_hz;
}

void TonePhasorEstimator::Estimate(const Eigen::Ref<const Eigen::MatrixXd>& x, long long k0,
                                   Eigen::Ref<Eigen::MatrixXcd> out) {
  Impl& s = *impl_;
  if (x.rows() != s.n || x.cols() != s.channels) {
    throw UsageError("TonePhasorEstimator::Estimate: x is " + ShapeText(x) +
                     ", expected window x channels = " + std::to_string(s.n) + " x " +
                     std::to_string(s.channels));
  }
  if (out.rows() != s.tones || out.cols() != s.channels) {
    throw UsageError("TonePhasorEstimator::Estimate: out is " + ShapeText(out) +
                     ", expected tones x channels = " + std::to_string(s.tones) + " x " +
                     std::to_string(s.channels));
  }
  if (!s.bins.empty()) {
    const double two_over_n = 2.0 / static_cast<double>(s.n);
    for (Index c = 0; c < s.channels; ++c) {
      double* in = s.in->data();
      for (Index k = 0; k < s.n; ++k) in[k] = x(k, c);
      fftw_execute_dft_r2c(s.plan.get(), s.in->data(), s.out->data());
      for (Index i = 0; i < s.tones; ++i) {
        const std::complex<double> bin =
            dsp_internal::ToComplex((*s.out)[static_cast<std::size_t>(s.bins[i])]);
        out(i, c) = two_over_n * bin *
                    PhaseReference(s.frequencies_hz[static_cast<std::size_t>(i)], s.fs, k0);
      }
    }
    return;
  }

  // coef = R^-1 Q^T x: the dot products column by column and the back substitution by hand, so
  // that no Eigen product allocates its blocking workspace.
  const Index p = s.q.cols();
  for (Index c = 0; c < s.channels; ++c) {
    for (Index j = 0; j < p; ++j) s.coef(j, c) = s.q.col(j).dot(x.col(c));
    for (Index j = p - 1; j >= 0; --j) {
      double v = s.coef(j, c);
      for (Index l = j + 1; l < p; ++l) v -= s.r(j, l) * s.coef(l, c);
      s.coef(j, c) = v / s.r(j, j);
    }
  }
  // x(k0 + n) = a cos(w n) + b sin(w n) = Re((a - i b) e^{i w n}).
  for (Index i = 0; i < s.tones; ++i) {
    const std::complex<double> ref =
        PhaseReference(s.frequencies_hz[static_cast<std::size_t>(i)], s.fs, k0);
    for (Index c = 0; c < s.channels; ++c) {
      out(i, c) = std::complex<double>(s.coef(2 * i, c), -s.coef(2 * i + 1, c)) * ref;
    }
  }
}

}  // namespace vibiso
