// Zero-phase high-pass filtering of a record before identification (`identify --highpass HZ`).
//
// A second-order Butterworth section from the bilinear transform, with K = tan(pi fc / fs):
//   b = [1, -2, 1] / d,   a = [1, 2 (K^2 - 1) / d, (1 - sqrt(2) K + K^2) / d],
//   d = 1 + sqrt(2) K + K^2,
// run forward and then backward over each channel (filtfilt). The result has zero phase and the
// squared magnitude of one pass,
//   |H(f)|^2 = 1 / (1 + (K / tan(pi f / fs))^4)        (-6 dB at fc, 4 zeros at DC),
// so offsets, drift (a ramp) and slow disturbances below fc are removed. Applied identically to
// every input and output channel it leaves the input-output relation of a linear plant
// unchanged: filtering commutes with the plant. Each pass starts from the section's steady
// state for a constant equal to the channel's first (last) sample, so a record that starts on an
// offset has no start-up transient.
#pragma once

#include <Eigen/Core>

namespace vibiso {

// Filters every column of x (N x c, rows are samples at fs Hz) in place; 0 < fc_hz < fs / 2
// (UsageError otherwise, naming --highpass). N = 0 leaves x as is.
void HighPassZeroPhase(double fc_hz, double fs, Eigen::Ref<Eigen::MatrixXd> x);

// |H(f)|^2 of the filter above at f Hz (0 <= f <= fs / 2): the magnitude HighPassZeroPhase
// applies to a sinusoid far from the record's edges.
double HighPassGain(double fc_hz, double fs, double f_hz);

}  // namespace vibiso
