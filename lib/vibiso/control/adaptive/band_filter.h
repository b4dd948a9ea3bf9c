// Band-pass error weighting for adaptive controllers: a cascade of identical second-order
// band-pass sections (bilinear transform of s (w0 / Q) / (s^2 + s w0 / Q + w0^2), the audio-EQ
// "constant 0 dB peak" form), one state per channel, run sample by sample without allocation.
//
//   H_1(z) = alpha (1 - z^-2) / ((1 + alpha) - 2 cos(w0) z^-1 + (1 - alpha) z^-2),
//   w0 = 2 pi f0 / fs,  alpha = sin(w0) / (2 Q),  f0 = sqrt(f_lo f_hi),  Q = f0 / (f_hi - f_lo),
//   H(z) = H_1(z)^sections,   |H(e^{i w0})| = 1 exactly.
//
// Why (docs/algorithms.md, "Multiple-error LMS"): a filtered-x LMS adapting to a tone at w0
// through a plant with lightly damped modes at w_r sees those modes' ringing in its error; the
// LMS loop is a frequency-shifted copy of the plant, so the resonance reappears at w_r - w0 and
// limits the step to about 1e-3 of eq. (7)'s bound on the UQP. Weighting the cost E{|F e|^2} with
// a band-pass F around the disturbance band removes that path: the gradient then uses F(e) and
// the references filtered by F as well (F commutes with the plant model), which is the exact
// gradient of the weighted cost.
#pragma once

#include <Eigen/Core>

namespace vibiso {

// The normalised coefficients of one section (b1 = 0, a0 = 1), for code that must run the same
// recursion elsewhere (files/export/controller_c.h): per section, in this order,
//   y = b0 v + s1;  s1 = -a1 y + s2;  s2 = b2 v - a2 y;  v = y.
struct BandPassSection {
  double b0 = 0, b2 = 0, a1 = 0, a2 = 0;
};

struct BandPassDesign {
  double low_hz = 0.0;  // band edges, 0 < low < high < fs / 2
  double high_hz = 0.0;
  int sections = 2;  // >= 1 identical second-order sections
};

class BandPassFilter {
 public:
  // channels >= 1 independent channels at fs Hz. Throws UsageError (naming "error band") for
  // edges outside 0 < low < high < fs / 2 or sections < 1.
  BandPassFilter(const BandPassDesign& design, double fs, Eigen::Index channels);

  // One sample of every channel: out = H(in). in and out may be the same vector.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& in, Eigen::Ref<Eigen::VectorXd> out);
  // A whole record (N x channels) from rest, column by column.
  Eigen::MatrixXd Filter(const Eigen::Ref<const Eigen::MatrixXd>& x);
  void Reset();

  // |H(e^{i 2 pi f / fs})| of the cascade.
  double Magnitude(double f_hz) const;
  Eigen::Index channels() const { return s1_.rows(); }
  int sections() const { return sections_; }
  BandPassSection section() const { return {b0_, b2_, a1_, a2_}; }

 private:
  double b0_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;  // normalised by a0; b1 = 0
  double fs_ = 0;
  int sections_ = 0;
  Eigen::MatrixXd s1_, s2_;  // transposed direct form II states, channels x sections
};

}  // namespace vibiso
