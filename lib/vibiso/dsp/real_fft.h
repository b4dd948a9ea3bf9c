// Real-to-complex and complex-to-real DFTs of one length over several columns, with the FFTW
// plans made once at construction (FFTW stays PRIVATE to the dsp module: this class is how the
// modules above it get a planned FFT). Used by the batch form of the adjoint repetitive
// controller (control/batch/adjoint_rc.h), once per period.
//
//   Forward:  X(k, c) = sum_{t=0..n-1} x(t, c) e^{-i 2 pi k t / n},        k = 0 .. n/2
//   Inverse:  x(t, c) = (1/n) sum_{k=0..n-1} X(k, c) e^{+i 2 pi k t / n},  with X(n-k) = conj X(k)
// so Inverse(Forward(x)) = x to rounding. Inverse takes the n/2 + 1 non-negative bins; the
// imaginary parts of bin 0 and (n even) bin n/2 are ignored, as for any real sequence's DFT.
//
// Columns are transformed one after the other through one planned buffer (copy in, execute,
// copy out), so any Eigen layout is accepted. Forward and Inverse do not allocate.
// Not thread-safe per object (the buffers are shared); separate objects may run concurrently.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace vibiso {

class RealFft {
 public:
  // length n >= 1 samples, channels >= 1 columns. UsageError otherwise.
  RealFft(int length, int channels);
  ~RealFft();
  RealFft(RealFft&&) noexcept;
  RealFft& operator=(RealFft&&) noexcept;

  int length() const;    // n
  int bins() const;      // n / 2 + 1
  int channels() const;  // columns

  // x: n x channels -> X: bins x channels (asserted shapes).
  void Forward(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXcd> X);
  // X: bins x channels -> x: n x channels, normalised (the inverse of Forward).
  void Inverse(const Eigen::Ref<const Eigen::MatrixXcd>& X, Eigen::Ref<Eigen::MatrixXd> x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vibiso
