#include "vibiso/control/adaptive/band_filter.h"

#include <cmath>
#include <complex>

#include "vibiso/core/error.h"
#include "vibiso/core/format.h"

namespace vibiso {

BandPassFilter::BandPassFilter(const BandPassDesign& d, double fs, Eigen::Index channels)
    : fs_(fs), sections_(d.sections) {
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw UsageError("error band: needs a positive sample rate, got " + ShortNumber(fs));
  }
  if (!(d.low_hz > 0 && d.low_hz < d.high_hz && d.high_hz < fs / 2)) {
    throw UsageError("error band: expected 0 < low < high < fs/2 = " + ShortNumber(fs / 2) +
                     " Hz, got " + ShortNumber(d.low_hz) + ":" + ShortNumber(d.high_hz) + " Hz");
  }
  if (d.sections < 1) {
    throw UsageError("error band sections: expected >= 1, got " + std::to_string(d.sections));
  }
  const double pi = std::acos(-1.0);
  const double f0 = std::sqrt(d.low_hz * d.high_hz);
  const double q = f0 / (d.high_hz - d.low_hz);
  const double w0 = 2 * pi * f0 / fs;
  const double alpha = std::sin(w0) / (2 * q);
  const double a0 = 1 + alpha;
  b0_ = alpha / a0;
  b2_ = -alpha / a0;
  a1_ = -2 * std::cos(w0) / a0;
  a2_ = (1 - alpha) / a0;
  s1_ = Eigen::MatrixXd::Zero(channels, sections_);
  s2_ = Eigen::MatrixXd::Zero(channels, sections_);
}

void BandPassFilter::Step(const Eigen::Ref<const Eigen::VectorXd>& in,
                          Eigen::Ref<Eigen::VectorXd> out) {
  for (Eigen::Index c = 0; c < s1_.rows(); ++c) {
    double v = in(c);
    for (int s = 0; s < sections_; ++s) {
      const double y = b0_ * v + s1_(c, s);
      s1_(c, s) = -a1_ * y + s2_(c, s);
      s2_(c, s) = b2_ * v - a2_ * y;
      v = y;
    }
    out(c) = v;
  }
}

Eigen::MatrixXd BandPassFilter::Filter(const Eigen::Ref<const Eigen::MatrixXd>& x) {
  Reset();
  Eigen::MatrixXd y(x.rows(), x.cols());
  Eigen::VectorXd row(x.cols());
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    row = x.row(k).transpose();
    Step(row, row);
    y.row(k) = row.transpose();
  }
  return y;
}

void BandPassFilter::Reset() {
  s1_.setZero();
  s2_.setZero();
}

double BandPassFilter::Magnitude(double f_hz) const {
  const double pi = std::acos(-1.0);
  const std::complex<double> z1 = std::polar(1.0, -2 * pi * f_hz / fs_);  // z^-1
  const std::complex<double> h = (b0_ + b2_ * z1 * z1) / (1.0 + a1_ * z1 + a2_ * z1 * z1);
  return std::pow(std::abs(h), sections_);
}

}  // namespace vibiso
