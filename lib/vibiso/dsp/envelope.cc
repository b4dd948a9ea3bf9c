#include "vibiso/dsp/envelope.h"

#include <cmath>
#include <complex>
#include <string>

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"
#include "vibiso/core/format.h"
#include "vibiso/dsp/real_fft.h"

namespace vibiso {
namespace {

// Checks the record and the band; `strict` asks for 0 < lo < hi < fs/2 (the envelope), else
// 0 <= lo < hi <= fs/2 (the band-pass).
void CheckEnvelopeInputs(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, double lo,
                         double hi, bool strict, const char* what) {
  if (!(fs > 0.0) || !std::isfinite(fs)) {
    throw UsageError(std::string(what) + ": sample rate must be > 0 Hz, got " + ShortNumber(fs));
  }
  const double nyquist = 0.5 * fs;
  const bool ok =
      strict ? (lo > 0.0 && lo < hi && hi < nyquist) : (lo >= 0.0 && lo < hi && hi <= nyquist);
  if (!ok) {
    throw UsageError(std::string(what) + ": band " + ShortNumber(lo) + ":" + ShortNumber(hi) +
                     " Hz must satisfy " + (strict ? "0 < LO < HI < " : "0 <= LO < HI <= ") +
                     ShortNumber(nyquist) + " Hz (fs/2)");
  }
  if (x.rows() < 2 || x.cols() < 1) {
    throw InputError(std::string(what) + ": need >= 2 samples and >= 1 channel, got " +
                     std::to_string(x.rows()) + " x " + std::to_string(x.cols()));
  }
  if (const auto e = FirstNonFinite(x)) {
    throw InputError(std::string(what) + ": channel " + std::to_string(e->col + 1) +
                     " has a non-finite value at sample " + std::to_string(e->row));
  }
}

// Spectrum of x with the bins outside [lo, hi] zeroed.
Eigen::MatrixXcd BandSpectrum(RealFft* fft, const Eigen::Ref<const Eigen::MatrixXd>& x, double fs,
                              double lo, double hi) {
  Eigen::MatrixXcd spectrum(fft->bins(), x.cols());
  fft->Forward(x, spectrum);
  const double n = static_cast<double>(x.rows());
  for (Eigen::Index j = 0; j < spectrum.rows(); ++j) {
    const double f = static_cast<double>(j) * fs / n;
    if (f < lo || f > hi) spectrum.row(j).setZero();
  }
  return spectrum;
}

}  // namespace

Eigen::MatrixXd BandPass(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, double lo_hz,
                         double hi_hz) {
  CheckEnvelopeInputs(x, fs, lo_hz, hi_hz, /*strict=*/false, "BandPass");
  RealFft fft(static_cast<int>(x.rows()), static_cast<int>(x.cols()));
  const Eigen::MatrixXcd spectrum = BandSpectrum(&fft, x, fs, lo_hz, hi_hz);
  Eigen::MatrixXd out(x.rows(), x.cols());
  fft.Inverse(spectrum, out);
  return out;
}

Eigen::MatrixXd BandEnvelope(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, double lo_hz,
                             double hi_hz) {
  CheckEnvelopeInputs(x, fs, lo_hz, hi_hz, /*strict=*/true, "BandEnvelope");
  RealFft fft(static_cast<int>(x.rows()), static_cast<int>(x.cols()));
  Eigen::MatrixXcd spectrum = BandSpectrum(&fft, x, fs, lo_hz, hi_hz);
  Eigen::MatrixXd real(x.rows(), x.cols()), imag(x.rows(), x.cols());
  fft.Inverse(spectrum, real);
  // The band excludes bin 0 and the Nyquist bin, so -i X(j) on the kept bins is the whole
  // Hilbert transform's spectrum.
  spectrum *= std::complex<double>(0.0, -1.0);
  fft.Inverse(spectrum, imag);
  return (real.array().square() + imag.array().square()).sqrt().matrix();
}

}  // namespace vibiso
