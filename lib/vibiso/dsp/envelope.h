// Band-pass filtering and the Hilbert envelope in the frequency domain, for envelope analysis of
// impacts that excite a resonance (rolling-bearing faults: Randall & Antoni 2011, "Rolling
// element bearing diagnostics - a tutorial", MSSP 25, sec. 3.1).
//
// Both work on the whole record of N samples at once, through one N-point real FFT per channel
// (dsp/real_fft.h, plans made once per call and reused for every channel):
//   X(j) = sum_k x(k) e^{-i 2 pi j k / N},  f_j = j fs / N,  j = 0 .. N/2.
// Band-pass: X_bp(j) = X(j) for lo <= f_j <= hi, else 0 (an ideal, zero-phase brick-wall filter
// of the periodic extension of the record; its ringing is confined to the record's ends and to
// ~N / (number of kept bins) samples around sharp transients).
// Analytic signal z = x_bp + i H{x_bp} (Marple 1999, "Computing the discrete-time analytic
// signal via FFT", IEEE TSP 47(9)): H{x} has the spectrum -i X(j) for 0 < j < N/2 and 0 at
// j = 0 and (N even) j = N/2, so with the band inside (0, fs/2) both parts are inverse real FFTs:
//   x_bp = IFFT(X_bp),  H{x_bp} = IFFT(-i X_bp),  envelope e(k) = |z(k)| = sqrt(x_bp^2 + H^2).
// For x(k) = (1 + m cos(2 pi fm k / fs)) cos(2 pi fc k / fs) with the band holding fc +- fm and
// fm < fc, e(k) = 1 + m cos(2 pi fm k / fs) exactly when the three tones fall on bins.
#pragma once

#include <Eigen/Core>

namespace vibiso {

// The columns of x (N x c, N >= 2) band-passed to [lo_hz, hi_hz] (0 <= lo_hz < hi_hz <= fs/2,
// fs > 0 Hz). Throws UsageError for a bad band or fs, InputError for N < 2 or a non-finite value.
Eigen::MatrixXd BandPass(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, double lo_hz,
                         double hi_hz);

// The Hilbert envelope |x_bp + i H{x_bp}| (N x c) of the columns of x band-passed to
// [lo_hz, hi_hz], 0 < lo_hz < hi_hz < fs/2 (strictly inside, so that the band holds neither DC
// nor the Nyquist bin, where the analytic signal is not defined by the two real inverses above).
// The envelope keeps its mean (callers searching it for lines remove it). Same errors as
// BandPass.
Eigen::MatrixXd BandEnvelope(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, double lo_hz,
                             double hi_hz);

}  // namespace vibiso
