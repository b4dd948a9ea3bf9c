// Welch-averaged auto and cross spectral densities (one-sided), the basis of the FRF estimate.
//
// The record (N samples at fs Hz) is cut into K segments of L samples, successive segments
// starting D = max(1, L - round(overlap L)) samples apart (K = 1 + floor((N - L) / D); the tail
// that does not fill a segment is left out). Each segment is optionally mean-removed, multiplied by
// the window w and transformed (FFTW r2c, one plan reused for every segment and channel):
//   X_c(f_j) = sum_n w(n) x_c(n) e^{-i 2 pi j n / L},   f_j = j fs / L,  j = 0 .. L/2.
// The one-sided cross spectral density of channels a and b is
//   S_ab(f_j) = s_j / (fs sum_n w(n)^2) * (1/K) sum_segments conj(X_a(f_j)) X_b(f_j)
// with s_j = 1 at j = 0 and (L even) at j = L/2, else 2, in unit_a unit_b / Hz, so that
// sum_j S_aa(f_j) fs / L equals the mean square of the (windowed-power-normalised) signal
// (Parseval). Same conventions as scipy.signal.csd(x_a, x_b, fs, window, nperseg=L,
// noverlap=L-D, detrend='constant' or False, scaling='density'); note scipy's csd(x, y) is
// conj(X) Y as here.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vibiso/dsp/window.h"

namespace vibiso {

struct WelchOptions {
  // Segment length L in samples, >= 2 (and <= N); 0 = the largest power of two <= N / 8 (at
  // least 8 averages at 50 % overlap), but at least 16 samples.
  Eigen::Index segment_length = 0;
  // Fraction of a segment shared with the next one, [0, 1). 0.5 is the usual choice for Hann.
  double overlap = 0.5;
  WindowKind window = WindowKind::kHann;
  // Remove each segment's mean before windowing (scipy detrend='constant').
  bool remove_mean = true;

  // Resolved segment length for N samples (applies the 0 = automatic rule). Throws UsageError
  // (naming the option) for a bad overlap or a length < 2 or > N, InputError when N is too short
  // for the automatic rule (N < 16).
  Eigen::Index SegmentLengthFor(Eigen::Index samples) const;
  // D = L - round(overlap L), at least 1: the hop between segment starts for length L.
  Eigen::Index SegmentStepFor(Eigen::Index length) const;
  // K = 1 + floor((N - L) / D), the number of averages for N samples (same checks as above).
  Eigen::Index SegmentsFor(Eigen::Index samples) const;
};

// Spectral matrix of several channels: S[j] is channels x channels, Hermitian, at frequency[j].
struct CrossSpectra {
  Eigen::VectorXd frequency_hz;          // L/2 + 1 values, 0 .. fs/2
  std::vector<Eigen::MatrixXcd> matrix;  // S_ab(f_j) = matrix[j](a, b), unit_a unit_b / Hz
  Eigen::Index segment_length = 0;
  Eigen::Index segments = 0;  // K, the number of averages
  double fs = 0.0;
};

// Full cross-spectral matrix of the columns of x (N x c) sampled at fs > 0 Hz. Throws UsageError
// for bad options and InputError when fs <= 0, N is too short, c == 0 or a value is not finite.
//
// Cost: K c real FFTs of length L (one FFTW_ESTIMATE plan, reused) and K (L/2) c^2 / 2 complex
// multiply-adds for the accumulation (symmetric rank-B updates over batches of B segments);
// memory O(L c^2 + 4 MB), independent of N: segments are accumulated, not stored. About 0.2 s
// of one core for N = 1e6, c = 12, L = 4096 (K = 487).
CrossSpectra WelchCrossSpectra(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs,
                               const WelchOptions& options);

// The same for the channels [a b] (N x (ca + cb), a's columns first) without copying them side
// by side; either block may have no columns, not both. a_label and b_label name the blocks in
// error messages ("u column 2 has a non-finite value at sample 17").
CrossSpectra WelchCrossSpectra(const Eigen::Ref<const Eigen::MatrixXd>& a,
                               const Eigen::Ref<const Eigen::MatrixXd>& b, double fs,
                               const WelchOptions& options, const std::string& a_label = "a",
                               const std::string& b_label = "b");

}  // namespace vibiso
