// Tones of known frequency fitted on part of a record and removed from all of it: a periodic
// disturbance's harmonics taken out of u and y before an identification method that would
// otherwise take them for part of the plant (OKID, n4sid and the FRF; ident/identify.h).
//
// Channel c of x (N x c) is modelled as
//   x(k) = sum_i Re(a_ic e^{i w_i k}) + rest,   w_i = 2 pi f_i / fs (rad/sample), k from sample 0,
// with the phasors a_ic fitted jointly by least squares over rows first .. first + count - 1
// (TonePhasorEstimator, dsp/tone_phasor.h: exact for steady tones at those frequencies) and the
// sum removed from every row. Removing the same sinusoids from a regression's output and inputs
// is, by the Frisch-Waugh-Lovell theorem, the regression with cos/sin regressors at w_i added
// (every lag of a sinusoid at w_i lies in the span of cos(w_i k) and sin(w_i k)), up to the
// record's ends. Units: a_ic in channel c's unit.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vibiso {

struct KnownTones {
  std::vector<double> frequencies_hz;  // f tones, Hz, each in (0, fs / 2)
  Eigen::MatrixXcd phasors;            // f x c, a_ic referred to record sample 0
};

// Fits the tones on rows first .. first + count - 1 of x (N x c) sampled at fs > 0 Hz. UsageError
// (from TonePhasorEstimator) for a frequency outside (0, fs / 2), tones closer than the range can
// resolve, or count < 2 f + 1; and for a range outside x. No frequencies: an empty fit.
KnownTones FitKnownTones(const Eigen::Ref<const Eigen::MatrixXd>& x,
                         const std::vector<double>& frequencies_hz, double fs, Eigen::Index first,
                         Eigen::Index count);

// Subtracts the fitted tones from x (rows are record samples k0, k0 + 1, ...; columns as fitted).
// UsageError when x's column count differs from the fit's.
void RemoveKnownTones(const KnownTones& tones, double fs, Eigen::Index k0,
                      Eigen::Ref<Eigen::MatrixXd> x);

}  // namespace vibiso
