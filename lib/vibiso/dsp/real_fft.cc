#include "vibiso/dsp/real_fft.h"

#include <cassert>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/dsp/fftw_handle.h"

namespace vibiso {

using dsp_internal::FftwArray;
using dsp_internal::Plan;

struct RealFft::Impl {
  Impl(int n_, int channels_)
      : n(n_),
        bins(n_ / 2 + 1),
        channels(channels_),
        time(static_cast<std::size_t>(n_)),
        freq(static_cast<std::size_t>(n_ / 2 + 1)),
        forward(dsp_internal::PlanR2c(n_, time.data(), freq.data())),
        inverse(dsp_internal::PlanC2r(n_, freq.data(), time.data())) {}

  int n, bins, channels;
  FftwArray<double> time;
  FftwArray<fftw_complex> freq;
  Plan forward, inverse;
};

RealFft::RealFft(int length, int channels) {
  if (length < 1) {
    throw UsageError("real FFT length: expected n >= 1 samples, got " + std::to_string(length));
  }
  if (channels < 1) {
    throw UsageError("real FFT channels: expected >= 1 columns, got " + std::to_string(channels));
  }
  impl_ = std::make_unique<Impl>(length, channels);
}

RealFft::~RealFft() = default;
RealFft::RealFft(RealFft&&) noexcept = default;
RealFft& RealFft::operator=(RealFft&&) noexcept = default;

int RealFft::length() const { return impl_->n; }
int RealFft::bins() const { return impl_->bins; }
int RealFft::channels() const { return impl_->channels; }

void RealFft::Forward(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXcd> X) {
  Impl& s = *impl_;
  assert(x.rows() == s.n && x.cols() == s.channels);
  assert(X.rows() == s.bins && X.cols() == s.channels);
  for (int c = 0; c < s.channels; ++c) {
    for (int t = 0; t < s.n; ++t) s.time[t] = x(t, c);
    fftw_execute(s.forward.get());
    for (int k = 0; k < s.bins; ++k) X(k, c) = dsp_internal::ToComplex(s.freq[k]);
  }
}

void RealFft::Inverse(const Eigen::Ref<const Eigen::MatrixXcd>& X, Eigen::Ref<Eigen::MatrixXd> x) {
  Impl& s = *impl_;
  assert(X.rows() == s.bins && X.cols() == s.channels);
  assert(x.rows() == s.n && x.cols() == s.channels);
  const double scale = 1.0 / s.n;
  for (int c = 0; c < s.channels; ++c) {
    // c2r destroys its input, so the bins are copied in on every call.
    for (int k = 0; k < s.bins; ++k) {
      s.freq[k][0] = X(k, c).real();
      s.freq[k][1] = X(k, c).imag();
    }
    s.freq[0][1] = 0.0;
    if (s.n % 2 == 0) s.freq[s.bins - 1][1] = 0.0;
    fftw_execute(s.inverse.get());
    for (int t = 0; t < s.n; ++t) x(t, c) = s.time[t] * scale;
  }
}

}  // namespace vibiso
