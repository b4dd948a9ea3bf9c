// Complex amplitudes (phasors) of known tones over a window of N samples: the error analysis of
// the frequency-domain clear box (Agrawal & Chen 2004, sec. 3.3) and of the repetition metrics.
//
// For channel c, the window holds x(k0 + n), n = 0 .. N-1, modelled as
//   x(k) = sum_i Re(a_i e^{i w_i k}) + residual,   w_i = 2 pi f_i / fs   (rad/sample)
// with a_i the phasor of tone i referred to absolute sample 0 (so phasors from different windows
// of one record compare directly: a constant tone gives the same a_i in every window).
//
// Synchronous windows (every f_i N / fs within sync_tolerance of an integer k_i with
// 0 < k_i < N / 2): a_i = (2 / N) X(k_i) e^{-i w_i k0}, X the window's DFT (FFTW r2c, one plan
// made at construction and reused). Tones on distinct bins do not leak into each other.
// Otherwise (the leakage / non-synchronous sampling case the paper names): the joint
// least-squares fit of all tones plus a constant at the exact frequencies, by a QR factorisation
// of the N x (2 f + 1) basis made at construction and reused; exact for steady tones at those
// frequencies whatever N, with the tones' mutual leakage removed by the joint fit. The fit is
// refused (UsageError naming the tones) when its basis has a condition number above 1e8, i.e.
// tones far closer than the resolution fs / N, or one within ~1e-8 fs / N of 0 or fs / 2; noise
// is amplified by up to that condition number, so well-separated tones (>~ fs / N) are advised.
//
// Estimate does not allocate. Non-finite samples are not checked: they give non-finite phasors.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace vibiso {

// Smallest N in [min_samples, max_samples] such that every f_i N / fs is within tolerance
// (absolute, in cycles) of an integer and 0 < f_i N / fs < N / 2; 0 when there is none.
// UsageError for f_i outside (0, fs / 2), fs <= 0 or an empty range.
int WholePeriodWindow(const std::vector<double>& frequencies_hz, double fs, int min_samples,
                      int max_samples, double tolerance = 1e-6);

class TonePhasorEstimator {
 public:
  // f tones (each in (0, fs / 2), distinct), fs Hz, window N >= 2 f + 1 samples, `channels`
  // columns. UsageError otherwise, naming the entry.
  TonePhasorEstimator(std::vector<double> frequencies_hz, double fs, int window, int channels,
                      double sync_tolerance = 1e-6);
  ~TonePhasorEstimator();
  TonePhasorEstimator(TonePhasorEstimator&&) noexcept;
  TonePhasorEstimator& operator=(TonePhasorEstimator&&) noexcept;

  bool synchronous() const;  // the FFT-bin path is used
  int window() const;
  int channels() const;
  const std::vector<double>& frequencies_hz() const;

  // x: N x channels (the window), k0: absolute index of its first sample (any sign); out:
  // f x channels, row i = tone i. UsageError for other shapes.
  void Estimate(const Eigen::Ref<const Eigen::MatrixXd>& x, long long k0,
                Eigen::Ref<Eigen::MatrixXcd> out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vibiso
