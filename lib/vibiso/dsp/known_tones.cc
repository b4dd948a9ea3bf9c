#include "vibiso/dsp/known_tones.h"

#include <cmath>
#include <complex>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/dsp/tone_phasor.h"

namespace vibiso {

KnownTones FitKnownTones(const Eigen::Ref<const Eigen::MatrixXd>& x,
                         const std::vector<double>& frequencies_hz, double fs, Eigen::Index first,
                         Eigen::Index count) {
  KnownTones t;
  t.frequencies_hz = frequencies_hz;
  t.phasors = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(frequencies_hz.size()), x.cols());
  if (frequencies_hz.empty()) return t;
  if (first < 0 || count < 1 || first + count > x.rows()) {
    throw UsageError("FitKnownTones: rows " + std::to_string(first) + " + " +
                     std::to_string(count) + " outside a record of " + std::to_string(x.rows()));
  }
  TonePhasorEstimator estimator(frequencies_hz, fs, static_cast<int>(count),
                                static_cast<int>(x.cols()));
  estimator.Estimate(x.middleRows(first, count), first, t.phasors);
  return t;
}

void RemoveKnownTones(const KnownTones& tones, double fs, Eigen::Index k0,
                      Eigen::Ref<Eigen::MatrixXd> x) {
  if (tones.frequencies_hz.empty()) return;
  if (tones.phasors.cols() != x.cols()) {
    throw UsageError("RemoveKnownTones: fitted on " + std::to_string(tones.phasors.cols()) +
                     " channels, given " + std::to_string(x.cols()));
  }
  constexpr long double kTwoPi = 6.28318530717958647692L;
  for (std::size_t i = 0; i < tones.frequencies_hz.size(); ++i) {
    const long double cycles_per_sample =
        static_cast<long double>(tones.frequencies_hz[i]) / static_cast<long double>(fs);
    const Eigen::Index row = static_cast<Eigen::Index>(i);
    for (Eigen::Index k = 0; k < x.rows(); ++k) {
      // The phase in whole cycles reduced first, so hours of samples lose no accuracy.
      const long double cycles = cycles_per_sample * static_cast<long double>(k0 + k);
      const double phase = static_cast<double>(kTwoPi * (cycles - std::floor(cycles)));
      const std::complex<double> e = std::polar(1.0, phase);
      for (Eigen::Index c = 0; c < x.cols(); ++c) {
        x(k, c) -= (tones.phasors(row, c) * e).real();
      }
    }
  }
}

}  // namespace vibiso
