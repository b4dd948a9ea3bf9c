// MIMO FIR model from a frequency response: the plant model of the adjoint repetitive
// controller (Hätönen et al. 2007), y(k) = sum_{j=0..J-1} G_j u(k - j), G_j q x m.
//
// The impulse response is the inverse DFT of the FRF on its L-point grid (conjugate-symmetric
// extension of the one-sided estimate):
//   g(n) = (1/L) sum_{j=0..L-1} H(f_j) e^{i 2 pi j n / L},   n = 0 .. L-1,
// which is the true impulse response aliased with period L (exact when the plant's impulse
// response dies out within L samples). The first J taps are kept; the truncation error of each
// channel pair is the fraction of impulse-response energy left out,
//   e_ab = sum_{n>=J} g_ab(n)^2 / sum_n g_ab(n)^2,
// reported so the user can see whether J is long enough (a non-causal part of g, e.g. from
// noise or a mis-specified delay, lands at n near L and counts as left out). Frequencies with a
// non-finite H (no excitation) are filled per channel pair before the transform by linear
// interpolation (real and imaginary parts) between the nearest finite bins, or the nearest
// finite value beyond the first or last one, and counted in FirModel::filled_bins. The
// imaginary parts at 0 Hz and (L even) fs/2 are set to 0, as for any real sequence's DFT.
// Details and test figures: docs/algorithms.md, "FRF estimate and FIR model".
#pragma once

#include <Eigen/Core>
#include <vector>

#include "vibiso/dsp/frf.h"

namespace vibiso {

struct FirModel {
  std::vector<Eigen::MatrixXd> taps;  // J matrices, q x m; taps[j] multiplies u(k - j)
  double dt = 0.0;                    // s
  Eigen::MatrixXd truncation_error;   // q x m, e_ab in [0, 1] (energy fraction left out)
  int filled_bins = 0;                // FRF bins interpolated because H was not finite

  Eigen::Index length() const { return static_cast<Eigen::Index>(taps.size()); }
};

// J = taps taps, 1 <= J <= estimate.segment_length (UsageError otherwise). Throws InputError
// when the estimate is empty, inconsistent (bins != L/2 + 1, ragged shapes, fs <= 0) or has fewer
// than two bins whose H is finite. Cost: q m inverse FFTs of length L (one FFTW c2r plan).
FirModel FirFromFrf(const FrfEstimate& estimate, int taps);

// y(k) = sum_j G_j u(k - j) from rest (u(k) = 0 for k < 0), N x q; u is N x m (InputError
// otherwise, or for a model without taps). Cost: N J q m multiply-adds (one GEMM per tap).
Eigen::MatrixXd SimulateFir(const FirModel& model, const Eigen::Ref<const Eigen::MatrixXd>& u);

// Frequency response of the FIR at f Hz: sum_j G_j e^{-i 2 pi f j dt}, q x m. InputError for a
// model without taps or with dt <= 0.
Eigen::MatrixXcd FirFrequencyResponse(const FirModel& model, double f_hz);

}  // namespace vibiso
