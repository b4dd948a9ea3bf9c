#include "vibiso/dsp/highpass.h"

#include <string>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/band_limit.h"

namespace vibiso {
namespace {

void CheckCutOff(double fc_hz, double fs) {
  if (!(fs > 0.0) || !(fc_hz > 0.0 && fc_hz < 0.5 * fs)) {
    throw UsageError("--highpass: expected a cut-off in (0, fs/2) = (0, " + ShortNumber(0.5 * fs) +
                     ") Hz, got " + ShortNumber(fc_hz));
  }
}

}  // namespace

// The order-2 case of the Butterworth cascade (band_limit.h): one section with Q = 1/sqrt(2).
void HighPassZeroPhase(double fc_hz, double fs, Eigen::Ref<Eigen::MatrixXd> x) {
  CheckCutOff(fc_hz, fs);
  ButterworthZeroPhase(fc_hz, 0.0, fs, 2, x, "--highpass");
}

double HighPassGain(double fc_hz, double fs, double f_hz) {
  CheckCutOff(fc_hz, fs);
  return ButterworthZeroPhaseGain(fc_hz, 0.0, fs, 2, f_hz);
}

}  // namespace vibiso
