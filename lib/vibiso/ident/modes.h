// Modal decomposition of an identified discrete model and disturbance-mode detection
// (Agrawal & Chen 2004, eqs. 13-14 and Fig. 5).
//
//   A_p = T Lambda T^-1,   w(k+1) = Lambda w(k) + Gamma u(k),   y(k) = Omega w(k),
//   Gamma = T^-1 B_p,  Omega = C_p T                                                    (13-14)
//
// Each discrete eigenvalue z is mapped to its continuous equivalent s = ln(z) fs (principal
// branch, arg z in (-pi, pi]) and reported as
//   frequency_hz  = |s| / (2 pi)        undamped natural frequency, Hz (>= 0)
//   damping_ratio = -Re(s) / |s|        1 for real 0 < z < 1, 0 on the unit circle, < 0 unstable
// Special cases: z = 1 (s = 0) gives frequency 0 and damping 0 (an integrator); a real negative z
// has arg = pi, so it is reported at the Nyquist frequency |s| / (2 pi) >= fs / 2 with damping
// -ln|z| / sqrt(ln^2|z| + pi^2) (a real pole that alternates sign each sample); z = 0 (a pure
// delay, common in over-parameterised ARX models) has frequency +infinity and damping 1.
//
// magnitude: the Frobenius norm of the mode's residue matrix R_i = Omega(:, i) Gamma(i, :)
// (q x m), i.e. |Omega(:, i)|_2 |Gamma(i, :)|_2. It is the coefficient of z^-1 / (1 - z_i z^-1)
// in the transfer matrix, independent of how the eigenvector is scaled, in output units per
// input unit. It is unreliable when T is ill conditioned (eigenvector_rcond small: near-defective
// A_p, repeated poles).
//
// Disturbance modes are modes with damping_ratio < threshold that lie on, inside or within
// kDisturbanceRadiusTolerance outside the unit circle: periodic disturbances are undamped, so the
// ARX places them on (or, with noise, just inside) the unit circle. A mode further outside has
// negative damping, below any threshold, but it is a model that grows, not a tone: it is never a
// disturbance, and it leaves the model unstable (IdentifyResult's notes say so).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "vibiso/core/state_space.h"

namespace vibiso {

struct Mode {
  std::complex<double> z;      // discrete eigenvalue of A_p
  double frequency_hz = 0.0;   // |s| / (2 pi), Hz
  double damping_ratio = 0.0;  // -Re(s) / |s|
  double magnitude = 0.0;      // |Omega(:, i)| |Gamma(i, :)|, output units per input unit
  bool disturbance = false;    // IsDisturbanceMode(*this, ModalDecomposition::threshold_used)
  int pair = -1;               // index (in modes) of the complex conjugate partner; -1 if real
};

struct ModesOptions {
  // Modes with damping ratio below this are disturbance modes. Default 0.01 (1 %): structural
  // plant modes in vibration isolation are 1-10 % damped; identified tones sit at 1e-6..1e-3.
  // Range (0, 1].
  double damping_threshold = 0.01;
  // When true, use the gap-rule suggestion (SuggestDampingThreshold) instead, falling back to
  // damping_threshold when no gap of at least min_gap_decades exists.
  bool automatic_threshold = false;
  // Smallest gap in log10(damping) accepted by the automatic rule, decades (> 0).
  double min_gap_decades = 1.0;
};

struct ModalDecomposition {
  std::vector<Mode> modes;           // sorted by frequency_hz, then damping_ratio
  double threshold_used = 0.0;       // damping threshold actually applied
  double suggested_threshold = 0.0;  // gap-rule suggestion; NaN when there is no gap
  double eigenvector_rcond = 0.0;    // reciprocal condition estimate of T (1 = orthogonal)
};

// How far outside the unit circle (in |z| - 1) an undamped mode may sit and still be a
// disturbance: noise moves an identified tone by about its frequency standard error, far less
// than this; at 1e-3 a mode grows by e (one neper) in 1000 samples, a model error, not a tone.
inline constexpr double kDisturbanceRadiusTolerance = 1e-3;

// The rule above for one mode.
bool IsDisturbanceMode(const Mode& mode, double damping_threshold);

// The largest |z| of the modes that are not disturbances (0 when there are none): the spectral
// radius of the plant part of the model, >= 1 when that part is unstable.
double PlantSpectralRadius(const ModalDecomposition& modes);

// Continuous equivalent of one discrete eigenvalue at sample rate fs > 0 Hz (see above).
Mode ModeFromEigenvalue(std::complex<double> z, double fs);

// Gap rule (the paper's Fig. 5): sort log10(max(|damping|, 1e-12)) and take the largest gap
// between consecutive values; the suggestion is its geometric midpoint, 10^((a + b) / 2).
// Returns NaN when there are fewer than two modes or the largest gap is < min_gap_decades.
double SuggestDampingThreshold(const std::vector<double>& damping_ratios, double min_gap_decades);

// Eigen-decomposition of a discrete model (dt > 0; typically ArxCanonical's output). Throws
// UsageError for a continuous model or bad options, NumericalError when the eigenvalue iteration
// fails or T is singular.
ModalDecomposition DecomposeModes(const StateSpace& model, const ModesOptions& options);

}  // namespace vibiso
