// The plant FIR model a filtered-x controller filters its reference through (Agrawal & Chen
// 2004, sec. 3.1: "a state space ... model can be obtained offline ... then it can be converted
// to the FIR format"), from a discrete state-space model or an ARX model, and a deliberate model
// error for robustness studies.
//
//   y(k) = sum_{j=0..J-1} G_j u(k - j),   G_j q x m   (dsp/fir.h, FirModel)
//
// State space x(k+1) = A x(k) + B u(k), y(k) = C x(k) + D u(k):
//   G_0 = D,   G_j = C A^{j-1} B   (j >= 1, the Markov parameters).
// ARX, eq. (9), y(k) = sum_{i=1..p} alpha_i y(k-i) + sum_{i=1..p} beta_i u(k-i):
//   H_0 = 0,   H_k = beta_k + sum_{i=1..min(k,p)} alpha_i H_{k-i}   (beta_k = 0 for k > p).
//
// FirModel::truncation_error(a, b) is the fraction of the channel pair's impulse-response energy
// beyond the J kept taps, sum_{n>=J} g_ab(n)^2 / sum_n g_ab(n)^2, estimated by continuing the
// impulse response to at most 16 J samples; the continuation stops early once a whole block of
// J further samples adds less than 1e-15 of each pair's running energy (the response has died
// out). A pair with no response at all has error 0. For a plant with a mode on or outside the
// unit circle the 16 J cap makes the estimate a lower bound.
// Details and test figures: docs/algorithms.md, "Plant FIR for filtered-x LMS".
#pragma once

#include <vector>

#include "vibiso/core/state_space.h"
#include "vibiso/dsp/fir.h"
#include "vibiso/ident/arx.h"

namespace vibiso {

// J = taps >= 1 (UsageError otherwise). The model must be discrete (dt > 0; UsageError for a
// continuous one) and valid (StateSpace::Validate, InputError). FirModel::dt = discrete.dt.
// Cost: about 16 J (n^2 m + q n m) multiply-adds at most.
FirModel FirFromStateSpace(const StateSpace& discrete, int taps);

// J = taps >= 1 (UsageError otherwise). InputError for an empty model, an output-only (AR)
// model (m = 0: no input to respond to), blocks of inconsistent shapes or non-finite entries.
// FirModel::dt = model.dt (0 when the ARX sample time is unknown).
FirModel FirFromArx(const ArxModel& model, int taps);

// How much of a plant's impulse-response energy the first J taps hold, read from a longer FIR
// of the same plant (long.length() >= J; UsageError otherwise). The total per channel pair is the
// long FIR's energy plus the tail its truncation_error estimates beyond it:
//   lost_fraction   = sum_ab E_ab(n >= J) / sum_ab E_ab,  in [0, 1] (0 for a plant with no
//                     response), the energy of all pairs together, so a weak cross-coupling does
//                     not dominate it;
//   worst_pair_lost = max_ab E_ab(n >= J) / E_ab, with its output and input index;
//   taps_holding    = the smallest J' with sum_ab E_ab(n < J') >= keep sum_ab E_ab, keep in (0, 1]
//                     (UsageError otherwise); 0 when half the long FIR does not hold that much
//                     (its own tail may then matter).
// A pair whose estimated tail is all of its energy (truncation_error 1) makes lost_fraction and
// worst_pair_lost 1 and taps_holding 0; a growing response comes close to that.
struct FirEnergyCover {
  double lost_fraction = 0.0;
  double worst_pair_lost = 0.0;
  Eigen::Index worst_output = 0, worst_input = 0;
  int taps_holding = 0;
};
FirEnergyCover CoverOfFirstTaps(const FirModel& long_fir, int taps, double keep);

// How close the first J taps come to the frequency response of a longer FIR of the same plant,
// at each of `frequencies_hz` (long.length() >= J, long.dt > 0; UsageError otherwise):
//   error(f, J) = ||sum_{n>=J} G_n e^{-i w n}||_F / ||sum_n G_n e^{-i w n}||_F,  w = 2 pi f dt,
// over the long FIR's taps (a frequency where its response is zero is skipped).
//   worst_error   = max_f error(f, J), at worst_frequency_hz (0 when no frequency counts);
//   taps_within   = the smallest J' from which error(f, J'') <= tolerance for every f and every
//                   J'' >= J' (the error of a truncated sum need not fall monotonically), or 0
//                   when J' exceeds half the long FIR (its own tail may then matter).
struct FirResponseCover {
  double worst_error = 0.0;
  double worst_frequency_hz = 0.0;
  int taps_within = 0;
};
FirResponseCover ResponseCoverOfFirstTaps(const FirModel& long_fir, int taps,
                                          const std::vector<double>& frequencies_hz,
                                          double tolerance);

// Deliberate model error: every tap times `scale` (finite; negative flips the sign), then the
// impulse response shifted by delay_samples: > 0 prepends that many zero taps and drops as many
// from the end (the model believes the plant is slower), < 0 drops taps from the start and
// appends zeros (faster). J is unchanged; |delay_samples| < J (UsageError otherwise, as for a
// null model or a model without taps). truncation_error is left as it was: it describes how
// well the J taps hold the plant the model was made from, which the deliberate error does not
// change. PerturbFir(m, 1/s, -d) after PerturbFir(m, s, d) restores m when its last d taps are
// zero.
void PerturbFir(FirModel* model, double scale, int delay_samples);

}  // namespace vibiso
