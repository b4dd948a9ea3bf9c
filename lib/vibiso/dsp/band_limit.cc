#include "vibiso/dsp/band_limit.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {
namespace {

// Odd-extension length in periods of the slowest edge: the sections' responses (time constant
// Q / (pi fc), Q <= 2.6 up to order 8) have died out to well below 1e-3 within it.
constexpr double kPadPeriods = 4.0;

struct Section {
  double b0, b1, b2, a1, a2;
};

// Section k (1-based) of an order-n Butterworth high-pass (or low-pass) at fc.
Section ButterworthSection(double fc_hz, double fs, int order, int k, bool high) {
  const double K = std::tan(M_PI * fc_hz / fs);
  const double q = 1.0 / (2.0 * std::cos(M_PI * (2.0 * k - 1.0) / (2.0 * order)));
  const double d = 1.0 + K / q + K * K;
  const double a1 = 2.0 * (K * K - 1.0) / d, a2 = (1.0 - K / q + K * K) / d;
  if (high) return {1.0 / d, -2.0 / d, 1.0 / d, a1, a2};
  return {K * K / d, 2.0 * K * K / d, K * K / d, a1, a2};
}

// One pass of the section over column x (n samples), transposed direct form II, from the steady
// state for a constant input equal to the first sample: output g x0 with g the DC gain.
template <typename Column>
void Pass(const Section& s, Column x, Eigen::Index n, bool backward) {
  auto at = [&](Eigen::Index i) -> double& { return x(backward ? n - 1 - i : i); };
  const double x0 = at(0);
  const double g = (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
  const double y0 = g * x0;
  double z2 = s.b2 * x0 - s.a2 * y0;
  double z1 = s.b1 * x0 - s.a1 * y0 + z2;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double in = at(i);
    const double out = s.b0 * in + z1;
    z1 = s.b1 * in - s.a1 * out + z2;
    z2 = s.b2 * in - s.a2 * out;
    at(i) = out;
  }
}

// Which edges apply, after checking them.
void CheckBand(double lo_hz, double hi_hz, double fs, int order, const char* option, bool* high,
               bool* low) {
  *high = lo_hz > 0.0;
  *low = hi_hz > 0.0 && hi_hz < 0.5 * fs;
  const bool ok = fs > 0.0 && order >= 2 && order <= 16 && order % 2 == 0 && std::isfinite(lo_hz) &&
                  std::isfinite(hi_hz) && lo_hz < 0.5 * fs && (!*high || !*low || lo_hz < hi_hz);
  if (!ok) {
    throw UsageError(std::string(option) +
                     ": expected a band 0 <= LO < HI <= fs/2 = " + ShortNumber(0.5 * fs) +
                     " Hz, got " + ShortNumber(lo_hz) + ":" + ShortNumber(hi_hz));
  }
}

}  // namespace

void ButterworthZeroPhase(double lo_hz, double hi_hz, double fs, int order,
                          Eigen::Ref<Eigen::MatrixXd> x, const char* option) {
  bool high = false, low = false;
  CheckBand(lo_hz, hi_hz, fs, order, option, &high, &low);
  const Eigen::Index n = x.rows();
  if (n == 0 || (!high && !low)) return;
  // The least-squares line of each channel is taken out first (a high-pass of order >= 2 removes
  // it exactly, a low-pass keeps it) and the rest is extended by P samples at each end as its
  // mirror image (r(-i) = r(i)): an offset or a drift then leaves no step at the edges, and an
  // oscillation none in its level either (an odd extension, 2 r(0) - r(i), would shift a tone's
  // mean by twice its edge value).
  const double slowest = high ? lo_hz : hi_hz;
  const Eigen::Index pad = std::min<Eigen::Index>(
      n - 1, static_cast<Eigen::Index>(std::ceil(kPadPeriods * fs / slowest)));
  Eigen::VectorXd ext(n + 2 * pad);
  const Eigen::Ref<Eigen::VectorXd> view(ext);  // Pass takes its column by value: a view
  const double centre = 0.5 * static_cast<double>(n - 1);
  double sxx = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) sxx += (k - centre) * (k - centre);
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const double mean = x.col(c).mean();
    double sxy = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) sxy += (k - centre) * (x(k, c) - mean);
    const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
    auto line = [&](Eigen::Index k) { return mean + slope * (static_cast<double>(k) - centre); };
    for (Eigen::Index k = 0; k < n; ++k) ext(pad + k) = x(k, c) - line(k);
    for (Eigen::Index i = 1; i <= pad; ++i) {
      ext(pad - i) = ext(pad + i);
      ext(pad + n - 1 + i) = ext(pad + n - 1 - i);
    }
    for (int edge = 0; edge < 2; ++edge) {
      const bool is_high = edge == 0;
      if (is_high ? !high : !low) continue;
      for (int k = 1; k <= order / 2; ++k) {
        const Section s = ButterworthSection(is_high ? lo_hz : hi_hz, fs, order, k, is_high);
        Pass(s, view, ext.size(), /*backward=*/false);
        Pass(s, view, ext.size(), /*backward=*/true);
      }
    }
    for (Eigen::Index k = 0; k < n; ++k) x(k, c) = ext(pad + k) + (high ? 0.0 : line(k));
  }
}

double ButterworthZeroPhaseGain(double lo_hz, double hi_hz, double fs, int order, double f_hz) {
  bool high = false, low = false;
  CheckBand(lo_hz, hi_hz, fs, order, "band", &high, &low);
  const double t = std::tan(M_PI * std::min(std::max(f_hz, 0.0), 0.5 * fs * (1.0 - 1e-12)) / fs);
  double gain = 1.0;
  if (high) {
    if (!(t > 0.0)) return 0.0;
    gain /= 1.0 + std::pow(std::tan(M_PI * lo_hz / fs) / t, 2 * order);
  }
  if (low) gain /= 1.0 + std::pow(t / std::tan(M_PI * hi_hz / fs), 2 * order);
  return gain;
}

}  // namespace vibiso
