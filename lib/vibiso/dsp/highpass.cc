#include "vibiso/dsp/highpass.h"

#include <cmath>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

struct Section {
  double b0, b1, b2, a1, a2;
};

Section Butterworth(double fc_hz, double fs) {
  if (!(fs > 0.0) || !(fc_hz > 0.0 && fc_hz < 0.5 * fs)) {
    throw UsageError("--highpass: expected a cut-off in (0, fs/2) = (0, " + ShortNumber(0.5 * fs) +
                     ") Hz, got " + ShortNumber(fc_hz));
  }
  const double k = std::tan(M_PI * fc_hz / fs);
  const double d = 1.0 + std::sqrt(2.0) * k + k * k;
  return {1.0 / d, -2.0 / d, 1.0 / d, 2.0 * (k * k - 1.0) / d,
          (1.0 - std::sqrt(2.0) * k + k * k) / d};
}

// One pass of the section over x(first), x(first + step), ... (n samples), transposed direct
// form II, from the steady state for a constant input x(first): output 0, z1 = -b0 x, z2 = b2 x.
template <typename Column>
void Pass(const Section& s, Column x, Eigen::Index n, bool backward) {
  auto at = [&](Eigen::Index i) -> double& { return x(backward ? n - 1 - i : i); };
  const double x0 = at(0);
  double z1 = -s.b0 * x0, z2 = s.b2 * x0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double in = at(i);
    const double out = s.b0 * in + z1;
    z1 = s.b1 * in - s.a1 * out + z2;
    z2 = s.b2 * in - s.a2 * out;
    at(i) = out;
  }
}

}  // namespace

void HighPassZeroPhase(double fc_hz, double fs, Eigen::Ref<Eigen::MatrixXd> x) {
  const Section s = Butterworth(fc_hz, fs);
  const Eigen::Index n = x.rows();
  if (n == 0) return;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    Pass(s, x.col(c), n, /*backward=*/false);
    Pass(s, x.col(c), n, /*backward=*/true);
  }
}

double HighPassGain(double fc_hz, double fs, double f_hz) {
  Butterworth(fc_hz, fs);  // checks the cut-off
  if (!(f_hz > 0.0)) return 0.0;
  const double k = std::tan(M_PI * fc_hz / fs);
  const double t = std::tan(M_PI * std::min(f_hz, 0.5 * fs * (1.0 - 1e-12)) / fs);
  const double r = k / t;
  return 1.0 / (1.0 + r * r * r * r);
}

}  // namespace vibiso
