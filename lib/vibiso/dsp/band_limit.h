// Zero-phase Butterworth band limiting: the band over which `vibiso replay` reports broadband
// attenuation and convergence (replay/metrics.h, AttenuationOptions::band_*), and the high-pass
// of `identify --highpass` (dsp/highpass.h, order 2).
//
// An order-n Butterworth high-pass at lo_hz and/or low-pass at hi_hz (n even), each a cascade of
// n / 2 second-order sections from the bilinear transform with pre-warping, K = tan(pi fc / fs),
// section k = 1 .. n/2 with Q_k = 1 / (2 cos(pi (2k - 1) / (2n))):
//   high-pass  b = [1, -2, 1] / d,        low-pass  b = K^2 [1, 2, 1] / d,
//   a = [1, 2 (K^2 - 1) / d, (1 - K / Q_k + K^2) / d],   d = 1 + K / Q_k + K^2,
// run forward and then backward over each channel (filtfilt). The result has zero phase and the
// squared magnitude of one pass, for the high-pass
//   |H(f)|^2 = 1 / (1 + (tan(pi lo / fs) / tan(pi f / fs))^(2n))      (-6 dB at lo),
// and the low-pass likewise with the ratio inverted. With n = 8 the band edge is sharp (-0.5 dB
// at 1.2 lo, -96 dB at lo / 2) while the impulse response still dies out within a few periods of
// lo: unlike a DFT brick wall, whose 1/t tails carry an edge discontinuity (an offset or
// low-frequency content at the record's ends) across the whole record. Edges: each channel's
// least-squares line is taken out (the high-pass removes it exactly; a low-pass alone adds it
// back), the rest is extended at both ends by its mirror image over 4 periods of the slowest
// edge (r(-i) = r(i)), and each section starts from its steady state for a constant equal to the
// extended channel's first (last) sample: a record that starts on an offset, a drift or in the
// middle of a tone gets no start-up or end transient from the filter.
//
// Cost: per section 5 multiply-adds per sample per pass; one scratch vector of N + 8 fs / fc.
#pragma once

#include <Eigen/Core>

namespace vibiso {

// Filters every column of x (N x c, rows are samples at fs Hz) in place. lo_hz <= 0: no
// high-pass; hi_hz <= 0 or >= fs / 2: no low-pass; otherwise 0 < lo_hz < hi_hz < fs / 2.
// order: even, 2 .. 16. UsageError naming `option` otherwise. N = 0 leaves x as is.
void ButterworthZeroPhase(double lo_hz, double hi_hz, double fs, int order,
                          Eigen::Ref<Eigen::MatrixXd> x, const char* option);

// |H(f)|^2 of ButterworthZeroPhase at f Hz (0 <= f <= fs / 2), away from the record's edges.
double ButterworthZeroPhaseGain(double lo_hz, double hi_hz, double fs, int order, double f_hz);

}  // namespace vibiso
